#include "viewer/scene.h"
#include "viewer/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkColorTransferFunction.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkLightKit.h>
#include <vtkPlaneSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRendererCollection.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTexture.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include "framework/errors.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/palette.h"
#include "viewer/vtk_data.h"

namespace patina::viewer {


using scene_detail::Builder;

void require_display() {
  // VTK's X11 window aborts the process without a display; say what to do instead
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d) {
    throw IoError("viewer: no X display (DISPLAY is not set); VTK renders, even offscreen, need one: "
                  "run under `xvfb-run -a patina ...` on a headless machine");
  }
}

void validate(const ViewOptions& o) {
  if (o.width < 16 || o.width > 8192 || o.height < 16 || o.height > 8192) {
    throw InvalidInput("viewer: image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                       " is outside 16x16 .. 8192x8192; pass e.g. --size 1200x900");
  }
  static const std::set<std::string> views = {"front", "back", "left", "right", "top", "bottom", "iso"};
  if (!views.count(o.view)) {
    throw InvalidInput("viewer: unknown view '" + o.view + "'; use front, back, left, right, top, bottom or iso");
  }
  if (o.edges != "auto" && o.edges != "on" && o.edges != "off") {
    throw InvalidInput("viewer: edges must be auto, on or off, got '" + o.edges + "'");
  }
  if (!(o.shape_max > 1)) {
    throw InvalidInput("viewer: shape_max must be > 1 (1 = square), got " + std::to_string(o.shape_max));
  }
}

void apply_view(vtkRenderer* r, const std::string& view, const double* bounds) {
  auto* cam = r->GetActiveCamera();
  // front looks down -Z with +Y up (the bunny's and most scans' convention)
  double dir[3] = {0, 0, 1}, up[3] = {0, 1, 0};
  if (view == "back") dir[2] = -1;
  else if (view == "left") { dir[0] = -1; dir[2] = 0; }
  else if (view == "right") { dir[0] = 1; dir[2] = 0; }
  else if (view == "top") { dir[1] = 1; dir[2] = 0; up[1] = 0; up[2] = -1; }
  else if (view == "bottom") { dir[1] = -1; dir[2] = 0; up[1] = 0; up[2] = 1; }
  else if (view == "iso") { dir[0] = 0.55; dir[1] = 0.45; dir[2] = 0.7; }
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(dir[0], dir[1], dir[2]);
  cam->SetViewUp(up[0], up[1], up[2]);
  if (bounds) r->ResetCamera(const_cast<double*>(bounds));
  else r->ResetCamera();
  fit(r, 0.86, bounds);
}

void fit(vtkRenderer* r, double fill, const double* bounds) {
  // ResetCamera fits the bounding sphere, which leaves flat or long models small: zoom until
  // the projected bounding box fills `fill` of the viewport, centred
  double b[6];
  if (bounds) std::copy(bounds, bounds + 6, b);
  else r->ComputeVisiblePropBounds(b);
  if (!(b[1] >= b[0])) return;
  auto* cam = r->GetActiveCamera();
  for (int iter = 0; iter < 3; ++iter) {
    r->ResetCameraClippingRange(b);
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (int c = 0; c < 8; ++c) {
      double x = b[c & 1], y = b[2 + ((c >> 1) & 1)], z = b[4 + ((c >> 2) & 1)];
      r->WorldToView(x, y, z);
      lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x);
      lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
    }
    double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]) / 2;
    if (!(extent > 1e-9)) return;
    // pan so the box is centred (view coords are [-1, 1] across the viewport)
    double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    double fp[3], pos[3];
    cam->GetFocalPoint(fp);
    cam->GetPosition(pos);
    double center[3] = {0, 0, 0};
    r->SetViewPoint(cx, cy, 0);
    r->ViewToWorld();
    double w[4];
    r->GetWorldPoint(w);
    if (w[3] != 0) {
      for (int k = 0; k < 3; ++k) center[k] = w[k] / w[3];
      // move along the view plane only: keep the depth of the focal point
      double dir[3] = {fp[0] - pos[0], fp[1] - pos[1], fp[2] - pos[2]};
      double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
      for (double& d : dir) d /= len;
      double off[3] = {center[0] - fp[0], center[1] - fp[1], center[2] - fp[2]};
      double along = off[0] * dir[0] + off[1] * dir[1] + off[2] * dir[2];
      for (int k = 0; k < 3; ++k) off[k] -= along * dir[k];
      cam->SetFocalPoint(fp[0] + off[0], fp[1] + off[1], fp[2] + off[2]);
      cam->SetPosition(pos[0] + off[0], pos[1] + off[1], pos[2] + off[2]);
    }
    double aspect[2];
    r->GetAspect(aspect);
    // view x spans the width, y the height; the limiting one decides
    double ex = (hi[0] - lo[0]) / 2, ey = (hi[1] - lo[1]) / 2;
    double need = std::max(ex, ey);
    (void)aspect;
    cam->Zoom(fill / need);
  }
  r->ResetCameraClippingRange(b);
}

void frame(const Scene& scene) {
  for (auto* r : {scene.main.Get(), scene.side.Get()}) {
    if (r) r->ComputeAspect();
  }
  if (!scene.share_camera) {
    apply_view(scene.main, scene.view);
    if (scene.side) apply_view(scene.side, "front");
    return;
  }
  // before/after share one camera, fitted to the union of both
  scene.side->SetActiveCamera(scene.main->GetActiveCamera());
  double a[6], b[6];
  scene.main->ComputeVisiblePropBounds(a);
  scene.side->ComputeVisiblePropBounds(b);
  double u[6] = {std::min(a[0], b[0]), std::max(a[1], b[1]), std::min(a[2], b[2]),
                 std::max(a[3], b[3]), std::min(a[4], b[4]), std::max(a[5], b[5])};
  apply_view(scene.main, scene.view, u);
}

void attach(vtkRenderWindow* win, const Scene& scene, const ViewOptions& o, bool reframe) {
  std::vector<vtkRenderer*> old;
  auto* rens = win->GetRenderers();
  rens->InitTraversal();
  while (auto* r = rens->GetNextItem()) old.push_back(r);
  for (auto* r : old) win->RemoveRenderer(r);
  win->SetSize(o.width, o.height);
  scene.main->SetViewport(const_cast<double*>(scene.main_viewport));
  win->AddRenderer(scene.main);
  if (scene.side) {
    scene.side->SetViewport(const_cast<double*>(scene.side_viewport));
    win->AddRenderer(scene.side);
  }
  if (reframe) frame(scene);
}

vtkSmartPointer<vtkRenderWindow> make_window(const Scene& scene, const ViewOptions& o, bool offscreen) {
  auto win = vtkSmartPointer<vtkRenderWindow>::New();
  if (offscreen) win->SetOffScreenRendering(1);
  win->SetMultiSamples(o.multisamples);
  win->SetWindowName("patina view");
  attach(win, scene, o);
  return win;
}

Scene build_scene(const ViewItem& item, const ViewOptions& options) {
  validate(options);
  return Builder(item, options).build();
}

}  // namespace patina::viewer
