#include "viewer/vtk_data.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include "framework/errors.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/palette.h"

namespace patina::viewer {

std::string type_of(const ViewItem& item) {
  if (!item.value) throw InvalidInput("viewer: item '" + item.label + "' has no value");
  return std::string(item.value->type_name());
}

const TriMesh& require_mesh(const ViewItem& item) {
  if (!item.mesh) {
    throw InvalidInput("viewer: '" + item.label + "' is a " + type_of(item) +
                       ", which has no geometry of its own; pass the mesh it belongs to "
                       "(ViewItem::mesh, e.g. the load-mesh output)");
  }
  return *item.mesh;
}

namespace {

vtkSmartPointer<vtkPoints> make_points(const std::vector<Vec3>& pts) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), pts[i][0], pts[i][1], pts[i][2]);
  }
  return points;
}

template <class Array>
vtkSmartPointer<Array> named(const char* name, int components, vtkIdType tuples) {
  auto a = vtkSmartPointer<Array>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

vtkSmartPointer<vtkDoubleArray> vec3_array(const char* name, const std::vector<Vec3>& v) {
  auto a = named<vtkDoubleArray>(name, 3, static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a->SetTuple3(static_cast<vtkIdType>(i), v[i][0], v[i][1], v[i][2]);
  return a;
}

vtkSmartPointer<vtkIntArray> int_array(const char* name, const std::vector<int>& v) {
  auto a = named<vtkIntArray>(name, 1, static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), v[i]);
  return a;
}

vtkSmartPointer<vtkDoubleArray> double_array(const char* name, const std::vector<double>& v) {
  auto a = named<vtkDoubleArray>(name, 1, static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), v[i]);
  return a;
}

vtkSmartPointer<vtkUnsignedCharArray> rgb_array(const char* name, const std::vector<Rgb>& v) {
  auto a = named<vtkUnsignedCharArray>(name, 3, static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    a->SetTypedComponent(static_cast<vtkIdType>(i), 0, v[i][0]);
    a->SetTypedComponent(static_cast<vtkIdType>(i), 1, v[i][1]);
    a->SetTypedComponent(static_cast<vtkIdType>(i), 2, v[i][2]);
  }
  return a;
}

void add_string(vtkFieldData* fd, const char* name, const std::string& value) {
  auto s = vtkSmartPointer<vtkStringArray>::New();
  s->SetName(name);
  s->InsertNextValue(value);
  fd->AddArray(s);
}

void add_int(vtkFieldData* fd, const char* name, int value) {
  fd->AddArray(int_array(name, {value}));
}

void check_size(std::size_t got, std::size_t want, const std::string& what) {
  if (got != want) {
    throw InvalidInput("viewer: " + what + " has " + std::to_string(got) + " entries, expected " +
                       std::to_string(want));
  }
}

}  // namespace

vtkSmartPointer<vtkPolyData> mesh_polydata(const OMesh& mesh) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.n_vertices()));
  for (auto vh : mesh.vertices()) {
    const auto& p = mesh.point(vh);
    points->SetPoint(vh.idx(), p[0], p[1], p[2]);
  }
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->AllocateExact(static_cast<vtkIdType>(mesh.n_faces()), static_cast<vtkIdType>(3 * mesh.n_faces()));
  for (auto fh : mesh.faces()) {
    vtkIdType ids[3];
    int k = 0;
    for (auto vh : mesh.fv_range(fh)) {
      if (k < 3) ids[k] = vh.idx();
      ++k;
    }
    if (k != 3) throw InvalidInput("viewer: face " + std::to_string(fh.idx()) + " is not a triangle");
    polys->InsertNextCell(3, ids);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetPolys(polys);
  return pd;
}

vtkSmartPointer<vtkPolyData> quads_polydata(const std::vector<Vec3>& pts,
                                            const std::vector<std::array<int, 4>>& quads,
                                            const std::string& what) {
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->AllocateExact(static_cast<vtkIdType>(quads.size()), static_cast<vtkIdType>(4 * quads.size()));
  for (std::size_t f = 0; f < quads.size(); ++f) {
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) {
      int v = quads[f][k];
      if (v < 0 || static_cast<std::size_t>(v) >= pts.size()) {
        throw InvalidInput("viewer: " + what + " quad " + std::to_string(f) + " uses vertex " +
                           std::to_string(v) + " of " + std::to_string(pts.size()));
      }
      ids[k] = v;
    }
    polys->InsertNextCell(4, ids);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(make_points(pts));
  pd->SetPolys(polys);
  return pd;
}

