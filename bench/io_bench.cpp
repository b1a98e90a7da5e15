// load-mesh and smooth-normals on the bundled scans. Run: ./build/io_bench
#include <benchmark/benchmark.h>

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <tbb/global_control.h>

#include "nodes/io/mesh_io.h"
#include "nodes/segmentation/smooth_normals.h"

namespace {
using namespace patina;

std::string data(const char* f) { return std::string(PATINA_SOURCE_DIR) + "/data/" + f; }

void BM_ReadMesh(benchmark::State& st, const char* file) {
  for (auto _ : st) benchmark::DoNotOptimize(read_mesh(data(file)));
}
// the same file through OpenMesh's plain read_mesh (no validation), for comparison
void BM_OpenMeshRead(benchmark::State& st, const char* file) {
  for (auto _ : st) {
    OMesh m;
    OpenMesh::IO::read_mesh(m, data(file));
    benchmark::DoNotOptimize(m.n_faces());
  }
}
void BM_SmoothNormals(benchmark::State& st, const char* file) {
  static TriMesh m = read_mesh(data(file));
  tbb::global_control c(tbb::global_control::max_allowed_parallelism, std::size_t(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(smooth_normals(m));
}

BENCHMARK_CAPTURE(BM_ReadMesh, bunny_closed_obj, "bunny_closed.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenMeshRead, bunny_closed_obj, "bunny_closed.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadMesh, bun_zipper_ply, "bun_zipper.ply")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenMeshRead, bun_zipper_ply, "bun_zipper.ply")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SmoothNormals, bunny_closed_obj, "bunny_closed.obj")
    ->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
