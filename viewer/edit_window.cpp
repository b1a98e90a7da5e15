// The interactive editor window (viewer/edit_window.h): VTK buffers updated in place from an
// EditSession, an interactor style that turns left drags near a handle into session drags.
#include "viewer/edit_window.h"

#include <cstdio>
#include <iostream>
#include <set>

#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellPicker.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkOpenGLPolyDataMapper.h>
#include <vtkOpenGLVertexBufferObject.h>
#include <vtkPointData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkTextProperty.h>

#include "framework/errors.h"
#include "viewer/scene.h"
#include "viewer/vtk_data.h"

namespace patina::viewer {

namespace {

const char* kEditHelp =
    "click    pick the control point nearest the surface point (shift: add a handle)\n"
    "drag     near a handle: move the handles; elsewhere: turn the camera\n"
    "m        drag mode: view plane / along the normal / rotate / scale\n"
    "+ / -    more / fewer ROI rings\n"
    "u / y    undo / redo\n"
    "l        next control level\n"
    "h        this help          q  quit";

void set_points(vtkPoints* out, const std::vector<Vec3>& pts) {
  out->SetNumberOfPoints(vtkIdType(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) out->SetPoint(vtkIdType(i), pts[i][0], pts[i][1], pts[i][2]);
  out->Modified();
}

// the control net of a level as lines (each quad edge once)
vtkSmartPointer<vtkPolyData> net_polydata(const MultiresSurface::Level& lv) {
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  set_points(pts, lv.points);
  std::set<std::pair<int, int>> edges;
  for (const auto& q : lv.faces)
    for (int i = 0; i < 4; ++i) edges.insert({std::min(q[i], q[(i + 1) % 4]), std::max(q[i], q[(i + 1) % 4])});
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& [a, b] : edges) {
    const vtkIdType ids[2] = {a, b};
    lines->InsertNextCell(2, ids);
  }
  pd->SetPoints(pts);
  pd->SetLines(lines);
  return pd;
}

vtkSmartPointer<vtkActor> actor_of(vtkPolyData* pd, double r, double g, double b) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(pd);
  mapper->ScalarVisibilityOff();
  auto a = vtkSmartPointer<vtkActor>::New();
  a->SetMapper(mapper);
  a->GetProperty()->SetColor(r, g, b);
  return a;
}

class EditStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static EditStyle* New();
  vtkTypeMacro(EditStyle, vtkInteractorStyleTrackballCamera);
  EditWindow* editor = nullptr;

  void OnChar() override {
    auto* rwi = this->Interactor;
    std::string k(1, rwi->GetKeyCode());
    if (k == "q" || k == "Q" || rwi->GetKeySym() == std::string("Escape")) {
      rwi->ExitCallback();
      return;
    }
    editor->key(k);  // VTK's own keys (w, s, p, e, ...) are not forwarded: they would fight the editor's
  }
  void OnLeftButtonDown() override {
    this->Interactor->GetEventPosition(down_);
    ours_ = editor->press(down_[0], down_[1]);
    if (!ours_) vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnMouseMove() override {
    int p[2];
    this->Interactor->GetEventPosition(p);
    if (ours_) editor->move(p[0], p[1]);
    else vtkInteractorStyleTrackballCamera::OnMouseMove();
  }
  void OnLeftButtonUp() override {
    int up[2];
    this->Interactor->GetEventPosition(up);
    const bool click = std::abs(up[0] - down_[0]) + std::abs(up[1] - down_[1]) <= 3;
    if (ours_) editor->release();
    else vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
    if (click) editor->pick(up[0], up[1], this->Interactor->GetShiftKey() != 0);
    ours_ = false;
  }

 private:
  int down_[2] = {0, 0};
  bool ours_ = false;
};
vtkStandardNewMacro(EditStyle);

}  // namespace

