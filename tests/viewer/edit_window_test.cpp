// The interactive editor driven offscreen through the real VTK interactor with synthesised
// events (run under `xvfb-run -a`): keys, a click that picks a handle, a drag that moves it. The
// drag changes the image where the handle is, and no pixel more than 10 px away from the
// projected ROI support (before and after the drag) changes.
#include <gtest/gtest.h>

#include <cmath>

#include <vtkCommand.h>
#include <vtkImageData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkWindowToImageFilter.h>

#include "tests/nodes/resample_fixtures.h"
#include "viewer/edit_window.h"

namespace patina {
namespace {

std::vector<unsigned char> grab(vtkRenderWindow* w) {
  w->Render();
  auto f = vtkSmartPointer<vtkWindowToImageFilter>::New();
  f->SetInput(w);
  f->SetInputBufferTypeToRGB();
  f->ReadFrontBufferOff();
  f->Update();
  auto* a = vtkUnsignedCharArray::SafeDownCast(f->GetOutput()->GetPointData()->GetScalars());
  return std::vector<unsigned char>(a->GetPointer(0), a->GetPointer(0) + a->GetNumberOfValues());
}

TEST(EditWindow, ADragThroughTheInteractorChangesOnlyTheRoiSupport) {
  auto d = fixtures::cube_sphere(12, 0.08);
  ResampleParams rp;
  rp.levels = 3;
  EditSession session(resample(d.mesh, d.partition, d.coarse, d.quads, rp).surface);
  ViewOptions o;
  o.width = 400;
  o.height = 300;
  o.multisamples = 0;
  o.view = "front";
  o.level = 1;
  // unlit, as the other viewer tests: with VTK's lighting, moving the points changes the shading
  // of distant, unmoved triangles by a few grey levels (their normals and the light are fixed;
  // not explained yet), which would hide what this test checks
  o.lighting = false;
  viewer::EditWindow w(session, o, /*offscreen=*/true);
  auto* iren = w.interactor();
  auto event = [&](int x, int y, unsigned long what) {
    iren->SetEventInformation(x, y, 0, 0);
    iren->InvokeEvent(what);
  };
  for (int i = 0; i < 2; ++i) {
    iren->SetKeyEventInformation(0, 0, '-', 0, "minus");
    iren->InvokeEvent(vtkCommand::CharEvent);
  }
  EXPECT_EQ(w.rings(), 1);
  event(200, 150, vtkCommand::LeftButtonPressEvent);
  event(200, 150, vtkCommand::LeftButtonReleaseEvent);
  ASSERT_EQ(w.handles().size(), 1u);
  const int handle = w.handles()[0];
  const MultiresSurface before_surface = session.surface();
  const auto before = grab(w.window());
  const auto hp = w.to_display(before_surface.levels[1].points[handle]);
  const int x0 = int(std::lround(hp[0])), y0 = int(std::lround(hp[1]));
  event(x0, y0, vtkCommand::LeftButtonPressEvent);
  event(x0 + 30, y0 + 20, vtkCommand::MouseMoveEvent);
  event(x0 + 30, y0 + 20, vtkCommand::LeftButtonReleaseEvent);
  ASSERT_EQ(session.step_params().size(), 1u);
  const auto after = grab(w.window());
  // on release the finest level is drawn again, with the session's points (the drag itself drew
  // the lighter preview level)
  const auto& fine = session.surface().levels.back().points;
  ASSERT_EQ(w.finest()->GetNumberOfPoints(), vtkIdType(fine.size()));
  int stale = 0;
  for (std::size_t v = 0; v < fine.size(); ++v) {
    double p[3];
    w.finest()->GetPoint(vtkIdType(v), p);
    stale += Vec3(p[0], p[1], p[2]) != fine[v];
  }
  EXPECT_EQ(stale, 0);
  ASSERT_EQ(before.size(), after.size());
  ASSERT_EQ(before.size(), std::size_t(3 * o.width * o.height));
  // the projected support: finest points recomputed, the ROI's control points and the net's
  // edges at them, before and after; grown by 10 px
  std::vector<char> near(o.width * o.height, 0);
  auto mark = [&](const Vec3& p) {
    const auto q = w.to_display(p);
    for (int dy = -10; dy <= 10; ++dy)
      for (int dx = -10; dx <= 10; ++dx) {
        const int x = int(std::floor(q[0])) + dx, y = int(std::floor(q[1])) + dy;
        if (dx * dx + dy * dy <= 121 && x >= 0 && y >= 0 && x < o.width && y < o.height) near[y * o.width + x] = 1;
      }
  };
  for (const MultiresSurface* s : {&before_surface, &session.surface()}) {
    for (int v : session.last_changed()) mark(s->levels.back().points[v]);
    std::vector<char> in_roi(s->levels[1].points.size(), 0);
    for (int v : session.region().roi()) in_roi[v] = 1;
    for (const auto& q : s->levels[1].faces)
      for (int i = 0; i < 4; ++i) {
        const int a = q[i], b = q[(i + 1) % 4];
        if (!in_roi[a] && !in_roi[b]) continue;
        for (int k = 0; k <= 64; ++k) mark(s->levels[1].points[a] * (1 - k / 64.0) + s->levels[1].points[b] * (k / 64.0));
      }
  }
  int changed_near_handle = 0, changed = 0, changed_far = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const std::size_t i = 3 * std::size_t(y * o.width + x);
      const bool c = before[i] != after[i] || before[i + 1] != after[i + 1] || before[i + 2] != after[i + 2];
      changed += c;
      changed_far += c && !near[y * o.width + x];
      changed_near_handle += c && std::hypot(x - hp[0], y - hp[1]) <= 8;
    }
  EXPECT_GT(changed_near_handle, 0);
  EXPECT_GT(changed, 200);
  EXPECT_EQ(changed_far, 0);
  int unmarked = 0;
  for (char c : near) unmarked += !c;
  EXPECT_GT(unmarked, o.width * o.height / 4) << "the support covers too much of the image to test anything";
  // undo through a key restores the image
  iren->SetKeyEventInformation(0, 0, 'u', 0, "u");
  iren->InvokeEvent(vtkCommand::CharEvent);
  EXPECT_EQ(session.surface().levels.back().points, before_surface.levels.back().points);
  // 'm' twice: rotate drags; 'm' once more: scale drags
  auto key = [&](char c) {
    iren->SetKeyEventInformation(0, 0, c, 0, std::string(1, c).c_str());
    iren->InvokeEvent(vtkCommand::CharEvent);
  };
  key('m');
  key('m');
  ASSERT_EQ(w.drag_mode(), viewer::EditWindow::DragMode::Rotate);
  w.drag(x0, y0, x0 + 40, y0);
  key('m');
  w.drag(x0, y0, x0, y0 - 100);
  const auto steps = session.step_params();
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_DOUBLE_EQ(steps[0].rotate_deg, 20.0);
  EXPECT_DOUBLE_EQ(steps[1].scale, std::pow(2.0, -0.5));
}

}  // namespace
}  // namespace patina
