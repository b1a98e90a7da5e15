#include "nodes/segmentation/spatial_cvt.h"

#include <algorithm>
#include <string>

#include <tbb/task_arena.h>

#include "framework/errors.h"
#include "nodes/geometry/partition_util.h"

namespace patina {

Partition spatial_cvt(const TriMesh& tm, const Generators& gens, const Partition& pn,
                      const Constraints* constraints, const SpatialCvtParams& p) {
  const OMesh& mesh = tm.mesh;
  const int nf = int(mesh.n_faces());
  const std::string where = "spatial-cvt";
  if (nf == 0) throw InvalidInput(where + ": the mesh has no faces");
  if (int(pn.labels.size()) != nf) {
    throw InvalidInput(where + ": the partition labels " + std::to_string(pn.labels.size()) +
                       " faces but the mesh has " + std::to_string(nf) +
                       "; connect a partition of the same mesh");
  }
  for (int f = 0; f < nf; ++f) {
    if (pn.labels[f] < 0 || pn.labels[f] >= pn.num_regions)
      throw InvalidInput(where + ": face " + std::to_string(f) + " has label " +
                         std::to_string(pn.labels[f]) + " outside [0, " +
                         std::to_string(pn.num_regions) + ")");
  }
  for (std::size_t i = 0; i < gens.seeds.size(); ++i) {
    const auto& s = gens.seeds[i];
    if (s.region < 0 || s.region >= pn.num_regions) {
      throw InvalidInput(where + ": generator " + std::to_string(i) + " names region " +
                         std::to_string(s.region) + " but the partition has " +
                         std::to_string(pn.num_regions) +
                         " regions; connect the partition the generators were sampled from");
    }
  }
  spatial_cvt_params().check(p);
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  Partition out;
  arena.execute([&] {
    const FaceGeometry geo = face_geometry(mesh);
    const FaceAdjacency adj = face_adjacency(mesh, constraints);
    // generators grouped by region, in their given order
    std::vector<int> gen_begin(pn.num_regions + 1, 0);
    for (const auto& s : gens.seeds) ++gen_begin[s.region + 1];
    std::vector<int> missing;
    for (int r = 0; r < pn.num_regions; ++r)
      if (gen_begin[r + 1] == 0) ++gen_begin[r + 1], missing.push_back(r);
    for (int r = 0; r < pn.num_regions; ++r) gen_begin[r + 1] += gen_begin[r];
    std::vector<Vec3> centers(gen_begin.back());
    std::vector<int> fill(gen_begin.begin(), gen_begin.end() - 1);
    for (const auto& s : gens.seeds) centers[fill[s.region]++] = s.point;
    if (!missing.empty()) {
      const auto table = region_table(geo, pn.labels, pn.num_regions);
      for (int r : missing) centers[fill[r]++] = table[r].center;
    }
    std::vector<int> labels;
    online_kmeans(geo.centroid, geo.area, pn.labels, gen_begin, centers, labels, p.max_iterations);
    out = make_partition(adj, geo, labels, p.min_region_faces, pn.labels);
  });
  return out;
}

const ParamBinding<SpatialCvtParams>& spatial_cvt_params() {
  using P = SpatialCvtParams;
  static const auto b = ParamBinding<P>("spatial-cvt")
      .integer("max_iterations", &P::max_iterations, 1, 10000, "sweeps over all faces")
      .integer("min_region_faces", &P::min_region_faces, 1, 1e9, "faces; smaller components are merged")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_spatial_cvt_spec() {
  NodeSpec s;
  s.type = "spatial-cvt";
  s.doc = "refined partition P_S: online k-means of barycenters within each P_N region (Algorithm 1)";
  s.inputs = {{"mesh", "TriMesh", "input mesh"}, {"generators", "Generators", "from sample-regions"},
              {"partition", "Partition", "P_N"}, {"constraints", "Constraints", "clip boundaries", true}};
  s.outputs = {{"partition", "Partition", "P_S (parents: P_N regions)"}};
  s.params = spatial_cvt_params().specs();
  s.bound_params = spatial_cvt_params().echo();
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    const auto p = spatial_cvt_params().read(ps);
    return NodeOutputs{{"partition", share_value(spatial_cvt(i.get<TriMesh>("mesh"), i.get<Generators>("generators"),
                                                              i.get<Partition>("partition"),
                                                              i.get_opt<Constraints>("constraints"), p))}};
  };
  return s;
}

}  // namespace patina
