// The Scene builder's drawing of each value type (viewer/scene_builder.h).
#include "viewer/scene_builder.h"

namespace patina::viewer::scene_detail {

namespace {

// an unlit, unpickable plane of the image's aspect (height 1) textured with it
vtkSmartPointer<vtkActor> image_actor(const Image& img) {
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
  return actor;
}

}  // namespace

void Builder::trimesh(const TriMesh& tm) {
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

vtkSmartPointer<vtkPolyData> Builder::textured_polydata(const TriMesh& tm) {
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
vtkSmartPointer<vtkPolyData> Builder::textured_polydata(const std::vector<Vec3>& pts,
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

void Builder::texture_on(vtkActor* a, const Image& img) {
  auto tex = vtkSmartPointer<vtkTexture>::New();
  tex->SetInputData(image_data(img));
  tex->InterpolateOn();
  tex->MipmapOn();
  a->SetTexture(tex);
  a->GetProperty()->SetColor(1, 1, 1);
}

void Builder::error_field(const ErrorField& e) {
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

void Builder::atlas(const Atlas& a) {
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

void Builder::side_layout(double split, bool side_left) {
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

void Builder::side_title(const std::string& text) {
  auto t = vtkSmartPointer<vtkTextActor>::New();
  t->SetInput(text.c_str());
  style_text(t, 0.03, 0.93);
  scene_.side->AddActor2D(t);
}

void Builder::side_image(const Image& img, const std::string& title) {
  side_layout(0.62, /*side_left=*/false);
  scene_.side->AddActor(image_actor(img));
  side_title(title);
  side_is_image_ = true;
}

void Builder::facefield(const FaceField& field) {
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

void Builder::partition(const Partition& p) {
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
void Builder::underlay(const OMesh& m) {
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

void Builder::generators(const Generators& g) {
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

void Builder::constraints(const Constraints& c) {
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

void Builder::polymesh(const PolyMesh& pm) {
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

void Builder::quads(const std::vector<Vec3>& pts, const std::vector<std::array<int, 4>>& faces,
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

void Builder::quadmesh(const QuadMesh& q) {
  std::vector<double> s = q.shape_numbers;
  if (s.size() != q.faces.size()) s = shape_numbers(q.points, q.faces);
  quads(q.points, q.faces, s, &q.valences, &q.face_coarse, nullptr, "QuadMesh");
}

void Builder::multires(const MultiresSurface& s) {
  int l = 0;
  const auto& lv = select_level(s, o_.level, &l);
  scene_.level = l;
  scene_.num_levels = static_cast<int>(s.levels.size());
  main_title_suffix_ = " level " + std::to_string(l) + " of 0.." + std::to_string(scene_.num_levels - 1);
  quads(lv.points, lv.faces, shape_numbers(lv.points, lv.faces), nullptr, nullptr, &s.finest_colors,
        "MultiresSurface level " + std::to_string(l));
}

void Builder::image(const Image& img) {
  scene_.main->AddActor(image_actor(img));
  flat_main_ = true;
}

}  // namespace patina::viewer::scene_detail