vtkSmartPointer<vtkPolyData> triangles_polydata(const std::vector<Vec3>& pts, const std::vector<std::array<int, 3>>& tris,
                                              const std::string& what) {
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (std::size_t f = 0; f < tris.size(); ++f) {
    vtkIdType ids[3];
    for (int k = 0; k < 3; ++k) {
      int v = tris[f][k];
      if (v < 0 || static_cast<std::size_t>(v) >= pts.size()) {
        throw InvalidInput("viewer: " + what + " triangle " + std::to_string(f) + " uses vertex " +
                           std::to_string(v) + " of " + std::to_string(pts.size()));
      }
      ids[k] = v;
    }
    polys->InsertNextCell(3, ids);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(make_points(pts));
  pd->SetPolys(polys);
  return pd;
}

const MultiresSurface::Level& select_level(const MultiresSurface& s, int level, int* index) {
  if (s.levels.empty()) throw InvalidInput("viewer: MultiresSurface has no levels");
  const int n = static_cast<int>(s.levels.size());
  int l = level < 0 ? n - 1 : level;
  if (l >= n) {
    throw InvalidInput("viewer: level " + std::to_string(level) + " asked of a MultiresSurface with " +
                       std::to_string(n) + " levels (0 .. " + std::to_string(n - 1) + ", -1 = finest)");
  }
  if (index) *index = l;
  return s.levels[l];
}

double shape_number(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3* p[4] = {&p0, &p1, &p2, &p3};
  double sum = 0;
  for (int j = 0; j < 4; ++j) {
    const Vec3& c = *p[j];
    const Vec3& a = *p[(j + 1) % 4];
    const Vec3& b = *p[(j + 3) % 4];
    Vec3 e1 = a - c, e2 = b - c;
    double area = 0.5 * OpenMesh::cross(e1, e2).norm();
    if (!(area > 0)) return std::numeric_limits<double>::infinity();
    sum += (e1.sqrnorm() + e2.sqrnorm()) / (2 * area);
  }
  return sum / 4 / 2;
}

std::vector<double> shape_numbers(const std::vector<Vec3>& pts, const std::vector<std::array<int, 4>>& quads) {
  std::vector<double> s(quads.size());
  for (std::size_t f = 0; f < quads.size(); ++f) {
    const auto& q = quads[f];
    for (int v : q) {
      if (v < 0 || static_cast<std::size_t>(v) >= pts.size()) {
        throw InvalidInput("viewer: quad " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                           " of " + std::to_string(pts.size()));
      }
    }
    s[f] = shape_number(pts[q[0]], pts[q[1]], pts[q[2]], pts[q[3]]);
  }
  return s;
}

std::vector<Vec3> geometric_face_normals(const OMesh& mesh) {
  std::vector<Vec3> n(mesh.n_faces(), Vec3(0, 0, 0));
  for (auto fh : mesh.faces()) {
    Vec3 p[3];
    int k = 0;
    for (auto vh : mesh.fv_range(fh)) {
      if (k < 3) p[k] = mesh.point(vh);
      ++k;
    }
    Vec3 c = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
    double len = c.norm();
    if (len > 0) n[fh.idx()] = c / len;
  }
  return n;
}

vtkSmartPointer<vtkImageData> image_data(const Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.pixels.size() != std::size_t(image.width) * image.height * image.channels) {
    throw InvalidInput("viewer: image " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                       "x" + std::to_string(image.channels) + " with " + std::to_string(image.pixels.size()) +
                       " values is malformed");
  }
  const int out_channels = image.channels == 1 || image.channels == 3 ? 3 : 4;
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(image.width, image.height, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, out_channels);
  auto* dst = static_cast<unsigned char*>(img->GetScalarPointer());
  for (int y = 0; y < image.height; ++y) {
    const int row = image.height - 1 - y;  // VTK rows go bottom-up
    for (int x = 0; x < image.width; ++x) {
      unsigned char* d = dst + (std::size_t(row) * image.width + x) * out_channels;
      for (int c = 0; c < out_channels; ++c) {
        int src = image.channels == 1 ? 0 : (image.channels == 2 ? (c < 3 ? 0 : 1) : c);
        float v = image.at(x, y, std::min(src, image.channels - 1));
        d[c] = static_cast<unsigned char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
      }
    }
  }
  return img;
}