EditWindow::EditWindow(EditSession& session, const ViewOptions& options, bool offscreen)
    : session_(session), options_(options) {
  validate(options_);
  require_display();
  const MultiresSurface& s = session_.surface();
  const int last = int(s.levels.size()) - 1;
  level_ = options_.level >= 0 ? std::min(options_.level, last) : 0;
  window_ = vtkSmartPointer<vtkRenderWindow>::New();
  if (offscreen) window_->SetOffScreenRendering(1);
  window_->SetMultiSamples(options_.multisamples);
  window_->SetSize(options_.width, options_.height);
  window_->SetWindowName("patina edit");
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0.93, 0.93, 0.95);
  window_->AddRenderer(renderer_);
  triangles_ = level_triangles(s, last, s.levels[last].points);
  finest_ = triangles_polydata(s.levels[last].points, triangles_, "finest level");
  vertex_triangles_.assign(s.levels[last].points.size(), {});
  for (std::size_t t = 0; t < triangles_.size(); ++t)
    for (int v : triangles_[t]) vertex_triangles_[v].push_back(int(t));
  // our own vertex normals, updated where points move (VTK's would be recomputed everywhere)
  auto normals = vtkSmartPointer<vtkDoubleArray>::New();
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(vtkIdType(s.levels[last].points.size()));
  finest_->GetPointData()->SetNormals(normals);
  std::vector<int> all(s.levels[last].points.size());
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = int(v);
  update_normals(all);
  surface_ = actor_of(finest_, 0.82, 0.78, 0.70);
  if (last >= 2) {
    preview_level_ = last - 1;
    const auto& pl = s.levels[preview_level_];
    preview_ = triangles_polydata(pl.points, level_triangles(s, preview_level_, pl.points), "preview level");
  }
  if (!options_.lighting) surface_->GetProperty()->LightingOff();
  // fixed coordinates in the GPU buffer: a shift / scale that follows the bounds would requantise
  // every vertex on each drag
  if (auto* m = vtkOpenGLPolyDataMapper::SafeDownCast(surface_->GetMapper()))
    m->SetVBOShiftScaleMethod(vtkOpenGLVertexBufferObject::DISABLE_SHIFT_SCALE);
  renderer_->AddActor(surface_);
  net_ = net_polydata(s.levels[level_]);
  auto net = actor_of(net_, 0.10, 0.25, 0.65);
  net->GetProperty()->SetLineWidth(1.5);
  net->PickableOff();
  renderer_->AddActor(net);
  handle_points_ = vtkSmartPointer<vtkPolyData>::New();
  auto hp = vtkSmartPointer<vtkPoints>::New();
  hp->SetDataTypeToDouble();
  handle_points_->SetPoints(hp);
  handle_points_->SetVerts(vtkSmartPointer<vtkCellArray>::New());
  auto handles = actor_of(handle_points_, 0.85, 0.1, 0.1);
  handles->GetProperty()->SetPointSize(10);
  handles->GetProperty()->RenderPointsAsSpheresOn();
  handles->PickableOff();
  renderer_->AddActor(handles);
  info_ = vtkSmartPointer<vtkTextActor>::New();
  info_->GetTextProperty()->SetFontSize(std::max(12, options_.height / 50));
  info_->GetTextProperty()->SetColor(0.1, 0.1, 0.12);
  info_->SetDisplayPosition(8, 8);
  renderer_->AddActor2D(info_);
  apply_view(renderer_, options_.view, finest_->GetBounds());
  status("level " + std::to_string(level_) + ": click the surface to pick a handle (h: help)");
  interactor_ = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(window_);
  auto style = vtkSmartPointer<EditStyle>::New();
  style->editor = this;
  interactor_->SetInteractorStyle(style);
  interactor_->Initialize();
  window_->Render();
}

EditWindow::~EditWindow() = default;

void EditWindow::status(const std::string& text) { info_->SetInput(text.c_str()); }

std::string EditWindow::mode_name() const {
  switch (mode_) {
    case DragMode::Plane: return "move in the view plane";
    case DragMode::Normal: return "move along the normal";
    case DragMode::Rotate: return "rotate about the view direction";
    case DragMode::Scale: return "scale";
  }
  return "";
}

std::array<double, 2> EditWindow::to_display(const Vec3& p) const {
  renderer_->SetWorldPoint(p[0], p[1], p[2], 1.0);
  renderer_->WorldToDisplay();
  const double* d = renderer_->GetDisplayPoint();
  return {d[0], d[1]};
}

