// Domain benchmarks: extract (M_B) and quadrangulate (M_H0) on the meshes in data/, plus the
// H_S / H_V histograms of every mesh (printed before the timings; bench/RESULTS-domain.md).
// Until the segmentation nodes land, the partitions are the test fixtures' farthest-point
// Voronoi regions (same as tests/nodes/extract_test.cpp).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

// the fixtures library is not linked into benchmarks; compile its one source here
#include "tests/fixtures/domain_fixtures.h"

#include "nodes/domain/extract.h"
#include "nodes/domain/quadrangulate.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

struct Case {
  const char* file;
  int regions;
};
const Case kCases[] = {{"bunny_small.obj", 40},       {"bunny_closed.obj", 150}, {"bun_zipper.ply", 150},
                       {"fandisk.obj", 60},           {"demosthenes_lowres.obj", 80},
                       {"blub_triangulated.obj", 60}, {"spot_triangulated.obj", 60}};

struct Loaded {
  TriMesh mesh;
  Partition partition;
};
Loaded& load(const Case& c) {
  static std::map<std::string, Loaded> cache;
  auto it = cache.find(c.file);
  if (it == cache.end()) {
    Loaded l;
    l.mesh = load_with_openmesh(std::string(PATINA_SOURCE_DIR) + "/data/" + c.file);
    l.partition = dom_label_voronoi(l.mesh, c.regions);
    it = cache.emplace(c.file, std::move(l)).first;
  }
  return it->second;
}

void print_histograms() {
  std::printf("| mesh | #F | #CF (regions) | #CV | #CE | chi | loops | M_H0 #F | regular (val 4, 3 on bnd) | max val | median S | H_S [1,1.1) [1.1,1.25) [1.25,1.5) [1.5,2) [2,3) [3,inf] | H_V 2 3 4 5 6 7 8 9 >=10 |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n");
  for (const Case& c : kCases) {
    Loaded& l = load(c);
    PolyMesh m;
    try {
      m = extract_coarse_mesh(l.mesh, l.partition);
    } catch (const std::exception& e) {
      std::printf("| %s | extract failed: %s |\n", c.file, e.what());
      continue;
    }
    QuadMesh q = quadrangulate(m);
    const double edges[] = {1.0, 1.1, 1.25, 1.5, 2.0, 3.0};
    int hs[6] = {0};
    for (double s : q.shape_numbers) {
      int b = 5;
      for (int k = 1; k < 6; ++k)
        if (s < edges[k]) {
          b = k - 1;
          break;
        }
      hs[b]++;
    }
    int hv[9] = {0}, regular = 0, maxv = 0;
    for (std::size_t v = 0; v < q.valences.size(); ++v) {
      const int val = q.valences[v];
      hv[std::clamp(val, 2, 10) - 2]++;
      maxv = std::max(maxv, val);
      regular += val == (q.on_boundary[v] ? 3 : 4);
    }
    std::vector<double> s = q.shape_numbers;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    std::printf("| %s | %zu | %zu | %zu | %zu | %d | %d | %zu | %.1f %% | %d | %.3f | %d %d %d %d %d %d | %d %d %d %d %d %d %d %d %d |\n",
                c.file, l.mesh.mesh.n_faces(), m.faces.size(), m.points.size(), m.edges.size(),
                m.euler_characteristic, m.boundary_loops, q.faces.size(), 100.0 * regular / q.points.size(),
                maxv, s[s.size() / 2], hs[0], hs[1], hs[2], hs[3], hs[4], hs[5], hv[0], hv[1], hv[2], hv[3],
                hv[4], hv[5], hv[6], hv[7], hv[8]);
  }
  std::fflush(stdout);
}

void BM_Extract(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  Loaded& l = load(c);
  for (auto _ : state) benchmark::DoNotOptimize(extract_coarse_mesh(l.mesh, l.partition));
  state.SetLabel(c.file);
}
void BM_Quadrangulate(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  Loaded& l = load(c);
  PolyMesh m = extract_coarse_mesh(l.mesh, l.partition);
  for (auto _ : state) benchmark::DoNotOptimize(quadrangulate(m));
  state.SetLabel(c.file);
}
void BM_ExtractAndQuadrangulate(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  Loaded& l = load(c);
  for (auto _ : state) benchmark::DoNotOptimize(quadrangulate(extract_coarse_mesh(l.mesh, l.partition)));
  state.SetLabel(c.file);
}
BENCHMARK(BM_Extract)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quadrangulate)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractAndQuadrangulate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  print_histograms();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
