#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <vtkCellPicker.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include "framework/errors.h"
#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/scene.h"
#include "viewer/viewer.h"
#include "viewer/vtk_data.h"

namespace patina {

using viewer::type_of;

bool is_viewable(const ViewItem& item) {
  if (!item.value) return false;
  const std::string t = type_of(item);
  if (t == FaceField::kTypeName || t == Partition::kTypeName || t == Constraints::kTypeName) {
    return item.mesh != nullptr;
  }
  if (t == ErrorField::kTypeName) return true;
  if (t == Atlas::kTypeName) return true;
  return t == TriMesh::kTypeName || t == Generators::kTypeName || t == PolyMesh::kTypeName ||
         t == QuadMesh::kTypeName || t == MultiresSurface::kTypeName || t == Image::kTypeName;
}

std::vector<std::string> color_modes(const ViewItem& item) {
  const std::string t = type_of(item);
  const Value& v = *item.value;
  if (t == TriMesh::kTypeName) {
    const auto& m = value_as<TriMesh>(v);
    std::vector<std::string> modes;
    if (m.texture.width > 0 && m.corner_uvs.size() == 3 * m.num_faces()) modes.push_back("texture");
    if (m.vertex_colors.size() == m.num_vertices() && m.num_vertices() > 0) modes.push_back("colors");
    modes.push_back("shaded");
    modes.push_back("normals");
    if (item.partition && item.partition->labels.size() == m.num_faces()) modes.push_back("regions");
    if (item.companion && item.companion->type_name() == TriMesh::kTypeName &&
        value_as<TriMesh>(*item.companion).num_vertices() == m.num_vertices()) {
      modes.push_back("displacement");
    }
    return modes;
  }
  if (t == FaceField::kTypeName) return {"field", "shaded"};
  if (t == Partition::kTypeName) return {"regions", "region-normals"};
  if (t == Generators::kTypeName) return {"regions", "plain"};
  if (t == Constraints::kTypeName) return {"tags"};
  if (t == PolyMesh::kTypeName) return {"tubes", "faces"};
  if (t == QuadMesh::kTypeName) {
    const auto& q = value_as<QuadMesh>(v);
    std::vector<std::string> modes{"shape"};
    if (q.valences.size() == q.points.size() && !q.points.empty()) modes.push_back("valence");
    if (q.face_coarse.size() == q.faces.size() && !q.faces.empty()) modes.push_back("coarse");
    modes.push_back("shaded");
    return modes;
  }
  if (t == MultiresSurface::kTypeName) {
    const auto& s = value_as<MultiresSurface>(v);
    std::vector<std::string> modes{"shape", "shaded"};
    if (!s.finest_colors.empty()) modes.push_back("colors");
    return modes;
  }
  if (t == Image::kTypeName) return {"image"};
  if (t == ErrorField::kTypeName) return {"error", "shaded"};
  if (t == Atlas::kTypeName) return {"texture", "charts"};
  throw InvalidInput("viewer: cannot draw values of type " + t + " ('" + item.label + "')");
}

namespace {

// One offscreen window per process, reused: a GL context per render is slow under Xvfb, and
// every window holds an X connection (the server allows few).
vtkSmartPointer<vtkRenderWindow> render_offscreen(const viewer::Scene& scene, const ViewOptions& o) {
  static vtkSmartPointer<vtkRenderWindow> win;
  viewer::require_display();
  if (!win) win = viewer::make_window(scene, o, /*offscreen=*/true);
  viewer::attach(win, scene, o);
  win->Render();
  return win;
}

void write_png(vtkRenderWindow* win, const std::string& path, const std::string& what) {
  auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw IoError(path + ": cannot write the screenshot of '" + what + "': directory " + parent.string() +
                  " does not exist");
  }
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName(path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (writer->GetErrorCode() != 0 || !f) {
    if (f) std::fclose(f);
    throw IoError(path + ": cannot write the screenshot of '" + what +
                  "'; check that the directory exists and is writable");
  }
  std::fclose(f);
}

std::string fmt_vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v[0], v[1], v[2]);
  return buf;
}

std::string region_row(const Partition& p, int face) {
  if (face < 0 || static_cast<std::size_t>(face) >= p.labels.size()) return "";
  int r = p.labels[face];
  std::ostringstream s;
  s << "region " << r;
  if (r >= 0 && static_cast<std::size_t>(r) < p.regions.size()) {
    const auto& row = p.regions[r];
    s << ": faces " << row.faces << ", area " << row.area << ", normal " << fmt_vec(row.normal)
      << ", center " << fmt_vec(row.center) << ", parent " << row.parent;
  }
  return s.str();
}

}  // namespace

void screenshot(const ViewItem& item, const ViewOptions& options, const std::string& png_path) {
  auto scene = viewer::build_scene(item, options);
  auto win = render_offscreen(scene, options);
  write_png(win, png_path, item.label);
}

