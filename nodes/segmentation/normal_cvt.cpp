#include "nodes/segmentation/normal_cvt.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/task_arena.h>

#include "framework/errors.h"
#include "nodes/geometry/partition_util.h"

namespace patina {

std::vector<Vec3> cube_directions26() {
  std::vector<Vec3> d;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) d.push_back(Vec3(x, y, z).normalized());
  return d;
}

Partition normal_cvt(const TriMesh& tm, const FaceField& normals, const Constraints* constraints,
                     const NormalCvtParams& p) {
  const OMesh& mesh = tm.mesh;
  const int nf = int(mesh.n_faces());
  const std::string where = "normal-cvt" + (tm.source_name.empty() ? "" : " (" + tm.source_name + ")");
  if (nf == 0) throw InvalidInput(where + ": the mesh has no faces");
  if (int(normals.values.size()) != nf) {
    throw InvalidInput(where + ": the normal field has " + std::to_string(normals.values.size()) +
                       " values for " + std::to_string(nf) +
                       " faces; connect smooth-normals of the same mesh");
  }
  normal_cvt_params().check(p);
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  Partition out;
  arena.execute([&] {
    const FaceGeometry geo = face_geometry(mesh);
    const FaceAdjacency adj = face_adjacency(mesh, constraints);
    std::vector<Vec3> pts(nf);
    for (int f = 0; f < nf; ++f) {
      const Vec3& n = normals.values[f];
      if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2])) {
        throw InvalidInput(where + ": normal of face " + std::to_string(f) +
                           " is not finite; recompute the normals (smooth-normals)");
      }
      const double len = n.norm();
      pts[f] = len > 0 ? n / len : geo.normal[f];
    }
    std::vector<Vec3> centers = cube_directions26();
    std::vector<int> labels;
    online_kmeans(pts, geo.area, {}, {}, centers, labels, p.max_iterations);
    const int min_faces = std::max(p.min_region_faces, int(p.min_region_fraction * nf));
    out = make_partition(adj, geo, labels, min_faces);
  });
  return out;
}

const ParamBinding<NormalCvtParams>& normal_cvt_params() {
  using P = NormalCvtParams;
  static const auto b = ParamBinding<P>("normal-cvt")
      .integer("max_iterations", &P::max_iterations, 1, 10000, "sweeps over all faces")
      .integer("min_region_faces", &P::min_region_faces, 1, 1e9, "faces; smaller components are merged")
      .real("min_region_fraction", &P::min_region_fraction, 0, 0.5, "of all faces; smaller components are merged")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_normal_cvt_spec() {
  NodeSpec s;
  s.type = "normal-cvt";
  s.doc = "normal partition P_N: online k-means of smoothed normals from 26 cube directions (Algorithm 1)";
  s.inputs = {{"mesh", "TriMesh", "input mesh"}, {"normals", "FaceField", "smoothed unit face normals"},
              {"constraints", "Constraints", "clip boundaries", true}};
  s.outputs = {{"partition", "Partition", "P_N with its region table"}};
  s.params = normal_cvt_params().specs();
  s.bound_params = normal_cvt_params().echo();
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    const auto p = normal_cvt_params().read(ps);
    return NodeOutputs{{"partition", share_value(normal_cvt(i.get<TriMesh>("mesh"), i.get<FaceField>("normals"),
                                                             i.get_opt<Constraints>("constraints"), p))}};
  };
  return s;
}

}  // namespace patina