void EditWindow::reselect() {
  if (handles_.empty()) return;
  try {
    session_.select(level_, handles_, roi_);
    status("level " + std::to_string(level_) + ": " + std::to_string(handles_.size()) + " handle(s), ROI " +
           std::to_string(session_.region().roi().size()) + " points (" + std::to_string(roi_.rings) + " rings)" +
           ", drag: " + mode_name());
  } catch (const InvalidInput& e) {
    handles_.clear();
    status(e.what());
    std::cerr << e.what() << "\n";
  }
  refresh_net();
  window_->Render();
}

int EditWindow::pick(int x, int y, bool add) {
  auto picker = vtkSmartPointer<vtkCellPicker>::New();
  picker->SetTolerance(0.0005);
  picker->PickFromListOn();
  picker->AddPickList(surface_);
  if (!picker->Pick(x, y, 0, renderer_)) return -1;
  double hit[3];
  picker->GetPickPosition(hit);
  const auto& pts = session_.surface().levels[level_].points;
  int best = -1;
  double best_d = 1e300;
  for (int v = 0; v < int(pts.size()); ++v) {
    const double d = (pts[v] - Vec3(hit[0], hit[1], hit[2])).sqrnorm();
    if (d < best_d) best_d = d, best = v;
  }
  if (!add) handles_.clear();
  if (std::find(handles_.begin(), handles_.end(), best) == handles_.end()) handles_.push_back(best);
  reselect();
  std::printf("handles on level %d:", level_);
  for (int h : handles_) std::printf(" %d", h);
  std::printf("\n");
  std::fflush(stdout);
  return best;
}

bool EditWindow::press(int x, int y) {
  if (handles_.empty() || !session_.has_selection()) return false;
  const auto& pts = session_.surface().levels[level_].points;
  bool near = false;
  Vec3 c(0, 0, 0);
  for (int h : handles_) {
    const auto d = to_display(pts[h]);
    near |= std::hypot(d[0] - x, d[1] - y) <= 20;
    c += pts[h];
  }
  if (!near) return false;
  anchor_ = c / double(handles_.size());
  renderer_->SetWorldPoint(anchor_[0], anchor_[1], anchor_[2], 1.0);
  renderer_->WorldToDisplay();
  depth_ = renderer_->GetDisplayPoint()[2];
  press_[0] = x, press_[1] = y;
  dragging_ = true;
  return true;
}

namespace {
Vec3 display_to_world(vtkRenderer* r, double x, double y, double z) {
  r->SetDisplayPoint(x, y, z);
  r->DisplayToWorld();
  const double* w = r->GetWorldPoint();
  return Vec3(w[0] / w[3], w[1] / w[3], w[2] / w[3]);
}
}  // namespace

void EditWindow::show_preview(bool on) {
  if (!preview_) return;
  auto* mapper = vtkPolyDataMapper::SafeDownCast(surface_->GetMapper());
  mapper->SetInputData(on ? preview_.Get() : finest_.Get());
}

void EditWindow::move(int x, int y) {
  if (!dragging_) return;
  EditTransform t;
  const Vec3 w0 = display_to_world(renderer_, press_[0], press_[1], depth_);
  switch (mode_) {
    case DragMode::Plane: t.translate = display_to_world(renderer_, x, y, depth_) - w0; break;
    case DragMode::Normal: {
      const double per_pixel = (display_to_world(renderer_, press_[0], press_[1] + 1, depth_) - w0).norm();
      t.normal_offset = (y - press_[1]) * per_pixel;
      break;
    }
    case DragMode::Rotate: {
      double dir[3];
      renderer_->GetActiveCamera()->GetDirectionOfProjection(dir);
      t.rotate_axis = Vec3(dir[0], dir[1], dir[2]);
      t.rotate_deg = std::clamp(0.5 * (x - press_[0]), -360.0, 360.0);
      break;
    }
    case DragMode::Scale: t.scale = std::pow(2.0, (y - press_[1]) / 200.0); break;
  }
  if (preview_) {
    session_.drag(t);
    if (mapper_shows_finest()) show_preview(true);
    const auto& p = session_.surface().levels[preview_level_].points;
    auto* pts = preview_->GetPoints();
    for (int w : session_.support(preview_level_)) pts->SetPoint(w, p[w][0], p[w][1], p[w][2]);
    pts->Modified();
    preview_->Modified();
    refresh_net();
    window_->Render();
  } else {
    refresh(session_.drag(t));
  }
}

