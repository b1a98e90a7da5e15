// The full frame of the interactive editor on the bunny at L = 4 (467K finest vertices): one
// mouse move of a drag through the real VTK interactor on an offscreen window, i.e. the session
// drag (solve + support re-synthesis), the in-place update of the VTK points and normals, and the
// render. ROI: about a tenth of M_H0's control points. Needs an X server:
//   xvfb-run -a -s "-screen 0 1600x1200x24" ./build/edit_frame_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <vtkCommand.h>

#include "bench/bench_meshes.h"
#include "nodes/domain/extract.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/multires/resample.h"
#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "viewer/edit_window.h"

namespace {

using namespace patina;

// graphs/shape.yaml's stages on bunny_closed, then resample at L = 4 (as bench/resample_bench.cpp)
MultiresSurface bunny_surface() {
  const TriMesh mesh = bench::data_mesh("bunny_closed.obj");
  const FaceField n = smooth_normals(mesh);
  const Constraints c = detect_features(mesh, nullptr);
  const Partition pn = normal_cvt(mesh, n, &c);
  const Generators g = sample_regions(mesh, pn, &c);
  const Partition ps = spatial_cvt(mesh, g, pn, &c);
  const Partition clean = cleanup(mesh, ps, &c, CleanupParams{}).partition;
  const PolyMesh coarse = extract_coarse_mesh(mesh, clean, &c);
  return resample(mesh, clean, coarse, quadrangulate(coarse)).surface;
}

void BM_EditFrame(benchmark::State& state) {
  static EditSession session(bunny_surface());
  ViewOptions o;
  o.width = 800;
  o.height = 600;
  viewer::EditWindow w(session, o, /*offscreen=*/true);
  auto* iren = w.interactor();
  auto event = [&](int x, int y, unsigned long what) {
    iren->SetEventInformation(x, y, 0, 0);
    iren->InvokeEvent(what);
  };
  event(400, 300, vtkCommand::LeftButtonPressEvent);
  event(400, 300, vtkCommand::LeftButtonReleaseEvent);
  if (w.handles().empty()) {
    state.SkipWithError("no surface at the window centre");
    return;
  }
  for (int r = 3; r < 14; ++r) w.key("+");  // 14 rings: ~790 of 7,304 points
  const auto hp = w.to_display(session.surface().levels[0].points[w.handles()[0]]);
  event(int(hp[0]), int(hp[1]), vtkCommand::LeftButtonPressEvent);
  int k = 0;
  for (auto _ : state) {
    ++k;
    event(int(hp[0]) + k % 20, int(hp[1]) + k % 15, vtkCommand::MouseMoveEvent);
  }
  event(int(hp[0]), int(hp[1]), vtkCommand::LeftButtonReleaseEvent);
  state.counters["roi_points"] = double(session.region().roi().size());
  state.counters["finest_vertices"] = double(session.surface().levels.back().points.size());
}
BENCHMARK(BM_EditFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// the render alone (nothing changed): what the frame spends outside the session and the buffers
void BM_EditRenderOnly(benchmark::State& state) {
  static EditSession session(bunny_surface());
  ViewOptions o;
  o.width = 800;
  o.height = 600;
  viewer::EditWindow w(session, o, /*offscreen=*/true);
  for (auto _ : state) w.window()->Render();
}
BENCHMARK(BM_EditRenderOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
