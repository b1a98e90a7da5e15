// resample / analysis / edit timings on the closed bunny (issue 5: resample at L = 4 under
// 3 s on 2 cores). The segmentation and base-domain stages run once, outside the timings.
//   ./build/resample_bench --benchmark_min_time=1x
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "nodes/cleanup.h"
#include "nodes/edit.h"
#include "nodes/extract.h"
#include "nodes/normal_cvt.h"
#include "nodes/quadrangulate.h"
#include "nodes/resample.h"
#include "nodes/sample_regions.h"
#include "nodes/smooth_normals.h"
#include "nodes/spatial_cvt.h"

namespace {

using namespace patina;

struct Inputs {
  TriMesh mesh;
  Partition partition;
  PolyMesh coarse;
  QuadMesh quads;
};

const Inputs& bunny() {
  static const Inputs in = [] {
    Inputs x;
    x.mesh = read_mesh(std::string(PATINA_SOURCE_DIR) + "/data/bunny_closed.obj");
    const FaceField n = smooth_normals(x.mesh);
    const Partition pn = normal_cvt(x.mesh, n, nullptr);
    const Generators g = sample_regions(x.mesh, pn, nullptr);
    const Partition ps = spatial_cvt(x.mesh, g, pn, nullptr);
    x.partition = cleanup(x.mesh, ps, nullptr).partition;
    x.coarse = extract_coarse_mesh(x.mesh, x.partition);
    x.quads = quadrangulate(x.coarse);
    return x;
  }();
  return in;
}

void BM_ResampleBunny(benchmark::State& state) {
  const Inputs& in = bunny();
  ResampleParams p;
  p.levels = int(state.range(0));
  std::size_t finest = 0;
  for (auto _ : state) {
    auto r = resample(in.mesh, in.partition, in.coarse, in.quads, p);
    finest = r.surface.levels.back().points.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["M_H0_quads"] = double(in.quads.faces.size());
  state.counters["finest_vertices"] = double(finest);
}
BENCHMARK(BM_ResampleBunny)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EditBunny(benchmark::State& state) {
  const Inputs& in = bunny();
  static const MultiresSurface s = resample(in.mesh, in.partition, in.coarse, in.quads).surface;
  EditParams p;
  p.vertices = {0};
  p.normal_offset = 0.05;
  for (auto _ : state) benchmark::DoNotOptimize(edit_surface(s, p));
}
BENCHMARK(BM_EditBunny)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
