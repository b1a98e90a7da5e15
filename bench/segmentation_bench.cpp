// Segmentation timings: each node on the closed bunny (60K faces) and on a
// ~1M-face mesh made by two Loop subdivision steps of it (OpenMesh LoopT), 2 cores.
//   ./build/segmentation_bench                       # all
//   ./build/segmentation_bench --benchmark_filter=Million   # peak RSS of the 1M run alone
//   ./build/segmentation_bench --cleanup-variants    # cleanup's regions / failing per mesh and
//                                                    # parameter variant (docs/segmentation.md)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>

#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/geometry/partition_util.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "bench/bench_meshes.h"

using namespace patina;

namespace {

struct Data {
  TriMesh mesh;
  FaceField normals;
  Partition pn, ps;
  Generators gens;
};

Data& data(int which) {
  static std::unique_ptr<Data> d[2];
  if (!d[which]) {
    d[which] = std::make_unique<Data>();
    d[which]->mesh = bench::data_mesh("bunny_closed.obj", which == 0 ? 0 : 2);
    d[which]->normals = smooth_normals(d[which]->mesh);
    d[which]->pn = normal_cvt(d[which]->mesh, d[which]->normals, nullptr);
    d[which]->gens = sample_regions(d[which]->mesh, d[which]->pn, nullptr);
    d[which]->ps = spatial_cvt(d[which]->mesh, d[which]->gens, d[which]->pn, nullptr);
  }
  return *d[which];
}

void counters(benchmark::State& st, const Data& d) {
  st.counters["faces"] = double(d.mesh.num_faces());
  st.counters["P_N"] = d.pn.num_regions;
  st.counters["P_S"] = d.ps.num_regions;
  rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  st.counters["peak_MiB"] = double(ru.ru_maxrss) / 1024.0;
}

void NormalCvt(benchmark::State& st) {
  Data& d = data(int(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(normal_cvt(d.mesh, d.normals, nullptr));
  counters(st, d);
}
void SampleRegions(benchmark::State& st) {
  Data& d = data(int(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(sample_regions(d.mesh, d.pn, nullptr));
  counters(st, d);
}
void SpatialCvt(benchmark::State& st) {
  Data& d = data(int(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(spatial_cvt(d.mesh, d.gens, d.pn, nullptr));
  counters(st, d);
}
void Cleanup(benchmark::State& st) {
  Data& d = data(int(st.range(0)));
  int regions = 0, failing = 0;
  for (auto _ : st) {
    CleanupResult r = cleanup(d.mesh, d.ps, nullptr);
    regions = r.partition.num_regions;
    failing = r.failing;
  }
  counters(st, d);
  st.counters["cleaned"] = regions;
  st.counters["failing"] = failing;
}
// normal-cvt -> sample-regions -> spatial-cvt (the P_S pipeline, without normals smoothing)
void SegmentationPS(benchmark::State& st) {
  Data& d = data(int(st.range(0)));
  for (auto _ : st) {
    Partition pn = normal_cvt(d.mesh, d.normals, nullptr);
    Generators g = sample_regions(d.mesh, pn, nullptr);
    benchmark::DoNotOptimize(spatial_cvt(d.mesh, g, pn, nullptr));
  }
  counters(st, d);
}
// ... plus cleanup
void SegmentationAll(benchmark::State& st) {
  Data& d = data(int(st.range(0)));
  for (auto _ : st) {
    Partition pn = normal_cvt(d.mesh, d.normals, nullptr);
    Generators g = sample_regions(d.mesh, pn, nullptr);
    Partition ps = spatial_cvt(d.mesh, g, pn, nullptr);
    benchmark::DoNotOptimize(cleanup(d.mesh, ps, nullptr));
  }
  counters(st, d);
}

}  // namespace

#define BUNNY(f) BENCHMARK(f)->Name(#f "/bunny")->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2)
#define MILLION(f) BENCHMARK(f)->Name(#f "/Million")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)
BUNNY(NormalCvt);
BUNNY(SampleRegions);
BUNNY(SpatialCvt);
BUNNY(Cleanup);
BUNNY(SegmentationPS);
BUNNY(SegmentationAll);
MILLION(NormalCvt);
MILLION(SampleRegions);
MILLION(SpatialCvt);
MILLION(Cleanup);
MILLION(SegmentationPS);
MILLION(SegmentationAll);

namespace {

// the five acceptance meshes through the whole segmentation, then cleanup with each
// parameter variant of docs/segmentation.md; regions / failing (cleanup's own count), rounds,
// merges, cleanup wall time
int cleanup_variants() {
  struct Variant {
    const char* name;
    CleanupParams p;
  };
  std::vector<Variant> vs;
  auto add = [&](const char* name, auto&& edit) {
    CleanupParams p;
    edit(p);
    vs.push_back({name, p});
  };
  add("defaults", [](CleanupParams&) {});
  add("merge_back: false", [](CleanupParams& p) { p.merge_back = false; });
  add("plane_tol_edges: 0", [](CleanupParams& p) { p.plane_tol_edges = 0; });
  add("convex_tol_edges: 0", [](CleanupParams& p) { p.convex_tol_edges = 0; });
  add("both floors 0", [](CleanupParams& p) { p.plane_tol_edges = p.convex_tol_edges = 0; });
  add("both floors 1", [](CleanupParams& p) { p.plane_tol_edges = p.convex_tol_edges = 1; });
  add("merge_across_parents: true", [](CleanupParams& p) { p.merge_across_parents = true; });
  std::printf("| mesh | faces | P_S | variant | regions | failing | rounds | merges | cleanup s |\n|---|---:|---:|---|---:|---:|---:|---:|---:|\n");
  for (const char* file : {"bunny_closed.obj", "bun_zipper.ply", "fandisk.obj", "demosthenes_lowres.obj",
                           "spot_triangulated.obj"}) {
    const TriMesh m = bench::data_mesh(file);
    const FaceField n = smooth_normals(m);
    Constraints feat;
    const Constraints* c = nullptr;
    if (std::strcmp(file, "fandisk.obj") == 0) feat = detect_features(m, nullptr), c = &feat;
    const Partition pn = normal_cvt(m, n, c);
    const Partition ps = spatial_cvt(m, sample_regions(m, pn, c), pn, c);
    for (const auto& v : vs) {
      const auto t0 = std::chrono::steady_clock::now();
      const CleanupResult r = cleanup(m, ps, c, v.p);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("| %s | %zu | %d | %s | %d | %d | %d | %d | %.3f |\n", file, m.num_faces(), ps.num_regions, v.name,
                  r.partition.num_regions, r.failing, r.rounds, r.merges, s);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--cleanup-variants") == 0) return cleanup_variants();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
