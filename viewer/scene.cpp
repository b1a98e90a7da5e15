#include "viewer/scene.h"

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

namespace {

constexpr double kSurfaceGray[3] = {0.80, 0.80, 0.78};
constexpr double kUnderlayGray[3] = {0.88, 0.88, 0.86};
constexpr double kEdgeColor[3] = {0.12, 0.12, 0.14};
constexpr double kTextColor[3] = {0.10, 0.10, 0.12};

double diagonal(const std::vector<Vec3>& pts) {
  if (pts.empty()) return 1;
  Vec3 lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo.minimize(p);
    hi.maximize(p);
  }
  double d = (hi - lo).norm();
  return d > 0 ? d : 1;
}

std::vector<Vec3> mesh_points(const OMesh& m) {
  std::vector<Vec3> pts(m.n_vertices());
  for (auto vh : m.vertices()) pts[vh.idx()] = m.point(vh);
  return pts;
}

vtkSmartPointer<vtkUnsignedCharArray> colors_array(const std::vector<Rgb>& c) {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName("colors");
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (int k = 0; k < 3; ++k) a->SetTypedComponent(static_cast<vtkIdType>(i), k, c[i][k]);
  }
  return a;
}

vtkSmartPointer<vtkDoubleArray> scalar_array(const std::vector<double>& v) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName("scalar");
  a->SetNumberOfTuples(static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    a->SetValue(static_cast<vtkIdType>(i), std::isfinite(v[i]) ? v[i] : 1e30);
  }
  return a;
}

vtkSmartPointer<vtkColorTransferFunction> transfer(const std::vector<std::array<double, 4>>& map) {
  auto ctf = vtkSmartPointer<vtkColorTransferFunction>::New();
  for (const auto& p : map) ctf->AddRGBPoint(p[0], p[1], p[2], p[3]);
  ctf->ClampingOn();
  return ctf;
}

Rgb rgb01(const Vec3& c) {
  Rgb o;
  for (int k = 0; k < 3; ++k) {
    double v = std::isfinite(c[k]) ? std::clamp(c[k], 0.0, 1.0) : 0.0;
    o[k] = static_cast<std::uint8_t>(std::lround(v * 255));
  }
  return o;
}

Rgb mix_white(const Rgb& c, double t) {
  Rgb o;
  for (int k = 0; k < 3; ++k) o[k] = static_cast<std::uint8_t>(std::lround(c[k] + (255 - c[k]) * t));
  return o;
}

// Adjacency of labelled faces given as vertex loops (faces sharing an edge, different labels).
std::vector<std::vector<int>> loop_adjacency(const std::vector<std::vector<int>>& loops,
                                             const std::vector<int>& labels, int n) {
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (std::size_t f = 0; f < loops.size(); ++f) {
    const auto& l = loops[f];
    for (std::size_t i = 0; i < l.size(); ++i) {
      int a = l[i], b = l[(i + 1) % l.size()];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
    }
  }
  std::vector<std::set<int>> adj(n);
  for (const auto& [e, fs] : edge_faces) {
    for (int a : fs) {
      for (int b : fs) {
        int la = labels[a], lb = labels[b];
        if (la != lb && la >= 0 && lb >= 0 && la < n && lb < n) adj[la].insert(lb);
      }
    }
  }
  std::vector<std::vector<int>> out(n);
  for (int i = 0; i < n; ++i) out[i].assign(adj[i].begin(), adj[i].end());
  return out;
}

class Builder {
 public:
  Builder(const ViewItem& item, const ViewOptions& o) : item_(item), o_(o) {
    scene_.main = vtkSmartPointer<vtkRenderer>::New();
  }

  Scene build() {
    const std::string type = type_of(item_);
    auto modes = color_modes(item_);
    scene_.mode = o_.color_mode.empty() ? modes.front() : o_.color_mode;
    if (std::find(modes.begin(), modes.end(), scene_.mode) == modes.end()) {
      std::string list;
      for (const auto& m : modes) list += (list.empty() ? "" : ", ") + m;
      throw InvalidInput("viewer: color mode '" + scene_.mode + "' does not apply to '" + item_.label +
                         "' (" + type + "); its modes are: " + list);
    }
    const Value& v = *item_.value;
    if (type == TriMesh::kTypeName) trimesh(value_as<TriMesh>(v));
    else if (type == FaceField::kTypeName) facefield(value_as<FaceField>(v));
    else if (type == Partition::kTypeName) partition(value_as<Partition>(v));
    else if (type == Generators::kTypeName) generators(value_as<Generators>(v));
    else if (type == Constraints::kTypeName) constraints(value_as<Constraints>(v));
    else if (type == PolyMesh::kTypeName) polymesh(value_as<PolyMesh>(v));
    else if (type == QuadMesh::kTypeName) quadmesh(value_as<QuadMesh>(v));
    else if (type == MultiresSurface::kTypeName) multires(value_as<MultiresSurface>(v));
    else if (type == Image::kTypeName) image(value_as<Image>(v));
    else if (type == ErrorField::kTypeName) error_field(value_as<ErrorField>(v));
    else if (type == Atlas::kTypeName) atlas(value_as<Atlas>(v));
    else throw InvalidInput("viewer: cannot draw values of type " + type + " ('" + item_.label + "')");
    decorate();
    return scene_;
  }

