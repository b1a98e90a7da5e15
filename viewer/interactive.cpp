// The interactive window: one scene at a time, keys to move between items and color modes,
// click-to-pick. The Session is the state; the interactor style only forwards events to it.
#include <cstdio>
#include <iostream>

#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkCommand.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include "framework/errors.h"
#include "viewer/interactive.h"
#include "viewer/scene.h"
#include "viewer/vtk_data.h"

namespace patina::viewer {

const char* kHelp =
    "n / p   next / previous intermediate\n"
    "c       cycle color mode\n"
    "l       next subdivision level\n"
    "w       wireframe on / off\n"
    "e       edges auto / on / off\n"
    "s       screenshot (PNG in the screenshot dir)\n"
    "r       reset the camera\n"
    "click   pick a face: id, region, region row\n"
    "h       this help          q  quit";

Session::Session(std::vector<ViewItem> items, std::size_t start, ViewOptions options, bool offscreen)
    : items_(std::move(items)), index_(std::min(start, items_.empty() ? 0 : items_.size() - 1)),
      options_(std::move(options)) {
  if (items_.empty()) throw InvalidInput("viewer: nothing to show");
  require_display();
  window_ = vtkSmartPointer<vtkRenderWindow>::New();
  if (offscreen) window_->SetOffScreenRendering(1);
  window_->SetMultiSamples(options_.multisamples);
  window_->SetSize(options_.width, options_.height);
  window_->SetWindowName("patina view");
  help_ = vtkSmartPointer<vtkTextActor>::New();
  help_->SetInput(kHelp);
  auto* tp = help_->GetTextProperty();
  tp->SetFontSize(std::max(12, options_.height / 45));
  tp->SetColor(0.05, 0.05, 0.08);
  tp->SetBackgroundColor(1, 1, 1);
  tp->SetBackgroundOpacity(0.8);
  tp->SetFontFamilyToCourier();
  help_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  help_->GetPositionCoordinate()->SetValue(0.25, 0.35);
  rebuild(false);
}

std::string Session::mode() const { return scene_.mode; }

void Session::rebuild(bool keep_camera) {
  vtkSmartPointer<vtkCamera> saved;
  if (keep_camera && scene_.main) {
    saved = vtkSmartPointer<vtkCamera>::New();
    saved->DeepCopy(scene_.main->GetActiveCamera());
  }
  ViewOptions o = options_;
  o.color_mode = mode_.count(index_) ? mode_[index_] : options_.color_mode;
  int* size = window_->GetSize();
  if (size[0] > 0 && size[1] > 0) o.width = size[0], o.height = size[1];
  try {
    scene_ = build_scene(items_[index_], o);
  } catch (const Error& e) {
    // a bad item shows its error instead of closing the window
    scene_ = Scene{};
    scene_.main = vtkSmartPointer<vtkRenderer>::New();
    scene_.main->SetBackground(0.85, 0.85, 0.87);
    scene_.info = vtkSmartPointer<vtkTextActor>::New();
    scene_.info->SetInput((items_[index_].label + ": " + e.what()).c_str());
    scene_.info->GetTextProperty()->SetColor(0.6, 0.05, 0.05);
    scene_.info->GetTextProperty()->SetFontSize(16);
    scene_.main->AddActor2D(scene_.info);
    std::cerr << items_[index_].label << ": " << e.what() << "\n";
  }
  last_error_.clear();
  attach(window_, scene_, o, !saved);
  if (saved) {
    scene_.main->GetActiveCamera()->DeepCopy(saved);
    scene_.main->ResetCameraClippingRange();
  }
  if (help_visible_) scene_.main->AddActor2D(help_);
  if (interactor_) interactor_->SetRenderWindow(window_);
  window_->Render();
}

bool Session::key(const std::string& k) {
  if (k == "n" || k == "p") {
    const std::size_t n = items_.size();
    index_ = k == "n" ? (index_ + 1) % n : (index_ + n - 1) % n;
    rebuild(false);
    std::printf("%zu/%zu %s [%s]\n", index_ + 1, n, items_[index_].label.c_str(), scene_.mode.c_str());
  } else if (k == "c") {
    auto modes = color_modes(items_[index_]);
    auto it = std::find(modes.begin(), modes.end(), scene_.mode);
    std::size_t next = it == modes.end() ? 0 : (it - modes.begin() + 1) % modes.size();
    mode_[index_] = modes[next];
    rebuild(true);
    std::printf("color mode: %s\n", scene_.mode.c_str());
  } else if (k == "l") {
    if (scene_.num_levels > 0) {
      options_.level = (scene_.level + 1) % scene_.num_levels;
      rebuild(true);
      std::printf("level %d\n", scene_.level);
    }
  } else if (k == "w") {
    options_.wireframe = !options_.wireframe;
    rebuild(true);
  } else if (k == "e") {
    options_.edges = options_.edges == "auto" ? "on" : options_.edges == "on" ? "off" : "auto";
    rebuild(true);
    std::printf("edges: %s\n", options_.edges.c_str());
  } else if (k == "r") {
    rebuild(false);
  } else if (k == "h") {
    help_visible_ = !help_visible_;
    if (help_visible_) scene_.main->AddActor2D(help_);
    else scene_.main->RemoveActor2D(help_);
    window_->Render();
  } else if (k == "s") {
    std::printf("wrote %s\n", save_screenshot().c_str());
  } else {
    return false;
  }
  return true;
}

std::string Session::save_screenshot() {
  std::string name = items_[index_].label.empty() ? "view" : items_[index_].label;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  }
  std::filesystem::path path;
  do {
    path = std::filesystem::path(options_.screenshot_dir) /
           (name + "-" + scene_.mode + "-" + std::to_string(++shots_) + ".png");
  } while (std::filesystem::exists(path));
  window_->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window_);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName(path.string().c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  return path.string();
}