std::vector<int> pick_faces(const ViewItem& item, const ViewOptions& options,
                            const std::vector<std::array<int, 2>>& pixels) {
  auto scene = viewer::build_scene(item, options);
  for (const auto& p : pixels) {
    if (p[0] < 0 || p[1] < 0 || p[0] >= options.width || p[1] >= options.height) {
      throw InvalidInput("viewer: pixel (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) +
                         ") is outside the " + std::to_string(options.width) + "x" +
                         std::to_string(options.height) + " image");
    }
  }
  std::vector<int> faces(pixels.size(), -1);
  if (!scene.surface) return faces;
  auto win = render_offscreen(scene, options);
  auto picker = vtkSmartPointer<vtkCellPicker>::New();
  picker->SetTolerance(0.0005);
  picker->PickFromListOn();
  picker->AddPickList(scene.surface);
  const double* vp = scene.main_viewport;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const double x = pixels[i][0] + 0.5, y = options.height - 1 - pixels[i][1] + 0.5;  // VTK: bottom-left
    if (x < vp[0] * options.width || x > vp[2] * options.width || y < vp[1] * options.height ||
        y > vp[3] * options.height) {
      continue;
    }
    if (picker->Pick(x, y, 0, scene.main)) faces[i] = static_cast<int>(picker->GetCellId());
  }
  return faces;
}

int pick_face(const ViewItem& item, const ViewOptions& options, int px, int py) {
  return pick_faces(item, options, {{px, py}}).front();
}

std::string describe_face(const ViewItem& item, const ViewOptions& options, int face) {
  if (face < 0) return "no face";
  const std::string t = type_of(item);
  const Value& v = *item.value;
  std::ostringstream s;
  const Partition* part = item.partition.get();
  if (t == Partition::kTypeName) part = &value_as<Partition>(v);
  if (t == QuadMesh::kTypeName) {
    const auto& q = value_as<QuadMesh>(v);
    s << "quad " << face;
    if (static_cast<std::size_t>(face) < q.faces.size()) {
      double sn = q.shape_numbers.size() == q.faces.size()
                      ? q.shape_numbers[face]
                      : viewer::shape_numbers(q.points, {q.faces[face]})[0];
      s << ", shape number " << sn;
    }
    if (static_cast<std::size_t>(face) < q.face_coarse.size()) s << ", coarse face " << q.face_coarse[face];
    return s.str();
  }
  if (t == MultiresSurface::kTypeName) {
    int l = 0;
    const auto& lv = viewer::select_level(value_as<MultiresSurface>(v), options.level, &l);
    s << "level " << l << " quad " << face;
    if (static_cast<std::size_t>(face) < lv.faces.size()) {
      const auto& q = lv.faces[face];
      s << ", shape number " << viewer::shape_number(lv.points[q[0]], lv.points[q[1]], lv.points[q[2]], lv.points[q[3]]);
    }
    return s.str();
  }
  if (t == PolyMesh::kTypeName && (options.color_mode == "faces" || !item.mesh)) {
    const auto& pm = value_as<PolyMesh>(v);
    s << "coarse face " << face;
    if (static_cast<std::size_t>(face) < pm.faces.size()) s << ", " << pm.faces[face].size() << " corners";
    if (static_cast<std::size_t>(face) < pm.face_region.size()) s << ", region " << pm.face_region[face];
    return s.str();
  }
  s << "face " << face;
  if (t == ErrorField::kTypeName) {
    const auto& e = value_as<ErrorField>(v);
    if (static_cast<std::size_t>(face) < e.triangles.size()) {
      double mx = 0;
      for (int k : e.triangles[face]) {
        if (k >= 0 && static_cast<std::size_t>(k) < e.error.size()) mx = std::max(mx, e.error[k]);
      }
      s << ", max vertex error " << mx;
      if (e.normalizer > 0) s << " (" << mx / e.normalizer * 100 << " % of diag)";
    }
    return s.str();
  }
  if (t == Atlas::kTypeName) {
    const auto& a = value_as<Atlas>(v);
    if (static_cast<std::size_t>(face) < a.face_chart.size()) {
      int c = a.face_chart[face];
      s << ", chart " << c;
      if (c >= 0 && static_cast<std::size_t>(c) < a.charts.size()) {
        const auto& ch = a.charts[c];
        s << "\nchart " << c << ": region " << ch.region << ", faces " << ch.faces << ", area " << ch.area_3d
          << ", uv area " << ch.area_uv << " texels, rect " << ch.x << "," << ch.y << " " << ch.w << "x" << ch.h
          << (ch.relaxed ? ", relaxed" : "");
      }
    }
    if (part) {
      std::string row = region_row(*part, face);
      if (!row.empty()) s << "\n" << row;
    }
    return s.str();
  }
  if (t == FaceField::kTypeName) {
    const auto& f = value_as<FaceField>(v);
    if (static_cast<std::size_t>(face) < f.values.size()) s << ", value " << fmt_vec(f.values[face]);
  }
  if (part) {
    std::string row = region_row(*part, face);
    if (!row.empty()) s << "\n" << row;
  }
  return s.str();
}

std::vector<std::filesystem::path> render_all(const std::vector<ViewItem>& items,
                                              const std::filesystem::path& dir,
                                              const ViewOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create the render directory: " + ec.message());
  std::vector<std::filesystem::path> out;
  std::map<std::string, int> used;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!is_viewable(items[i])) continue;
    std::string name = items[i].label;
    for (char& c : name) {
      bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                c == '_' || c == '-';
      if (!ok) c = '_';
    }
    if (name.empty()) name = "item" + std::to_string(i);
    int n = ++used[name];
    if (n > 1) name += "-" + std::to_string(n);
    auto path = dir / (name + ".png");
    screenshot(items[i], options, path.string());
    out.push_back(path);
  }
  return out;
}

}  // namespace patina