 private:
  // --- surfaces -----------------------------------------------------------------------------
  bool edges_for(std::size_t faces) const {
    if (o_.edges == "on") return true;
    if (o_.edges == "off") return false;
    // auto: edges when a face covers more than ~150 pixels of a view filling a third of the window
    double px_per_face = 0.35 * o_.width * o_.height / std::max<std::size_t>(faces, 1);
    return px_per_face > 150;
  }

  vtkSmartPointer<vtkActor> surface_actor(vtkPolyData* pd, bool edges, vtkRenderer* ren = nullptr) {
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    if (!edges && pd->GetNumberOfPolys() > 0) {
      // smooth shading for dense scans; cells keep their order, so cell id = face id
      auto normals = vtkSmartPointer<vtkPolyDataNormals>::New();
      normals->SetInputData(pd);
      normals->ComputePointNormalsOn();
      normals->ComputeCellNormalsOff();
      normals->SplittingOn();
      normals->SetFeatureAngle(50);
      normals->ConsistencyOff();
      normals->AutoOrientNormalsOff();
      mapper->SetInputConnection(normals->GetOutputPort());
    } else {
      mapper->SetInputData(pd);
    }
    mapper->ScalarVisibilityOff();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    auto* p = actor->GetProperty();
    p->SetColor(kSurfaceGray[0], kSurfaceGray[1], kSurfaceGray[2]);
    p->SetAmbient(0.12);
    p->SetDiffuse(0.85);
    p->SetSpecular(0.12);
    p->SetSpecularPower(25);
    if (edges) {
      p->SetInterpolationToFlat();
      p->EdgeVisibilityOn();
      p->SetEdgeColor(kEdgeColor[0], kEdgeColor[1], kEdgeColor[2]);
      p->SetLineWidth(1.0);
    }
    if (o_.wireframe) p->SetRepresentationToWireframe();
    lighting(actor);
    (ren ? ren : scene_.main.Get())->AddActor(actor);
    return actor;
  }

  void lighting(vtkActor* a) const {
    if (!o_.lighting) {
      a->GetProperty()->LightingOff();
      a->GetProperty()->SetAmbient(1);
      a->GetProperty()->SetDiffuse(0);
      a->GetProperty()->SetSpecular(0);
    }
  }

  static void direct_colors(vtkActor* a, vtkPolyData* pd, const std::vector<Rgb>& c, bool cells) {
    auto arr = colors_array(c);
    if (cells) pd->GetCellData()->SetScalars(arr);
    else pd->GetPointData()->SetScalars(arr);
    auto* m = a->GetMapper();
    m->ScalarVisibilityOn();
    m->SetColorModeToDirectScalars();
    if (cells) m->SetScalarModeToUseCellData();
    else m->SetScalarModeToUsePointData();
  }

  void mapped_colors(vtkActor* a, vtkPolyData* pd, const std::vector<double>& v, bool cells,
                     const std::vector<std::array<double, 4>>& map, const std::string& bar_title) {
    auto arr = scalar_array(v);
    if (cells) pd->GetCellData()->SetScalars(arr);
    else pd->GetPointData()->SetScalars(arr);
    auto ctf = transfer(map);
    auto* m = a->GetMapper();
    m->ScalarVisibilityOn();
    m->SetLookupTable(ctf);
    m->SetColorModeToMapScalars();
    m->SetScalarRange(map.front()[0], map.back()[0]);
    m->UseLookupTableScalarRangeOff();
    if (cells) m->SetScalarModeToUseCellData();
    else m->SetScalarModeToUsePointData();
    if (o_.scalar_bar) {
      auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
      bar->SetLookupTable(ctf);
      bar->SetTitle(bar_title.c_str());
      bar->SetNumberOfLabels(5);
      bar->SetLabelFormat("%.3g");
      bar->SetMaximumWidthInPixels(std::max(80, o_.width / 9));
      bar->SetMaximumHeightInPixels(std::max(120, o_.height / 2));
      bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
      bar->GetPositionCoordinate()->SetValue(0.86, 0.25);
      bar->SetWidth(0.13);
      bar->SetBarRatio(0.25);
      bar->SetHeight(0.5);
      for (auto* tp : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
        tp->SetColor(kTextColor[0], kTextColor[1], kTextColor[2]);
        tp->ShadowOff();
        tp->BoldOff();
        tp->ItalicOff();
        tp->SetFontSize(std::max(10, o_.height / 50));
      }
      bar->UnconstrainedFontSizeOn();
      scene_.main->AddActor2D(bar);
    }
  }

