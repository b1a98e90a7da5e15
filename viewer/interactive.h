#pragma once
//! Internal to viewer/: the state of the interactive window, drivable without an event loop
//! (tests send keys and clicks to an offscreen session).
#include <map>
#include <string>
#include <vector>

#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "viewer/scene.h"
#include "viewer/viewer.h"

namespace patina::viewer {

class Session {
 public:
  Session(std::vector<ViewItem> items, std::size_t start, ViewOptions options, bool offscreen);
  //! handles one key (n p c l w e s r h); false when the key is not the viewer's
  bool key(const std::string& k);
  //! picks at window coordinates (origin bottom-left); prints and shows the description
  int click(int x, int y);
  //! writes a PNG of the window into options.screenshot_dir, returns its path
  std::string save_screenshot();
  //! the event loop (returns on q / Escape / window close)
  void run();

  std::size_t index() const { return index_; }
  std::string mode() const;
  const Scene& scene() const { return scene_; }
  const ViewOptions& options() const { return options_; }
  bool help_visible() const { return help_visible_; }
  vtkRenderWindow* window() const { return window_; }

 private:
  void rebuild(bool keep_camera);

  std::vector<ViewItem> items_;
  std::size_t index_ = 0;
  ViewOptions options_;
  std::map<std::size_t, std::string> mode_;  // color mode chosen per item
  Scene scene_;
  vtkSmartPointer<vtkRenderWindow> window_;
  vtkSmartPointer<vtkRenderWindowInteractor> interactor_;
  vtkSmartPointer<vtkTextActor> help_;
  bool help_visible_ = false;
  int shots_ = 0;
  std::string last_error_;
};

}  // namespace patina::viewer
