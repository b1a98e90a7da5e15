#pragma once
//! Internal to viewer/: builds the VTK scene of one ViewItem (actors, renderers, camera), shared
//! by the interactive window, the offscreen screenshots and picking.
#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "viewer/viewer.h"

namespace patina::viewer {

struct Scene {
  vtkSmartPointer<vtkRenderer> main;   //!< the value
  vtkSmartPointer<vtkRenderer> side;   //!< companion (edit before) or texture image; may be null
  double main_viewport[4] = {0, 0, 1, 1};
  double side_viewport[4] = {0, 0, 0, 0};
  vtkSmartPointer<vtkActor> surface;   //!< the pickable main surface (cell id = face id); may be null
  vtkSmartPointer<vtkTextActor> info;  //!< pick info / help text
  std::string mode;                    //!< the resolved color mode
  int level = -1, num_levels = 0;      //!< MultiresSurface level shown, and how many there are
  std::string view = "iso";            //!< camera direction of the main renderer
  bool share_camera = false;           //!< side shows the companion with the main camera
};

//! \throw InvalidInput (unknown mode, missing mesh, sizes that do not match)
Scene build_scene(const ViewItem& item, const ViewOptions& options);
//! places the camera of `renderer` for front|back|left|right|top|bottom|iso and fits the scene
void apply_view(vtkRenderer* renderer, const std::string& view, const double* bounds = nullptr);
//! sets up the cameras of an attached scene (view direction, fit)
void frame(const Scene& scene);
//! zooms and pans the camera so the bounds (default: the visible props) fill `fill` of the viewport
void fit(vtkRenderer* renderer, double fill, const double* bounds = nullptr);
//! a window of options.width x options.height holding the scene's renderers
vtkSmartPointer<vtkRenderWindow> make_window(const Scene& scene, const ViewOptions& options, bool offscreen);
//! replaces the renderers of `win` by the scene's and sizes it
void attach(vtkRenderWindow* win, const Scene& scene, const ViewOptions& options, bool reframe = true);
//! throws IoError when there is no X display to render on (the X11 window would abort)
void require_display();
//! checks width/height/view/edges and throws InvalidInput naming the bad value
void validate(const ViewOptions& options);

}  // namespace patina::viewer
