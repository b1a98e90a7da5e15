// Patina's segmentation vs CGAL's Variational Shape Approximation (L21 metric, hierarchical
// seeding) to the same number of regions, timed in the same run.
// Built only when CGAL is found (CMakeLists.txt). Not named *_bench.cpp: that glob links
// Google Benchmark and not CGAL.
//   ./build/cgal_vsa_compare [loop_steps=0]     # 0: bunny_closed, 2: ~1M faces
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_approximation/approximate_triangle_mesh.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "nodes/segmentation/normal_cvt.h"
#include "nodes/geometry/partition_util.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "bench/bench_meshes.h"

using namespace patina;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SMesh = CGAL::Surface_mesh<Kernel::Point_3>;

namespace {
double secs(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 0;
  const TriMesh t = bench::data_mesh("bunny_closed.obj", steps);
  const FaceField normals = smooth_normals(t);

  auto t0 = std::chrono::steady_clock::now();
  const Partition pn = normal_cvt(t, normals, nullptr);
  const Generators g = sample_regions(t, pn, nullptr);
  const Partition ps = spatial_cvt(t, g, pn, nullptr);
  const double ours = secs(t0);

  SMesh sm;
  std::vector<SMesh::Vertex_index> vi;
  for (auto v : t.mesh.vertices()) {
    const auto p = t.mesh.point(v);
    vi.push_back(sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2])));
  }
  for (auto f : t.mesh.faces()) {
    auto it = t.mesh.cfv_iter(f);
    const int a = it->idx(), b = (++it)->idx(), c = (++it)->idx();
    sm.add_face(vi[a], vi[b], vi[c]);
  }
  auto fpmap = sm.add_property_map<SMesh::Face_index, std::size_t>("f:proxy_id", 0).first;
  t0 = std::chrono::steady_clock::now();
  CGAL::Surface_mesh_approximation::approximate_triangle_mesh(
      sm, CGAL::parameters::seeding_method(CGAL::Surface_mesh_approximation::HIERARCHICAL)
              .max_number_of_proxies(std::size_t(ps.num_regions))
              .face_proxy_map(fpmap));
  const double vsa = secs(t0);
  std::size_t nproxies = 0;
  for (auto f : sm.faces()) nproxies = std::max(nproxies, fpmap[f] + 1);
  std::printf("mesh: bunny_closed + %d Loop steps, %zu faces\n", steps, t.mesh.n_faces());
  std::printf("patina normal-cvt + sample-regions + spatial-cvt: %.3f s -> P_N %d, P_S %d regions\n", ours,
              pn.num_regions, ps.num_regions);
  std::printf("CGAL VSA (L21, hierarchical, %d proxies): %.3f s -> %zu proxies\n", ps.num_regions, vsa, nproxies);
  std::printf("speed-up: %.1fx\n", vsa / ours);
  return 0;
}
