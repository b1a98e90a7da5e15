// Hausdorff distance, 10^6 samples per direction, between bunny_closed (60K triangles) and a
// ~1M-triangle surface: bunny_closed split 1-to-4 twice (edge midpoints) with a small random
// displacement of every new vertex (0.05 % of the bbox diagonal), about the size of the
// resample node's L = 4 surface.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <map>
#include <random>

#include <benchmark/benchmark.h>

#include "nodes/metrics/hausdorff.h"

using namespace patina;

namespace {

TriangleSoup load(const std::string& name) {
  OMesh m;
  const std::string path = std::string(PATINA_SOURCE_DIR) + "/data/" + name;
  if (!OpenMesh::IO::read_mesh(m, path)) throw std::runtime_error("cannot read " + path);
  return soup_from_mesh(m);
}

// 1-to-4 midpoint split (a test fixture, not a subdivision scheme of the library)
TriangleSoup split4(const TriangleSoup& s, double displacement, std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(-displacement, displacement);
  TriangleSoup r;
  r.points = s.points;
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    r.points.push_back((s.points[a] + s.points[b]) * 0.5 + Vec3(u(g), u(g), u(g)));
    return mid[key] = static_cast<int>(r.points.size()) - 1;
  };
  for (const auto& f : s.triangles) {
    const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
    r.triangles.push_back({f[0], a, c});
    r.triangles.push_back({f[1], b, a});
    r.triangles.push_back({f[2], c, b});
    r.triangles.push_back({a, b, c});
  }
  return r;
}

struct Fixture {
  TriangleSoup bunny, fine;
  Fixture() {
    bunny = load("bunny_closed.obj");
    std::mt19937_64 g(1);
    const double d = 0.0005 * referenced_bbox(bunny).diagonal();
    fine = split4(split4(bunny, d, g), d, g);
  }
};
const Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_Hausdorff(benchmark::State& state) {
  const auto& f = fixture();
  HausdorffParams p;
  p.samples = state.range(0);
  p.threads = static_cast<int>(state.range(1));
  HausdorffResult r;
  for (auto _ : state) {
    r = hausdorff(f.bunny, f.fine, p);
    benchmark::DoNotOptimize(r.max);
  }
  state.counters["fine_triangles"] = double(f.fine.triangles.size());
  state.counters["max_sampled_pct_diag"] = 100 * r.max / r.diag_a;
  state.counters["max_lower_pct_diag"] = 100 * r.max_lower / r.diag_a;
  state.counters["max_upper_pct_diag"] = 100 * r.max_upper / r.diag_a;
  state.counters["splits"] = double(r.forward_bound.splits + r.backward_bound.splits);
  state.counters["cuts"] = double(r.forward_bound.cuts + r.backward_bound.cuts);
  state.counters["fwd_samples"] = double(r.forward.samples);
  state.counters["bwd_samples"] = double(r.backward.samples);
}
BENCHMARK(BM_Hausdorff)->Args({1000000, 2})->Args({1000000, 1})->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_BuildIndexFine(benchmark::State& state) {
  const auto& f = fixture();
  for (auto _ : state) {
    ClosestPointIndex idx(f.fine);
    benchmark::DoNotOptimize(&idx);
  }
}
BENCHMARK(BM_BuildIndexFine)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_SamplesFine(benchmark::State& state) {
  const auto& f = fixture();
  for (auto _ : state) {
    auto s = metro_samples(f.fine, 1000000, 1, 1);
    benchmark::DoNotOptimize(s.points.data());
  }
}
BENCHMARK(BM_SamplesFine)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
