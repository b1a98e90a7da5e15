// What an even, feature-aligned remeshing whose vertices lie on the scan reaches in Hausdorff
// distance, as a floor to read resample's figures against (docs/resample.md,
// "Accuracy"; bench/RESULTS.md, "A floor for resample"). CGAL's isotropic remeshing (Botsch-Kobbelt: splits,
// collapses, flips, tangential relaxation, projection onto the input) with the input's sharp
// edges above ANGLE degrees constrained, then Patina's Metro-style Hausdorff distance (10^6
// samples per direction, the metrics node's measure) against the input.
// Built only when CGAL is found (CMakeLists.txt), like cgal_vsa_compare.
//   ./build/hausdorff_floor MESH ANGLE_DEG LENGTH [LENGTH ...]
//   e.g. ./build/hausdorff_floor data/bunny_closed.obj 45 0.0051 0.0025
// LENGTH is the target edge length in mesh units; ANGLE_DEG 0 constrains nothing.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "bench/bench_meshes.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/geometry/types.h"

using namespace patina;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

int main(int argc, char** argv) try {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s MESH ANGLE_DEG LENGTH [LENGTH ...]\n", argv[0]);
    return 2;
  }
  const TriMesh t = read_mesh(argv[1]);
  const double angle = std::atof(argv[2]);
  const TriangleSoup input = soup_from_mesh(t.mesh);
  std::printf("%s: %zu vertices, %zu faces, sharp edges above %.0f deg constrained\n", argv[1], t.num_vertices(),
              t.num_faces(), angle);
  for (int k = 3; k < argc; ++k) {
    const double length = std::atof(argv[k]);
    if (!(length > 0)) {
      std::fprintf(stderr, "LENGTH must be > 0, got '%s'\n", argv[k]);
      return 2;
    }
    SMesh sm;
    std::vector<SMesh::Vertex_index> vid;
    for (auto v : t.mesh.vertices()) {
      const auto p = t.mesh.point(v);
      vid.push_back(sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2])));
    }
    for (int f = 0; f < int(t.num_faces()); ++f) {
      const auto fv = t.face_vertices(f);
      sm.add_face(vid[fv[0]], vid[fv[1]], vid[fv[2]]);
    }
    auto sharp = sm.add_property_map<SMesh::Edge_index, bool>("e:sharp", false).first;
    if (angle > 0) PMP::detect_sharp_edges(sm, angle, sharp);
    std::size_t constrained = 0;
    for (auto e : sm.edges()) constrained += sharp[e];
    const auto t0 = std::chrono::steady_clock::now();
    PMP::isotropic_remeshing(faces(sm), length, sm,
                             CGAL::parameters::number_of_iterations(3).edge_is_constrained_map(sharp));
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sm.collect_garbage();
    TriangleSoup out;
    for (auto v : sm.vertices()) {
      const auto p = sm.point(v);
      out.points.push_back(Vec3(p.x(), p.y(), p.z()));
    }
    for (auto f : sm.faces()) {
      std::array<int, 3> tri{};
      int i = 0;
      for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) tri[i++] = int(v.idx());
      out.triangles.push_back(tri);
    }
    HausdorffParams hp;
    hp.samples = 1000000;
    const HausdorffResult r = hausdorff(input, out, hp);
    const double pct = 100.0 / r.diag_a;
    std::printf("length %.4f (%zu constrained edges, remeshed in %.1f s): %zu vertices, %zu faces; "
                "HD max %.4f %% (input->remesh %.4f, remesh->input %.4f), mean %.5f %% of the bbox diagonal\n",
                length, constrained, secs, sm.number_of_vertices(), sm.number_of_faces(), r.max * pct,
                r.forward.max * pct, r.backward.max * pct, r.mean * pct);
    std::fflush(stdout);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "hausdorff_floor: %s\n", e.what());
  return 1;
}