int Session::click(int x, int y) {
  if (!scene_.surface) return -1;
  auto picker = vtkSmartPointer<vtkCellPicker>::New();
  picker->SetTolerance(0.0005);
  picker->PickFromListOn();
  picker->AddPickList(scene_.surface);
  int face = picker->Pick(x, y, 0, scene_.main) ? static_cast<int>(picker->GetCellId()) : -1;
  ViewOptions o = options_;
  o.color_mode = scene_.mode;
  std::string text = describe_face(items_[index_], o, face);
  if (scene_.info) scene_.info->SetInput(text.c_str());
  std::printf("%s\n", text.c_str());
  std::fflush(stdout);
  window_->Render();
  return face;
}

namespace {

class Style : public vtkInteractorStyleTrackballCamera {
 public:
  static Style* New();
  vtkTypeMacro(Style, vtkInteractorStyleTrackballCamera);
  Session* session = nullptr;

  void OnChar() override {
    auto* rwi = this->Interactor;
    std::string k(1, rwi->GetKeyCode());
    if (k == "q" || k == "Q" || rwi->GetKeySym() == std::string("Escape")) {
      rwi->ExitCallback();
      return;
    }
    // our keys replace VTK's defaults (w/s wireframe/surface, p pick, e exit, ...)
    if (!session->key(k) && k != "e" && k != "p" && k != "f" && k != "3" && k != "j" && k != "t" &&
        k != "u" && k != "a") {
      vtkInteractorStyleTrackballCamera::OnChar();
    }
  }
  void OnLeftButtonDown() override {
    this->Interactor->GetEventPosition(down_);
    vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override {
    vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
    int up[2];
    this->Interactor->GetEventPosition(up);
    if (std::abs(up[0] - down_[0]) + std::abs(up[1] - down_[1]) <= 3) session->click(up[0], up[1]);
  }

 private:
  int down_[2] = {0, 0};
};
vtkStandardNewMacro(Style);

}  // namespace

void Session::run() {
  interactor_ = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(window_);
  auto style = vtkSmartPointer<Style>::New();
  style->session = this;
  interactor_->SetInteractorStyle(style);
  interactor_->Initialize();
  window_->Render();
  std::printf("%s [%s]; press h for help\n", items_[index_].label.c_str(), scene_.mode.c_str());
  interactor_->Start();
  interactor_ = nullptr;
}

}  // namespace patina::viewer

namespace patina {

void show(const std::vector<ViewItem>& items, std::size_t start, const ViewOptions& options) {
  if (items.empty()) throw InvalidInput("viewer: nothing to show");
  if (start >= items.size()) {
    throw InvalidInput("viewer: start item " + std::to_string(start) + " of " + std::to_string(items.size()));
  }
  viewer::validate(options);
  if (!options.interactive) {
    // one offscreen render of the start item (e.g. a smoke test of the window path)
    viewer::Session session(items, start, options, /*offscreen=*/true);
    return;
  }
  viewer::Session session(items, start, options, /*offscreen=*/false);
  session.run();
}

}  // namespace patina
