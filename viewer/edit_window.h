#pragma once
//! Internal to viewer/: the interactive editor of `patina edit` (docs/editing.md). The finest
//! level of an EditSession's surface is shaded, the control net of the control level drawn over
//! it, the handles in red. A click on the surface picks the nearest control point as the handle
//! (shift adds one); a left drag that starts near a handle transforms the handles by the drag
//! mode ('m' cycles): move in the view plane, move along their average normal (vertical motion),
//! rotate about the view direction through their centroid (horizontal motion, 0.5 degree per
//! pixel), scale about their centroid (vertical motion, x2 per 200 pixels). Each mouse move is
//! one EditSession::drag() and only the changed points of the VTK buffers are rewritten; while a
//! drag lasts, a lighter level (the finest's parent, a quarter of its faces) is drawn, and the
//! finest level again on release. Keys:
//! + / - ROI rings, u undo, y redo, l next control level, h help, q quit. Other drags turn the
//! camera. Drivable without an event loop (tests send synthesised events to an offscreen window).
#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkPolyData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "nodes/multires/edit_session.h"
#include "viewer/viewer.h"

namespace patina::viewer {

class EditWindow {
 public:
  EditWindow(EditSession& session, const ViewOptions& options, bool offscreen);
  ~EditWindow();

  //! the control point nearest to the surface point under window pixel (x, y) (origin
  //! bottom-left), made the handle (added to the handles with `add`); -1 when the pixel shows
  //! no surface
  int pick(int x, int y, bool add);
  //! a drag of the handles from window pixel `from` to `to` (press, one move, release)
  void drag(int from_x, int from_y, int to_x, int to_y);
  //! handles one key; false when it is not the editor's
  bool key(const std::string& k);
  //! window pixel of a world point
  std::array<double, 2> to_display(const Vec3& p) const;

  vtkRenderWindow* window() const { return window_; }
  vtkRenderWindowInteractor* interactor() const { return interactor_; }
  //! the finest level's VTK data (points updated in place)
  vtkPolyData* finest() const { return finest_; }
  const std::vector<int>& handles() const { return handles_; }
  int rings() const { return roi_.rings; }
  enum class DragMode { Plane, Normal, Rotate, Scale };
  DragMode drag_mode() const { return mode_; }
  //! the event loop (returns on q / Escape / window close)
  void run();

  // used by the interactor style
  bool press(int x, int y);
  void move(int x, int y);
  void release();

 private:
  void reselect();
  void refresh(const std::vector<int>& finest_changed);
  void refresh_net();
  void status(const std::string& text);
  std::string mode_name() const;

  EditSession& session_;
  ViewOptions options_;
  RoiSpec roi_;
  int level_ = 0;
  std::vector<int> handles_;
  DragMode mode_ = DragMode::Plane;
  bool dragging_ = false;
  int press_[2] = {0, 0};
  Vec3 anchor_{0, 0, 0};  // the handles' centroid at the press
  double depth_ = 0;      // its display depth
  vtkSmartPointer<vtkRenderWindow> window_;
  vtkSmartPointer<vtkRenderWindowInteractor> interactor_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> finest_, preview_, net_, handle_points_;
  int preview_level_ = -1;  // drawn while dragging (-1: none, the finest level is drawn)
  void show_preview(bool on);
  bool mapper_shows_finest() const;
  vtkSmartPointer<vtkActor> surface_;
  std::vector<std::array<int, 3>> triangles_;       // of the finest level
  std::vector<std::vector<int>> vertex_triangles_;  // per finest vertex
  void update_normals(const std::vector<int>& vertices);
  vtkSmartPointer<vtkTextActor> info_;
};

}  // namespace patina::viewer
