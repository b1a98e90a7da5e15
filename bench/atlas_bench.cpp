// Atlas benchmarks (bench/RESULTS-atlas.md).
//   ./build/atlas_bench                     Google Benchmark timings
//   ./build/atlas_bench --results           the per-mesh table (charts, stretch, packing) vs
//                                           the naive baseline, and PSNR of the textured ones
// The 100,000-face mesh: bunny_closed.obj (59,664 faces) with its first 20,168 faces split at
// their centroid (1 -> 3), colored per vertex so the bake has work to do.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

#include <sys/resource.h>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "nodes/paint/atlas.h"
#include "nodes/paint/atlas_metrics.h"
#include "nodes/paint/bake.h"
#include "nodes/paint/chart_flatten.h"
#include "nodes/paint/chart_pack.h"
#include "tests/nodes/atlas_testing.h"
#if __has_include("nodes/segmentation/normal_cvt.h")
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/smooth_normals.h"
#define PATINA_HAVE_NORMAL_CVT 1
#endif

using namespace patina;
using namespace patina::fixtures;

namespace {

TriMesh mesh_100k() {
  TriMesh src = load_obj(data_path("bunny_closed.obj"));
  MeshArrays m = MeshArrays::from(src);
  std::vector<Vec3> pts = m.points;
  std::vector<std::array<int, 3>> faces;
  const int split = 100000 - int(m.faces.size());  // each split adds 2 faces
  for (int f = 0; f < int(m.faces.size()); ++f) {
    const auto& t = m.faces[f];
    if (2 * f < split) {
      int c = int(pts.size());
      pts.push_back((pts[t[0]] + pts[t[1]] + pts[t[2]]) / 3.0);
      faces.push_back({t[0], t[1], c});
      faces.push_back({t[1], t[2], c});
      faces.push_back({t[2], t[0], c});
    } else {
      faces.push_back(t);
    }
  }
  TriMesh out;
  std::vector<OMesh::VertexHandle> vh;
  for (const auto& p : pts) vh.push_back(out.mesh.add_vertex(p));
  for (const auto& t : faces) out.mesh.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
  out.mesh.update_face_normals();
  Vec3 lo = pts[0], hi = pts[0];
  for (const auto& p : pts) lo.minimize(p), hi.maximize(p);
  for (const auto& p : pts) {
    Vec3 c = p - lo;
    out.vertex_colors.push_back(Vec3(c[0] / (hi[0] - lo[0]), c[1] / (hi[1] - lo[1]), c[2] / (hi[2] - lo[2])));
  }
  out.source_name = "bunny_closed_100k";
  return out;
}

TriMesh load_any(const std::string& name) {
  LoadMeshOptions o;
  if (name == "spot_triangulated.obj") o.texture = "spot_texture.png";
  if (name == "blub_triangulated.obj") o.texture = "blub_texture.png";
  return read_mesh(data_path(name), o);
}

// P_N (smooth-normals + normal-cvt) once the segmentation module is in the tree, else the
// stand-in (26-direction labels of smoothed normals, connected components).
const char* method_name() {
#ifdef PATINA_HAVE_NORMAL_CVT
  return "method (P_N)";
#else
  return "method (stand-in P_N)";
#endif
}
Partition method_partition(const TriMesh& mesh) {
#ifdef PATINA_HAVE_NORMAL_CVT
  return normal_cvt(mesh, smooth_normals(mesh, {}), nullptr, {});
#else
  return standin_partition(mesh);
#endif
}

void BM_Atlas100k(benchmark::State& state) {
  static TriMesh mesh = mesh_100k();
  static Partition part = method_partition(mesh);
  AtlasParams p;
  p.relax = state.range(0) ? ChartRelax::Lscm : ChartRelax::None;
  for (auto _ : state) {
    Atlas a = make_atlas(mesh, part, p);
    benchmark::DoNotOptimize(a.image.pixels.data());
    state.counters["charts"] = double(a.charts.size());
  }
  state.counters["faces"] = double(mesh.num_faces());
}
BENCHMARK(BM_Atlas100k)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_AtlasSpotTextured(benchmark::State& state) {
  static TriMesh mesh = load_any("spot_triangulated.obj");
  static Partition part = method_partition(mesh);
  for (auto _ : state) {
    Atlas a = make_atlas(mesh, part, {});
    benchmark::DoNotOptimize(a.image.pixels.data());
  }
}
BENCHMARK(BM_AtlasSpotTextured)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void print_results() {
  std::printf("| mesh | faces | atlas | charts | L2 stretch | Linf stretch | area dist. | packing | texels/unit | time s |\n");
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const char* name : {"bunny_small.obj", "spot_triangulated.obj", "blub_triangulated.obj", "fandisk.obj",
                           "demosthenes_lowres.obj", "bunny_closed.obj", "bun_zipper.ply", "100k"}) {
    TriMesh mesh = std::strcmp(name, "100k") == 0 ? mesh_100k() : load_any(name);
    Partition part = method_partition(mesh);
    auto t0 = std::chrono::steady_clock::now();
    Atlas a = make_atlas(mesh, part, {});
    const double secs = seconds_since(t0);
    auto row = [&](const char* kind, const AtlasStats& s, double t) {
      std::printf("| %s | %zu | %s | %d | %.4f | %.3f | %.4f | %.3f | %.1f | %s |\n", name, mesh.num_faces(), kind,
                  s.charts, s.l2_stretch, s.linf_stretch, s.area_distortion, s.packing_efficiency,
                  s.texels_per_unit, t >= 0 ? std::to_string(t).substr(0, 5).c_str() : "");
    };
    row(method_name(), atlas_stats(a), secs);
    row("naive baseline", atlas_stats(naive_atlas(MeshArrays::from(mesh), a)), -1);
    AtlasParams proj;
    proj.relax = ChartRelax::None;
    Atlas b = make_atlas_layout(MeshArrays::from(mesh), part.labels, proj);
    row("projection only", atlas_stats(b), -1);
    std::fflush(stdout);
  }
}

double cpu_seconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void print_timing() {
  TriMesh mesh = mesh_100k();
  Partition part = method_partition(mesh);
  std::printf("100k-face mesh: %zu faces, %d regions (%s); 2048x2048, vertex colors baked\n", mesh.num_faces(),
              part.num_regions, method_name());
  for (int run = 0; run < 3; ++run) {
    auto t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    MeshArrays m = MeshArrays::from(mesh);
    const double t_arrays = seconds_since(t0);
    auto flat = flatten_charts(m, part.labels, {});
    const double t_flat = seconds_since(t0);
    Atlas a = make_atlas_layout(m, part.labels, {});  // flattens again, then packs
    const double t_layout = seconds_since(t0) - t_flat;
    auto t1 = std::chrono::steady_clock::now();
    bake_atlas(mesh, a, {});
    const double t_bake = seconds_since(t1);
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    auto t2 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_seconds();
    Atlas full = make_atlas(mesh, part, {});
    const double t_full = seconds_since(t2);
    const double cpu_full = cpu_seconds() - cpu0;
    std::printf("run %d: arrays %.3f s, flatten %.3f s, flatten+pack %.3f s, bake %.3f s (cpu %.2f s for these); "
                "make_atlas end to end %.3f s wall, %.3f s cpu (user+sys, all threads), %zu charts\n",
                run, t_arrays, t_flat - t_arrays, t_layout, t_bake, cpu, t_full, cpu_full, full.charts.size());
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--results") == 0) {
      print_results();
      return 0;
    } else if (std::strcmp(argv[i], "--timing") == 0) {
      print_timing();
      return 0;
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