bool EditWindow::mapper_shows_finest() const {
  return vtkPolyDataMapper::SafeDownCast(surface_->GetMapper())->GetInput() == finest_.Get();
}

void EditWindow::release() {
  if (!dragging_) return;
  dragging_ = false;
  session_.release();
  if (preview_ && !mapper_shows_finest()) {
    show_preview(false);
    refresh(session_.last_changed());  // the finest level, full detail
  }
}

void EditWindow::drag(int from_x, int from_y, int to_x, int to_y) {
  if (!press(from_x, from_y)) return;
  move(to_x, to_y);
  release();
}

void EditWindow::refresh_net() {
  const auto& s = session_.surface();
  set_points(net_->GetPoints(), s.levels[level_].points);
  auto* hp = handle_points_->GetPoints();
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  hp->SetNumberOfPoints(vtkIdType(handles_.size()));
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    const Vec3& p = s.levels[level_].points[handles_[i]];
    hp->SetPoint(vtkIdType(i), p[0], p[1], p[2]);
    const vtkIdType id = vtkIdType(i);
    verts->InsertNextCell(1, &id);
  }
  hp->Modified();
  handle_points_->SetVerts(verts);
  handle_points_->Modified();
}

void EditWindow::update_normals(const std::vector<int>& vertices) {
  const auto& p = session_.surface().levels.back().points;
  auto* n = finest_->GetPointData()->GetNormals();
  for (int v : vertices) {
    Vec3 sum(0, 0, 0);
    for (int t : vertex_triangles_[v]) {
      const auto& f = triangles_[t];
      sum += OpenMesh::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
    }
    const double l = sum.norm();
    if (l > 0) sum /= l;
    n->SetTuple3(v, sum[0], sum[1], sum[2]);
  }
  n->Modified();
}

void EditWindow::refresh(const std::vector<int>& changed) {
  const auto& fine = session_.surface().levels.back().points;
  auto* pts = finest_->GetPoints();
  if (changed.empty()) {
    set_points(pts, fine);
  } else {
    for (int w : changed) pts->SetPoint(w, fine[w][0], fine[w][1], fine[w][2]);
    pts->Modified();
  }
  // normals of the changed points and of their neighbours across the triangles around them
  std::vector<int> ring;
  if (changed.empty()) {
    ring.resize(fine.size());
    for (std::size_t v = 0; v < ring.size(); ++v) ring[v] = int(v);
  } else {
    std::vector<char> mark(fine.size(), 0);
    for (int w : changed)
      for (int t : vertex_triangles_[w])
        for (int v : triangles_[t])
          if (!mark[v]) mark[v] = 1, ring.push_back(v);
  }
  update_normals(ring);
  if (preview_ && changed.empty()) set_points(preview_->GetPoints(), session_.surface().levels[preview_level_].points);
  finest_->Modified();
  refresh_net();
  window_->Render();
}

bool EditWindow::key(const std::string& k) {
  if (k == "+" || k == "=" || k == "-") {
    roi_.rings = std::max(0, roi_.rings + (k == "-" ? -1 : 1));
    reselect();
  } else if (k == "m") {
    mode_ = DragMode((int(mode_) + 1) % 4);
    status("drag: " + mode_name());
    window_->Render();
  } else if (k == "u" || k == "y") {
    const bool ok = k == "u" ? session_.undo() : session_.redo();
    status(std::string(k == "u" ? "undo" : "redo") + (ok ? "" : ": nothing to do"));
    refresh({});
  } else if (k == "l") {
    const int nl = int(session_.surface().levels.size());
    level_ = (level_ + 1) % nl;
    handles_.clear();
    const auto fresh = net_polydata(session_.surface().levels[level_]);
    net_->ShallowCopy(fresh);
    status("level " + std::to_string(level_) + ": click the surface to pick a handle");
    refresh_net();
    window_->Render();
  } else if (k == "h") {
    status(kEditHelp);
    window_->Render();
  } else {
    return false;
  }
  return true;
}

void EditWindow::run() {
  window_->Render();
  std::printf("patina edit: press h for help, q to quit\n");
  interactor_->Start();
}

}  // namespace patina::viewer

namespace patina {

void edit_interactively(EditSession& session, const ViewOptions& options) {
  viewer::EditWindow w(session, options, /*offscreen=*/false);
  w.run();
}

}  // namespace patina