  void main_surface(vtkPolyData* pd, std::size_t faces) {
    scene_.surface = surface_actor(pd, edges_for(faces));
  }

  // --- overlays -----------------------------------------------------------------------------
  void tubes(const std::vector<Vec3>& pts, const std::vector<std::vector<int>>& lines, double radius,
             const double color[3], vtkRenderer* ren = nullptr) {
    if (lines.empty()) return;
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    for (const auto& p : pts) points->InsertNextPoint(p[0], p[1], p[2]);
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& l : lines) {
      std::vector<vtkIdType> ids(l.begin(), l.end());
      cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(points);
    pd->SetLines(cells);
    auto tube = vtkSmartPointer<vtkTubeFilter>::New();
    tube->SetInputData(pd);
    tube->SetRadius(radius);
    tube->SetNumberOfSides(10);
    tube->CappingOn();
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(tube->GetOutputPort());
    mapper->ScalarVisibilityOff();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(color[0], color[1], color[2]);
    actor->GetProperty()->SetSpecular(0.3);
    actor->GetProperty()->SetSpecularPower(30);
    actor->PickableOff();
    lighting(actor);
    (ren ? ren : scene_.main.Get())->AddActor(actor);
  }

  void spheres(const std::vector<Vec3>& centers, const std::vector<Rgb>& colors, double radius) {
    if (centers.empty()) return;
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    for (const auto& p : centers) points->InsertNextPoint(p[0], p[1], p[2]);
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(points);
    pd->GetPointData()->SetScalars(colors_array(colors));
    auto sphere = vtkSmartPointer<vtkSphereSource>::New();
    sphere->SetRadius(radius);
    sphere->SetThetaResolution(16);
    sphere->SetPhiResolution(12);
    auto mapper = vtkSmartPointer<vtkGlyph3DMapper>::New();
    mapper->SetInputData(pd);
    mapper->SetSourceConnection(sphere->GetOutputPort());
    mapper->ScalingOff();
    mapper->OrientOff();
    mapper->ScalarVisibilityOn();
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetSpecular(0.35);
    actor->GetProperty()->SetSpecularPower(40);
    actor->PickableOff();
    lighting(actor);
    scene_.main->AddActor(actor);
  }

