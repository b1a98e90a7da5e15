// The Scene builder's surfaces, overlays and dressing (viewer/scene_builder.h).
#include "viewer/scene_builder.h"

namespace patina::viewer::scene_detail {

Scene Builder::build() {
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

bool Builder::edges_for(std::size_t faces) const {
  if (o_.edges == "on") return true;
  if (o_.edges == "off") return false;
  // auto: edges when a face covers more than ~150 pixels of a view filling a third of the window
  double px_per_face = 0.35 * o_.width * o_.height / std::max<std::size_t>(faces, 1);
  return px_per_face > 150;
}

vtkSmartPointer<vtkActor> Builder::surface_actor(vtkPolyData* pd, bool edges, vtkRenderer* ren) {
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

void Builder::lighting(vtkActor* a) const {
  if (!o_.lighting) {
    a->GetProperty()->LightingOff();
    a->GetProperty()->SetAmbient(1);
    a->GetProperty()->SetDiffuse(0);
    a->GetProperty()->SetSpecular(0);
  }
}

void Builder::direct_colors(vtkActor* a, vtkPolyData* pd, const std::vector<Rgb>& c, bool cells) {
  auto arr = colors_array(c);
  if (cells) pd->GetCellData()->SetScalars(arr);
  else pd->GetPointData()->SetScalars(arr);
  auto* m = a->GetMapper();
  m->ScalarVisibilityOn();
  m->SetColorModeToDirectScalars();
  if (cells) m->SetScalarModeToUseCellData();
  else m->SetScalarModeToUsePointData();
}

void Builder::mapped_colors(vtkActor* a, vtkPolyData* pd, const std::vector<double>& v, bool cells,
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

void Builder::main_surface(vtkPolyData* pd, std::size_t faces) {
  scene_.surface = surface_actor(pd, edges_for(faces));
}

void Builder::tubes(const std::vector<Vec3>& pts, const std::vector<std::vector<int>>& lines, double radius,
           const double color[3], vtkRenderer* ren) {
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

void Builder::spheres(const std::vector<Vec3>& centers, const std::vector<Rgb>& colors, double radius) {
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
void Builder::label_boundaries(const OMesh& m, const std::vector<int>& labels) {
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

std::vector<Rgb> Builder::partition_colors(const OMesh& m, const Partition& p) {
  return region_colors(region_adjacency(m, p.labels, p.num_regions));
}

void Builder::style_text(vtkTextActor* t, double x, double y) const {
  auto* tp = t->GetTextProperty();
  tp->SetColor(kTextColor[0], kTextColor[1], kTextColor[2]);
  tp->SetFontSize(std::max(11, o_.height / 45));
  tp->SetFontFamilyToArial();
  tp->ShadowOff();
  t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  t->GetPositionCoordinate()->SetValue(x, y);
}

void Builder::background(vtkRenderer* r) const {
  r->GradientBackgroundOn();
  r->SetBackground(0.62, 0.64, 0.67);   // bottom
  r->SetBackground2(0.93, 0.93, 0.94);  // top
}

void Builder::decorate() {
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

}  // namespace patina::viewer::scene_detail