namespace {

// Geometry and the fields every mesh-based export carries.
vtkSmartPointer<vtkPolyData> trimesh_export(const TriMesh& m) {
  auto pd = mesh_polydata(m.mesh);
  const auto nf = m.mesh.n_faces();
  std::vector<Vec3> normals(nf);
  for (auto fh : m.mesh.faces()) normals[fh.idx()] = m.mesh.normal(fh);
  pd->GetCellData()->AddArray(vec3_array("face_normal", normals));
  if (!m.vertex_colors.empty()) {
    check_size(m.vertex_colors.size(), m.num_vertices(), "TriMesh vertex_colors");
    pd->GetPointData()->AddArray(vec3_array("color", m.vertex_colors));
  }
  if (!m.corner_uvs.empty()) {
    check_size(m.corner_uvs.size(), 3 * nf, "TriMesh corner_uvs");
    auto uv = named<vtkDoubleArray>("corner_uv", 6, static_cast<vtkIdType>(nf));
    for (std::size_t f = 0; f < nf; ++f) {
      for (int k = 0; k < 3; ++k) {
        uv->SetComponent(static_cast<vtkIdType>(f), 2 * k, m.corner_uvs[3 * f + k][0]);
        uv->SetComponent(static_cast<vtkIdType>(f), 2 * k + 1, m.corner_uvs[3 * f + k][1]);
      }
    }
    pd->GetCellData()->AddArray(uv);
    // Per-vertex texture coordinates when every corner of a vertex agrees (no seams there),
    // so ParaView can texture the mesh directly.
    std::vector<Vec2> vuv(m.num_vertices());
    std::vector<char> seen(m.num_vertices(), 0);
    bool consistent = true;
    for (auto fh : m.mesh.faces()) {
      int k = 0;
      for (auto vh : m.mesh.fv_range(fh)) {
        const Vec2& t = m.corner_uvs[3 * fh.idx() + k++];
        if (!seen[vh.idx()]) {
          seen[vh.idx()] = 1;
          vuv[vh.idx()] = t;
        } else if (vuv[vh.idx()] != t) {
          consistent = false;
        }
      }
    }
    if (consistent) {
      auto tc = named<vtkDoubleArray>("uv", 2, static_cast<vtkIdType>(vuv.size()));
      for (std::size_t v = 0; v < vuv.size(); ++v) tc->SetTuple2(static_cast<vtkIdType>(v), vuv[v][0], vuv[v][1]);
      pd->GetPointData()->SetTCoords(tc);
    }
  }
  auto* fd = pd->GetFieldData();
  if (!m.texture_name.empty()) add_string(fd, "texture_name", m.texture_name);
  if (!m.source_name.empty()) add_string(fd, "source_name", m.source_name);
  return pd;
}

vtkSmartPointer<vtkPolyData> partition_export(const TriMesh& m, const Partition& p) {
  auto adjacency = region_adjacency(m.mesh, p.labels, p.num_regions);
  auto colors = region_colors(adjacency);
  auto pd = trimesh_export(m);
  pd->GetCellData()->AddArray(int_array("region", p.labels));
  std::vector<Rgb> face_colors(p.labels.size());
  for (std::size_t f = 0; f < p.labels.size(); ++f) face_colors[f] = colors[p.labels[f]];
  pd->GetCellData()->AddArray(rgb_array("region_color", face_colors));
  check_size(p.regions.size(), static_cast<std::size_t>(p.num_regions), "Partition region table");
  std::vector<Vec3> normal, center;
  std::vector<double> area;
  std::vector<int> faces, parent;
  for (const auto& r : p.regions) {
    normal.push_back(r.normal);
    center.push_back(r.center);
    area.push_back(r.area);
    faces.push_back(r.faces);
    parent.push_back(r.parent);
  }
  auto* fd = pd->GetFieldData();
  fd->AddArray(vec3_array("region_normal", normal));
  fd->AddArray(vec3_array("region_center", center));
  fd->AddArray(double_array("region_area", area));
  fd->AddArray(int_array("region_faces", faces));
  fd->AddArray(int_array("region_parent", parent));
  return pd;
}

vtkSmartPointer<vtkPolyData> generators_export(const Generators& g) {
  std::vector<Vec3> pts;
  std::vector<int> face, region;
  for (const auto& s : g.seeds) {
    pts.push_back(s.point);
    face.push_back(s.face);
    region.push_back(s.region);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(make_points(pts));
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(pts.size()); ++i) verts->InsertNextCell(1, &i);
  pd->SetVerts(verts);
  pd->GetPointData()->AddArray(int_array("face", face));
  pd->GetPointData()->AddArray(int_array("region", region));
  return pd;
}

vtkSmartPointer<vtkPolyData> constraints_export(const TriMesh& m, const Constraints& c) {
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  std::vector<Vec3> pts(m.num_vertices());
  for (auto vh : m.mesh.vertices()) pts[vh.idx()] = m.mesh.point(vh);
  pd->SetPoints(make_points(pts));
  std::map<std::pair<int, int>, int> curve_of;
  for (std::size_t k = 0; k < c.curves.size(); ++k) {
    for (std::size_t i = 0; i + 1 < c.curves[k].size(); ++i) {
      int a = c.curves[k][i], b = c.curves[k][i + 1];
      curve_of[{std::min(a, b), std::max(a, b)}] = static_cast<int>(k);
    }
  }
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  std::vector<int> tag, curve;
  for (const auto& e : c.edges) {
    for (int v : {e.v0, e.v1}) {
      if (v < 0 || static_cast<std::size_t>(v) >= pts.size()) {
        throw InvalidInput("viewer: constraint edge uses vertex " + std::to_string(v) + " of a mesh with " +
                           std::to_string(pts.size()) + " vertices; pass the mesh the constraints belong to");
      }
    }
    vtkIdType ids[2] = {e.v0, e.v1};
    lines->InsertNextCell(2, ids);
    tag.push_back(static_cast<int>(e.tag));
    auto it = curve_of.find({std::min(e.v0, e.v1), std::max(e.v0, e.v1)});
    curve.push_back(it == curve_of.end() ? -1 : it->second);
  }
  pd->SetLines(lines);
  pd->GetCellData()->AddArray(int_array("tag", tag));
  pd->GetCellData()->AddArray(int_array("curve", curve));
  return pd;
}

vtkSmartPointer<vtkPolyData> polymesh_export(const PolyMesh& pm, const TriMesh* input) {
  const int ncv = static_cast<int>(pm.points.size());
  std::vector<Vec3> pts = pm.points;
  std::vector<int> input_vertex = pm.point_input_vertex;
  if (input_vertex.size() != pts.size()) input_vertex.assign(pts.size(), -1);
  auto check_cv = [&](int v, const std::string& where) {
    if (v < 0 || v >= ncv) {
      throw InvalidInput("viewer: PolyMesh " + where + " uses coarse vertex " + std::to_string(v) + " of " +
                         std::to_string(ncv));
    }
  };
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  std::vector<int> kind, index, region, sharp, boundary;
  for (std::size_t e = 0; e < pm.edges.size(); ++e) {
    const auto& edge = pm.edges[e];
    check_cv(edge.v0, "edge " + std::to_string(e));
    check_cv(edge.v1, "edge " + std::to_string(e));
    std::vector<vtkIdType> ids{edge.v0};
    if (input && edge.chain.size() > 2) {
      for (std::size_t i = 1; i + 1 < edge.chain.size(); ++i) {
        int iv = edge.chain[i];
        if (iv < 0 || static_cast<std::size_t>(iv) >= input->num_vertices()) {
          throw InvalidInput("viewer: PolyMesh edge " + std::to_string(e) + " chain uses input vertex " +
                             std::to_string(iv) + " of " + std::to_string(input->num_vertices()) +
                             "; pass the mesh M_B was extracted from");
        }
        ids.push_back(static_cast<vtkIdType>(pts.size()));
        pts.push_back(input->point(iv));
        input_vertex.push_back(iv);
      }
    }
    ids.push_back(edge.v1);
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    kind.push_back(0);
    index.push_back(static_cast<int>(e));
    region.push_back(-1);
    sharp.push_back(edge.sharp ? 1 : 0);
    boundary.push_back(edge.boundary ? 1 : 0);
  }
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (std::size_t f = 0; f < pm.faces.size(); ++f) {
    std::vector<vtkIdType> ids;
    for (int v : pm.faces[f]) {
      check_cv(v, "face " + std::to_string(f));
      ids.push_back(v);
    }
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    kind.push_back(1);
    index.push_back(static_cast<int>(f));
    region.push_back(f < pm.face_region.size() ? pm.face_region[f] : -1);
    sharp.push_back(0);
    boundary.push_back(0);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(make_points(pts));
  pd->SetLines(lines);
  pd->SetPolys(polys);
  // VTK numbers cells verts, lines, polys: edges first, then faces, as the arrays are filled
  pd->GetCellData()->AddArray(int_array("kind", kind));
  pd->GetCellData()->AddArray(int_array("index", index));
  pd->GetCellData()->AddArray(int_array("region", region));
  pd->GetCellData()->AddArray(int_array("sharp", sharp));
  pd->GetCellData()->AddArray(int_array("boundary", boundary));
  pd->GetPointData()->AddArray(int_array("input_vertex", input_vertex));
  add_int(pd->GetFieldData(), "num_coarse_vertices", ncv);
  return pd;
}

void add_creases(vtkFieldData* fd, const std::vector<std::array<int, 2>>& creases) {
  if (creases.empty()) return;
  auto a = named<vtkIntArray>("creases", 2, static_cast<vtkIdType>(creases.size()));
  for (std::size_t i = 0; i < creases.size(); ++i) {
    a->SetTypedComponent(static_cast<vtkIdType>(i), 0, creases[i][0]);
    a->SetTypedComponent(static_cast<vtkIdType>(i), 1, creases[i][1]);
  }
  fd->AddArray(a);
}

vtkSmartPointer<vtkPolyData> quadmesh_export(const QuadMesh& q) {
  auto pd = quads_polydata(q.points, q.faces, "QuadMesh");
  std::vector<double> s = q.shape_numbers;
  if (s.size() != q.faces.size()) s = shape_numbers(q.points, q.faces);
  pd->GetCellData()->AddArray(double_array("shape_number", s));
  if (!q.face_coarse.empty()) {
    check_size(q.face_coarse.size(), q.faces.size(), "QuadMesh face_coarse");
    pd->GetCellData()->AddArray(int_array("coarse_face", q.face_coarse));
  }
  if (!q.valences.empty()) {
    check_size(q.valences.size(), q.points.size(), "QuadMesh valences");
    pd->GetPointData()->AddArray(int_array("valence", q.valences));
  }
  add_creases(pd->GetFieldData(), q.creases);
  return pd;
}

vtkSmartPointer<vtkPolyData> multires_export(const MultiresSurface& s, int level) {
  int l = 0;
  const auto& lv = select_level(s, level, &l);
  auto pd = quads_polydata(lv.points, lv.faces, "MultiresSurface level " + std::to_string(l));
  pd->GetCellData()->AddArray(double_array("shape_number", shape_numbers(lv.points, lv.faces)));
  if (l >= 1 && static_cast<std::size_t>(l) < s.details.size() && s.details[l].size() == lv.points.size()) {
    pd->GetPointData()->AddArray(vec3_array("detail", s.details[l]));
  }
  const bool finest = l + 1 == static_cast<int>(s.levels.size());
  if (finest && !s.finest_colors.empty()) {
    check_size(s.finest_colors.size(), lv.points.size(), "MultiresSurface finest_colors");
    pd->GetPointData()->AddArray(vec3_array("color", s.finest_colors));
  }
  auto* fd = pd->GetFieldData();
  add_int(fd, "level", l);
  add_int(fd, "num_levels", static_cast<int>(s.levels.size()));
  if (l == 0) add_creases(fd, s.creases);
  return pd;
}


vtkSmartPointer<vtkPolyData> error_field_export(const ErrorField& e) {
  auto pd = triangles_polydata(e.points, e.triangles, "ErrorField");
  check_size(e.error.size(), e.points.size(), "ErrorField error");
  pd->GetPointData()->AddArray(double_array("error", e.error));
  if (e.normalizer > 0) {
    std::vector<double> rel(e.error.size());
    for (std::size_t i = 0; i < rel.size(); ++i) rel[i] = e.error[i] / e.normalizer * 100.0;
    pd->GetPointData()->AddArray(double_array("error_pct_diag", rel));
  }
  pd->GetFieldData()->AddArray(double_array("normalizer", {e.normalizer}));
  return pd;
}

vtkSmartPointer<vtkPolyData> atlas_export(const Atlas& a) {
  auto pd = triangles_polydata(a.points, a.faces, "Atlas");
  check_size(a.corner_uvs.size(), 3 * a.faces.size(), "Atlas corner_uvs");
  check_size(a.face_chart.size(), a.faces.size(), "Atlas face_chart");
  auto uv = named<vtkDoubleArray>("corner_uv", 6, static_cast<vtkIdType>(a.faces.size()));
  for (std::size_t f = 0; f < a.faces.size(); ++f) {
    for (int k = 0; k < 6; ++k) uv->SetComponent(static_cast<vtkIdType>(f), k, a.corner_uvs[3 * f + k / 2][k % 2]);
  }
  pd->GetCellData()->AddArray(uv);
  pd->GetCellData()->AddArray(int_array("chart", a.face_chart));
  std::vector<int> region, faces, rect_x, rect_y, rect_w, rect_h, relaxed;
  std::vector<double> area_3d, area_uv, angle;
  std::vector<Vec3> normal;
  for (const auto& c : a.charts) {
    region.push_back(c.region);
    faces.push_back(c.faces);
    rect_x.push_back(c.x), rect_y.push_back(c.y), rect_w.push_back(c.w), rect_h.push_back(c.h);
    relaxed.push_back(c.relaxed ? 1 : 0);
    area_3d.push_back(c.area_3d), area_uv.push_back(c.area_uv), angle.push_back(c.angle);
    normal.push_back(c.normal);
  }
  auto* fd = pd->GetFieldData();
  fd->AddArray(int_array("chart_region", region));
  fd->AddArray(int_array("chart_faces", faces));
  fd->AddArray(vec3_array("chart_normal", normal));
  fd->AddArray(double_array("chart_area_3d", area_3d));
  fd->AddArray(double_array("chart_area_uv", area_uv));
  fd->AddArray(double_array("chart_angle", angle));
  fd->AddArray(int_array("chart_x", rect_x));
  fd->AddArray(int_array("chart_y", rect_y));
  fd->AddArray(int_array("chart_w", rect_w));
  fd->AddArray(int_array("chart_h", rect_h));
  fd->AddArray(int_array("chart_relaxed", relaxed));
  fd->AddArray(double_array("texels_per_unit", {a.texels_per_unit}));
  add_int(fd, "image_width", a.image.width);
  add_int(fd, "image_height", a.image.height);
  return pd;
}

}  // namespace

vtkSmartPointer<vtkPolyData> export_polydata(const ViewItem& item, const VtpOptions& options) {
  const std::string type = type_of(item);
  const Value& v = *item.value;
  if (type == TriMesh::kTypeName) {
    auto pd = trimesh_export(value_as<TriMesh>(v));
    if (item.partition && item.partition->labels.size() == value_as<TriMesh>(v).num_faces()) {
      pd->GetCellData()->AddArray(int_array("region", item.partition->labels));
    }
    return pd;
  }
  if (type == FaceField::kTypeName) {
    const auto& m = require_mesh(item);
    const auto& field = value_as<FaceField>(v);
    check_size(field.values.size(), m.num_faces(), "FaceField (one value per face of the mesh)");
    auto pd = trimesh_export(m);
    pd->GetCellData()->AddArray(vec3_array("field", field.values));
    return pd;
  }
  if (type == Partition::kTypeName) return partition_export(require_mesh(item), value_as<Partition>(v));
  if (type == Generators::kTypeName) return generators_export(value_as<Generators>(v));
  if (type == Constraints::kTypeName) return constraints_export(require_mesh(item), value_as<Constraints>(v));
  if (type == PolyMesh::kTypeName) return polymesh_export(value_as<PolyMesh>(v), item.mesh.get());
  if (type == QuadMesh::kTypeName) return quadmesh_export(value_as<QuadMesh>(v));
  if (type == MultiresSurface::kTypeName) return multires_export(value_as<MultiresSurface>(v), options.level);
  if (type == ErrorField::kTypeName) return error_field_export(value_as<ErrorField>(v));
  if (type == Atlas::kTypeName) return atlas_export(value_as<Atlas>(v));
  throw InvalidInput("viewer: no .vtp export for values of type " + type + " ('" + item.label + "')");
}

}  // namespace patina::viewer

namespace patina {

void export_vtp(const ViewItem& item, const std::filesystem::path& path, const VtpOptions& options) {
  auto pd = viewer::export_polydata(item, options);
  auto parent = path.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw IoError(path.string() + ": cannot write the .vtp export of '" + item.label + "': directory " +
                  parent.string() + " does not exist");
  }
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetFileName(path.string().c_str());
  writer->SetInputData(pd);
  writer->SetDataModeToBinary();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0 || !std::filesystem::exists(path)) {
    throw IoError(path.string() + ": cannot write the .vtp export of '" + item.label +
                  "'; check that the directory exists and is writable");
  }
}

}  // namespace patina
