// resample / analysis / edit timings on the closed bunny (target: resample at L = 4 under
// 3 s on 2 cores) and on a ~1M-face input (the bunny after two Loop subdivision steps,
// OpenMesh LoopT, 955K faces: under 60 s and 4 GiB). The segmentation and base-domain stages
// run once, outside the timings, with graphs/shape.yaml's cleanup tolerances.
//   ./build/resample_bench --benchmark_filter=Bunny
//   ./build/resample_bench --benchmark_filter=Million   # peak_rss_MiB: the whole process
//   ./build/resample_bench --benchmark_filter=EditSession --benchmark_repetitions=5
//       # variational editing at L = 4: ROI setup (factorisation) and one drag update (solve +
//       # support re-synthesis) with an ROI of about a tenth of M_H0's control points
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/multires/edit.h"
#include "nodes/multires/edit_session.h"
#include "nodes/domain/extract.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/multires/resample.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "bench/bench_meshes.h"

namespace {

using namespace patina;

struct Inputs {
  TriMesh mesh;
  Partition partition;
  PolyMesh coarse;
  QuadMesh quads;
};

Inputs prepare(int loop_steps) {
  Inputs x;
  x.mesh = bench::data_mesh("bunny_closed.obj", loop_steps);
  // the stages of graphs/shape.yaml with its parameters
  const FaceField n = smooth_normals(x.mesh);
  const Constraints c = detect_features(x.mesh, nullptr);
  const Partition pn = normal_cvt(x.mesh, n, &c);
  const Generators g = sample_regions(x.mesh, pn, &c);
  const Partition ps = spatial_cvt(x.mesh, g, pn, &c);
  x.partition = cleanup(x.mesh, ps, &c, CleanupParams{}).partition;  // shape.yaml: the defaults
  x.coarse = extract_coarse_mesh(x.mesh, x.partition, &c);
  x.quads = quadrangulate(x.coarse);
  return x;
}

const Inputs& bunny() {
  static const Inputs in = prepare(0);
  return in;
}

void BM_ResampleMillion(benchmark::State& state) {
  static const Inputs in = prepare(2);
  ResampleParams p;
  p.levels = 4;
  std::size_t finest = 0;
  for (auto _ : state) {
    auto r = resample(in.mesh, in.partition, in.coarse, in.quads, p);
    finest = r.surface.levels.back().points.size();
    benchmark::DoNotOptimize(r);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["input_faces"] = double(in.mesh.num_faces());
  state.counters["M_H0_quads"] = double(in.quads.faces.size());
  state.counters["finest_vertices"] = double(finest);
  state.counters["peak_rss_MiB"] = double(ru.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_ResampleMillion)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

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

const MultiresSurface& bunny_surface() {
  const Inputs& in = bunny();
  static const MultiresSurface s = resample(in.mesh, in.partition, in.coarse, in.quads).surface;
  return s;
}

// rings around control point 0 of M_H0 until the ROI holds a tenth of the control points
RoiSpec tenth_roi(const MultiresSurface& s) {
  RoiSpec roi;
  for (roi.rings = 1;; ++roi.rings)
    if (VariationalRegion(s.levels[0], 0, {0}, roi).roi().size() * 10 >= s.levels[0].points.size()) return roi;
}

void BM_EditSessionSetup(benchmark::State& state) {
  const MultiresSurface& s = bunny_surface();
  EditSession session(s);
  const RoiSpec roi = tenth_roi(s);
  for (auto _ : state) session.select(0, {0}, roi);
  state.counters["roi_points"] = double(session.region().roi().size());
  state.counters["control_points"] = double(s.levels[0].points.size());
  state.counters["rings"] = roi.rings;
}
BENCHMARK(BM_EditSessionSetup)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EditSessionDrag(benchmark::State& state) {
  const MultiresSurface& s = bunny_surface();
  EditSession session(s);
  session.select(0, {0}, tenth_roi(s));
  EditTransform t;
  std::size_t changed = 0;
  int k = 0;
  for (auto _ : state) {
    t.normal_offset = 0.001 * (++k % 50);
    changed = session.drag(t).size();
  }
  state.counters["finest_recomputed"] = double(changed);
  state.counters["finest_vertices"] = double(s.levels.back().points.size());
}
BENCHMARK(BM_EditSessionDrag)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