  // region boundaries of labelled triangles as thin dark lines
  void label_boundaries(const OMesh& m, const std::vector<int>& labels) {
    std::vector<std::vector<int>> lines;
    for (auto eh : m.edges()) {
      auto h0 = m.halfedge_handle(eh, 0), h1 = m.halfedge_handle(eh, 1);
      auto f0 = m.face_handle(h0), f1 = m.face_handle(h1);
      if (!f0.is_valid() || !f1.is_valid() || labels[f0.idx()] == labels[f1.idx()]) continue;
      lines.push_back({m.from_vertex_handle(h0).idx(), m.to_vertex_handle(h0).idx()});
    }
    if (lines.empty()) return;
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    for (auto vh : m.vertices()) {
      auto p = m.point(vh);
      points->InsertNextPoint(p[0], p[1], p[2]);
    }
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& l : lines) {
      vtkIdType ids[2] = {l[0], l[1]};
      cells->InsertNextCell(2, ids);
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(points);
    pd->SetLines(cells);
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(pd);
    mapper->ScalarVisibilityOff();
    // pull lines slightly towards the camera so they are not hidden in the surface
    mapper->SetRelativeCoincidentTopologyLineOffsetParameters(-2, -6);
    mapper->SetResolveCoincidentTopologyToPolygonOffset();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0.15, 0.15, 0.17);
    actor->GetProperty()->SetLineWidth(std::max(1.0, o_.height / 600.0));
    actor->GetProperty()->LightingOff();
    actor->PickableOff();
    scene_.main->AddActor(actor);
  }

  std::vector<Rgb> partition_colors(const OMesh& m, const Partition& p) {
    return region_colors(region_adjacency(m, p.labels, p.num_regions));
  }

  // --- the types ----------------------------------------------------------------------------
  void trimesh(const TriMesh& tm) {
    const auto& m = tm.mesh;
    const std::string& mode = scene_.mode;
    vtkSmartPointer<vtkPolyData> pd;
    if (mode == "texture") {
      pd = textured_polydata(tm);
    } else {
      pd = mesh_polydata(m);
    }
    main_surface(pd, m.n_faces());
    if (mode == "normals") {
      auto n = geometric_face_normals(m);
      std::vector<Rgb> c(n.size());
      for (std::size_t f = 0; f < n.size(); ++f) c[f] = normal_color(n[f]);
      direct_colors(scene_.surface, pd, c, true);
    } else if (mode == "colors") {
      std::vector<Rgb> c(tm.vertex_colors.size());
      for (std::size_t v = 0; v < c.size(); ++v) c[v] = rgb01(tm.vertex_colors[v]);
      direct_colors(scene_.surface, pd, c, false);
    } else if (mode == "regions") {
      auto rc = partition_colors(m, *item_.partition);
      std::vector<Rgb> c(m.n_faces());
      for (std::size_t f = 0; f < c.size(); ++f) c[f] = rc[item_.partition->labels[f]];
      direct_colors(scene_.surface, pd, c, true);
    } else if (mode == "displacement") {
      const auto& before = value_as<TriMesh>(*item_.companion);
      std::vector<double> d(m.n_vertices());
      double dmax = 0;
      for (auto vh : m.vertices()) {
        d[vh.idx()] = (m.point(vh) - before.mesh.point(vh)).norm();
        dmax = std::max(dmax, d[vh.idx()]);
      }
      mapped_colors(scene_.surface, pd, d, false, heat_map(dmax > 0 ? dmax : 1), "displacement");
    } else if (mode == "texture") {
      texture_on(scene_.surface, tm.texture);
      side_image(tm.texture, "texture");
    }
    if (item_.companion && type_of_companion() == TriMesh::kTypeName) {
      const auto& before = value_as<TriMesh>(*item_.companion);
      side_layout(0.5, /*side_left=*/true);
      auto bpd = mesh_polydata(before.mesh);
      surface_actor(bpd, edges_for(before.num_faces()), scene_.side);
      side_title("before");
      main_title_suffix_ = " (after)";
    }
  }

  vtkSmartPointer<vtkPolyData> textured_polydata(const TriMesh& tm) {
    std::vector<Vec3> pts(tm.num_vertices());
    for (auto vh : tm.mesh.vertices()) pts[vh.idx()] = tm.mesh.point(vh);
    std::vector<std::array<int, 3>> tris;
    for (auto fh : tm.mesh.faces()) {
      std::array<int, 3> t{};
      int k = 0;
      for (auto vh : tm.mesh.fv_range(fh)) {
        if (k < 3) t[k] = vh.idx();
        ++k;
      }
      tris.push_back(t);
    }
    return textured_polydata(pts, tris, tm.corner_uvs);
  }

  // one point per corner, so seams in the atlas keep their own texture coordinates
  static vtkSmartPointer<vtkPolyData> textured_polydata(const std::vector<Vec3>& pts,
                                                        const std::vector<std::array<int, 3>>& tris,
                                                        const std::vector<Vec2>& uvs) {
    if (uvs.size() != 3 * tris.size()) {
      throw InvalidInput("viewer: " + std::to_string(uvs.size()) + " corner uvs for " +
                         std::to_string(tris.size()) + " triangles (want 3 per triangle)");
    }
    std::vector<Vec3> corners;
    std::vector<std::array<int, 3>> corner_tris(tris.size());
    corners.reserve(3 * tris.size());
    auto tc = vtkSmartPointer<vtkFloatArray>::New();
    tc->SetName("uv");
    tc->SetNumberOfComponents(2);
    for (std::size_t f = 0; f < tris.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int v = tris[f][k];
        if (v < 0 || static_cast<std::size_t>(v) >= pts.size()) {
          throw InvalidInput("viewer: triangle " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                             " of " + std::to_string(pts.size()));
        }
        corner_tris[f][k] = int(corners.size());
        corners.push_back(pts[v]);
        tc->InsertNextTuple2(uvs[3 * f + k][0], uvs[3 * f + k][1]);
      }
    auto pd = triangles_polydata(corners, corner_tris, "textured mesh");
    pd->GetPointData()->SetTCoords(tc);
    return pd;
  }

  void texture_on(vtkActor* a, const Image& img) {
    auto tex = vtkSmartPointer<vtkTexture>::New();
    tex->SetInputData(image_data(img));
    tex->InterpolateOn();
    tex->MipmapOn();
    a->SetTexture(tex);
    a->GetProperty()->SetColor(1, 1, 1);
  }

  void error_field(const ErrorField& e) {
    if (e.error.size() != e.points.size()) {
      throw InvalidInput("viewer: ErrorField '" + item_.label + "' has " + std::to_string(e.error.size()) +
                         " errors for " + std::to_string(e.points.size()) + " points");
    }
    auto pd = triangles_polydata(e.points, e.triangles, "ErrorField");
    main_surface(pd, e.triangles.size());
    if (scene_.mode != "error") return;
    // in % of the input's bbox diagonal when the field knows it (the report's unit)
    const bool rel = e.normalizer > 0;
    std::vector<double> v(e.error.size());
    double vmax = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      v[i] = rel ? e.error[i] / e.normalizer * 100.0 : e.error[i];
      if (std::isfinite(v[i])) vmax = std::max(vmax, v[i]);
    }
    double top = o_.error_max > 0 ? o_.error_max : (vmax > 0 ? vmax : 1);
    mapped_colors(scene_.surface, pd, v, false, heat_map(top), rel ? "error % diag" : "error");
  }

  void atlas(const Atlas& a) {
    if (scene_.mode == "texture") {
      auto pd = textured_polydata(a.points, a.faces, a.corner_uvs);
      main_surface(pd, a.faces.size());
      texture_on(scene_.surface, a.image);
      side_image(a.image, "atlas image");
      return;
    }
    auto pd = triangles_polydata(a.points, a.faces, "Atlas");
    main_surface(pd, a.faces.size());
    if (a.face_chart.size() != a.faces.size()) {
      throw InvalidInput("viewer: Atlas '" + item_.label + "' has " + std::to_string(a.face_chart.size()) +
                         " face charts for " + std::to_string(a.faces.size()) + " faces");
    }
    int n = static_cast<int>(a.charts.size());
    for (int c : a.face_chart) n = std::max(n, c + 1);
    std::vector<std::vector<int>> loops(a.faces.size());
    for (std::size_t f = 0; f < a.faces.size(); ++f) loops[f].assign(a.faces[f].begin(), a.faces[f].end());
    auto cc = region_colors(loop_adjacency(loops, a.face_chart, n));
    std::vector<Rgb> c(a.faces.size());
    for (std::size_t f = 0; f < c.size(); ++f) c[f] = a.face_chart[f] >= 0 ? cc[a.face_chart[f]] : Rgb{128, 128, 128};
    direct_colors(scene_.surface, pd, c, true);
  }

  std::string type_of_companion() const { return std::string(item_.companion->type_name()); }

  void side_layout(double split, bool side_left) {
    scene_.side = vtkSmartPointer<vtkRenderer>::New();
    if (side_left) {
      double mv[4] = {split, 0, 1, 1}, sv[4] = {0, 0, split, 1};
      std::copy(mv, mv + 4, scene_.main_viewport);
      std::copy(sv, sv + 4, scene_.side_viewport);
    } else {
      double mv[4] = {0, 0, split, 1}, sv[4] = {split, 0, 1, 1};
      std::copy(mv, mv + 4, scene_.main_viewport);
      std::copy(sv, sv + 4, scene_.side_viewport);
    }
    share_camera_ = side_left;  // before/after share one camera; an image gets its own
  }

  void side_title(const std::string& text) {
    auto t = vtkSmartPointer<vtkTextActor>::New();
    t->SetInput(text.c_str());
    style_text(t, 0.03, 0.93);
    scene_.side->AddActor2D(t);
  }

  void side_image(const Image& img, const std::string& title) {
    side_layout(0.62, /*side_left=*/false);
    auto plane = vtkSmartPointer<vtkPlaneSource>::New();
    double aspect = img.height > 0 ? double(img.width) / img.height : 1;
    plane->SetOrigin(0, 0, 0);
    plane->SetPoint1(aspect, 0, 0);
    plane->SetPoint2(0, 1, 0);
    auto tex = vtkSmartPointer<vtkTexture>::New();
    tex->SetInputData(image_data(img));
    tex->InterpolateOn();
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(plane->GetOutputPort());
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->SetTexture(tex);
    actor->GetProperty()->LightingOff();
    actor->GetProperty()->SetAmbient(1);
    actor->GetProperty()->SetDiffuse(0);
    actor->PickableOff();
    scene_.side->AddActor(actor);
    side_title(title);
    side_is_image_ = true;
  }

  void facefield(const FaceField& field) {
    const auto& m = require_mesh(item_).mesh;
    if (field.values.size() != m.n_faces()) {
      throw InvalidInput("viewer: FaceField '" + item_.label + "' has " + std::to_string(field.values.size()) +
                         " values but the mesh has " + std::to_string(m.n_faces()) +
                         " faces; pass the mesh the field was computed on");
    }
    auto pd = mesh_polydata(m);
    main_surface(pd, m.n_faces());
    if (scene_.mode == "field") {
      std::vector<Rgb> c(field.values.size());
      for (std::size_t f = 0; f < c.size(); ++f) c[f] = normal_color(field.values[f]);
      direct_colors(scene_.surface, pd, c, true);
    }
  }

  void partition(const Partition& p) {
    const auto& m = require_mesh(item_).mesh;
    auto rc = partition_colors(m, p);
    auto pd = mesh_polydata(m);
    main_surface(pd, m.n_faces());
    std::vector<Rgb> c(m.n_faces());
    if (scene_.mode == "regions") {
      for (std::size_t f = 0; f < c.size(); ++f) c[f] = rc[p.labels[f]];
    } else {  // region-normals
      for (std::size_t f = 0; f < c.size(); ++f) {
        int r = p.labels[f];
        c[f] = normal_color(r < static_cast<int>(p.regions.size()) ? p.regions[r].normal : Vec3(0, 0, 0));
      }
    }
    direct_colors(scene_.surface, pd, c, true);
    if (!edges_for(m.n_faces()) && !o_.wireframe) label_boundaries(m, p.labels);
  }

  // the mesh beneath overlays: regions washed out when a partition is known, else light gray
  void underlay(const OMesh& m) {
    auto pd = mesh_polydata(m);
    scene_.surface = surface_actor(pd, false);
    if (item_.partition && item_.partition->labels.size() == m.n_faces()) {
      auto rc = partition_colors(m, *item_.partition);
      std::vector<Rgb> c(m.n_faces());
      for (std::size_t f = 0; f < c.size(); ++f) c[f] = mix_white(rc[item_.partition->labels[f]], 0.55);
      direct_colors(scene_.surface, pd, c, true);
    } else {
      scene_.surface->GetProperty()->SetColor(kUnderlayGray[0], kUnderlayGray[1], kUnderlayGray[2]);
    }
  }

  void generators(const Generators& g) {
    std::vector<Vec3> centers;
    for (const auto& s : g.seeds) centers.push_back(s.point);
    double diag = diagonal(centers);
    std::vector<Rgb> rc;
    if (item_.mesh) {
      underlay(item_.mesh->mesh);
      diag = diagonal(mesh_points(item_.mesh->mesh));
      if (item_.partition && item_.partition->labels.size() == item_.mesh->num_faces()) {
        rc = partition_colors(item_.mesh->mesh, *item_.partition);
      }
    }
    std::vector<Rgb> colors(centers.size());
    const auto& pal = categorical_palette();
    for (std::size_t i = 0; i < centers.size(); ++i) {
      int r = g.seeds[i].region;
      if (scene_.mode == "plain") colors[i] = {200, 40, 40};
      else if (r >= 0 && r < static_cast<int>(rc.size())) colors[i] = rc[r];
      else colors[i] = pal[static_cast<std::size_t>(std::max(r, 0)) % pal.size()];
    }
    spheres(centers, colors, 0.011 * diag);
  }

  void constraints(const Constraints& c) {
    const auto& tm = require_mesh(item_);
    underlay(tm.mesh);
    auto pts = mesh_points(tm.mesh);
    const double diag = diagonal(pts);
    static const double tag_color[3][3] = {{0.90, 0.45, 0.05}, {0.15, 0.35, 0.85}, {0.80, 0.10, 0.60}};
    for (int t = 0; t < 3; ++t) {
      std::vector<std::vector<int>> lines;
      for (const auto& e : c.edges) {
        if (static_cast<int>(e.tag) != t) continue;
        for (int v : {e.v0, e.v1}) {
          if (v < 0 || static_cast<std::size_t>(v) >= pts.size()) {
            throw InvalidInput("viewer: constraint edge uses vertex " + std::to_string(v) + " of a mesh with " +
                               std::to_string(pts.size()) + " vertices; pass the mesh they belong to");
          }
        }
        lines.push_back({e.v0, e.v1});
      }
      tubes(pts, lines, 0.0025 * diag, tag_color[t]);
    }
  }

  void polymesh(const PolyMesh& pm) {
    const TriMesh* input = item_.mesh.get();
    const int ncv = static_cast<int>(pm.points.size());
    for (const auto& f : pm.faces) {
      for (int v : f) {
        if (v < 0 || v >= ncv) throw InvalidInput("viewer: PolyMesh face uses coarse vertex " + std::to_string(v) + " of " + std::to_string(ncv));
      }
    }
    if (scene_.mode == "faces" || !input) {
      // coarse polygons, one categorical color per face
      auto pd = vtkSmartPointer<vtkPolyData>::New();
      auto points = vtkSmartPointer<vtkPoints>::New();
      points->SetDataTypeToDouble();
      for (const auto& p : pm.points) points->InsertNextPoint(p[0], p[1], p[2]);
      auto polys = vtkSmartPointer<vtkCellArray>::New();
      for (const auto& f : pm.faces) {
        std::vector<vtkIdType> ids(f.begin(), f.end());
        polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      }
      pd->SetPoints(points);
      pd->SetPolys(polys);
      scene_.surface = surface_actor(pd, true);
      std::vector<int> ids(pm.faces.size());
      for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
      auto fc = region_colors(loop_adjacency(pm.faces, ids, static_cast<int>(ids.size())));
      if (scene_.mode == "faces") direct_colors(scene_.surface, pd, fc, true);
      if (scene_.mode == "faces") return;
    } else {
      underlay(input->mesh);
    }
    // tubes along the chains, corner spheres
    std::vector<Vec3> pts = pm.points;
    std::vector<std::vector<int>> plain, sharp, boundary;
    for (const auto& e : pm.edges) {
      if (e.v0 < 0 || e.v0 >= ncv || e.v1 < 0 || e.v1 >= ncv) throw InvalidInput("viewer: PolyMesh edge uses a coarse vertex out of range");
      std::vector<int> line{e.v0};
      if (input && e.chain.size() > 2) {
        for (std::size_t i = 1; i + 1 < e.chain.size(); ++i) {
          int iv = e.chain[i];
          if (iv < 0 || static_cast<std::size_t>(iv) >= input->num_vertices()) {
            throw InvalidInput("viewer: PolyMesh chain uses input vertex " + std::to_string(iv) + " of " +
                               std::to_string(input->num_vertices()) + "; pass the mesh M_B was extracted from");
          }
          line.push_back(static_cast<int>(pts.size()));
          pts.push_back(input->mesh.point(OMesh::VertexHandle(iv)));
        }
      }
      line.push_back(e.v1);
      (e.sharp ? sharp : e.boundary ? boundary : plain).push_back(line);
    }
    const double diag = input ? diagonal(mesh_points(input->mesh)) : diagonal(pm.points);
    const double r = 0.0032 * diag;
    static const double plain_c[3] = {0.16, 0.17, 0.22}, sharp_c[3] = {0.85, 0.20, 0.12},
                        boundary_c[3] = {0.15, 0.40, 0.85};
    tubes(pts, plain, r, plain_c);
    tubes(pts, sharp, r, sharp_c);
    tubes(pts, boundary, r, boundary_c);
    spheres(pm.points, std::vector<Rgb>(pm.points.size(), Rgb{245, 190, 30}), 2.3 * r);
  }

  void quads(const std::vector<Vec3>& pts, const std::vector<std::array<int, 4>>& faces,
             const std::vector<double>& shape, const std::vector<int>* valences,
             const std::vector<int>* coarse, const std::vector<Vec3>* colors, const std::string& what) {
    auto pd = quads_polydata(pts, faces, what);
    main_surface(pd, faces.size());
    const std::string& mode = scene_.mode;
    if (mode == "shape") {
      mapped_colors(scene_.surface, pd, shape, true, shape_map(o_.shape_max), "shape number");
    } else if (mode == "coarse") {
      int n = 0;
      for (int c : *coarse) n = std::max(n, c + 1);
      std::vector<std::vector<int>> loops(faces.size());
      for (std::size_t f = 0; f < faces.size(); ++f) loops[f].assign(faces[f].begin(), faces[f].end());
      auto rc = region_colors(loop_adjacency(loops, *coarse, n));
      std::vector<Rgb> c(faces.size());
      for (std::size_t f = 0; f < c.size(); ++f) c[f] = (*coarse)[f] >= 0 ? rc[(*coarse)[f]] : Rgb{128, 128, 128};
      direct_colors(scene_.surface, pd, c, true);
    } else if (mode == "colors") {
      if (colors->size() != pts.size()) {
        throw InvalidInput("viewer: '" + item_.label + "' has colors only on its finest level (" +
                           std::to_string(colors->size()) + " colors, " + std::to_string(pts.size()) +
                           " points shown); pick level -1 or another color mode");
      }
      std::vector<Rgb> c(colors->size());
      for (std::size_t v = 0; v < c.size(); ++v) c[v] = rgb01((*colors)[v]);
      direct_colors(scene_.surface, pd, c, false);
    } else if (mode == "valence") {
      scene_.surface->GetProperty()->SetColor(kUnderlayGray[0], kUnderlayGray[1], kUnderlayGray[2]);
      std::vector<Vec3> centers;
      std::vector<Rgb> c;
      for (std::size_t v = 0; v < valences->size() && v < pts.size(); ++v) {
        int val = (*valences)[v];
        if (val == 4) continue;
        centers.push_back(pts[v]);
        c.push_back(val <= 2 ? Rgb{150, 60, 200} : val == 3 ? Rgb{40, 110, 230} : val == 5 ? Rgb{245, 150, 30} : Rgb{215, 35, 35});
      }
      double sum = 0;
      for (const auto& f : faces) sum += (pts[f[0]] - pts[f[2]]).norm();
      double r = faces.empty() ? 0.01 * diagonal(pts) : 0.12 * sum / faces.size();
      spheres(centers, c, r);
    }
  }

  void quadmesh(const QuadMesh& q) {
    std::vector<double> s = q.shape_numbers;
    if (s.size() != q.faces.size()) s = shape_numbers(q.points, q.faces);
    quads(q.points, q.faces, s, &q.valences, &q.face_coarse, nullptr, "QuadMesh");
  }

  void multires(const MultiresSurface& s) {
    int l = 0;
    const auto& lv = select_level(s, o_.level, &l);
    scene_.level = l;
    scene_.num_levels = static_cast<int>(s.levels.size());
    main_title_suffix_ = " level " + std::to_string(l) + " of 0.." + std::to_string(scene_.num_levels - 1);
    quads(lv.points, lv.faces, shape_numbers(lv.points, lv.faces), nullptr, nullptr, &s.finest_colors,
          "MultiresSurface level " + std::to_string(l));
  }

  void image(const Image& img) {
    auto plane = vtkSmartPointer<vtkPlaneSource>::New();
    double aspect = img.height > 0 ? double(img.width) / img.height : 1;
    plane->SetOrigin(0, 0, 0);
    plane->SetPoint1(aspect, 0, 0);
    plane->SetPoint2(0, 1, 0);
    auto tex = vtkSmartPointer<vtkTexture>::New();
    tex->SetInputData(image_data(img));
    tex->InterpolateOn();
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(plane->GetOutputPort());
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->SetTexture(tex);
    actor->GetProperty()->LightingOff();
    actor->GetProperty()->SetAmbient(1);
    actor->GetProperty()->SetDiffuse(0);
    actor->PickableOff();
    scene_.main->AddActor(actor);
    flat_main_ = true;
  }

  // --- dressing -----------------------------------------------------------------------------
  void style_text(vtkTextActor* t, double x, double y) const {
    auto* tp = t->GetTextProperty();
    tp->SetColor(kTextColor[0], kTextColor[1], kTextColor[2]);
    tp->SetFontSize(std::max(11, o_.height / 45));
    tp->SetFontFamilyToArial();
    tp->ShadowOff();
    t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    t->GetPositionCoordinate()->SetValue(x, y);
  }

  void background(vtkRenderer* r) const {
    r->GradientBackgroundOn();
    r->SetBackground(0.62, 0.64, 0.67);   // bottom
    r->SetBackground2(0.93, 0.93, 0.94);  // top
  }

  void decorate() {
    for (vtkRenderer* r : {scene_.main.Get(), scene_.side.Get()}) {
      if (!r) continue;
      background(r);
      auto kit = vtkSmartPointer<vtkLightKit>::New();
      kit->SetKeyLightIntensity(0.85);
      kit->AddLightsToRenderer(r);
    }
    if (o_.title) {
      auto t = vtkSmartPointer<vtkTextActor>::New();
      std::string text = (item_.label.empty() ? type_of(item_) : item_.label) + main_title_suffix_ +
                         "  [" + scene_.mode + "]";
      t->SetInput(text.c_str());
      style_text(t, 0.02, 0.95);
      scene_.main->AddActor2D(t);
    }
    scene_.info = vtkSmartPointer<vtkTextActor>::New();
    scene_.info->SetInput("");
    style_text(scene_.info, 0.02, 0.02);
    scene_.info->GetTextProperty()->SetFontSize(std::max(10, o_.height / 55));
    scene_.main->AddActor2D(scene_.info);

    scene_.view = flat_main_ ? "front" : o_.view;
    if (flat_main_) scene_.main->GetActiveCamera()->ParallelProjectionOn();
    scene_.share_camera = scene_.side && share_camera_;
    if (scene_.side && !share_camera_) scene_.side->GetActiveCamera()->ParallelProjectionOn();
  }

  const ViewItem& item_;
  const ViewOptions& o_;
  Scene scene_;
  std::string main_title_suffix_;
  bool share_camera_ = false, side_is_image_ = false, flat_main_ = false;
};

}  // namespace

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
