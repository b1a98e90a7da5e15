// patina.Value: every value type's fields as NumPy arrays, and values built from arrays.
#include "python/values.h"

#include <climits>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "framework/errors.h"
#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/geometry/partition_util.h"
#include "nodes/geometry/types.h"
#include "nodes/io/image_io.h"
#include "nodes/io/load_constraints.h"
#include "nodes/io/mesh_io.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas_types.h"

namespace patina::py {

namespace {

using Shape = std::vector<pb::ssize_t>;

//! A read-only array over `data`, kept alive by `owner` (the Value): no copy.
template <class T>
pb::array view(pb::handle owner, const T* data, Shape shape) {
  pb::array a(pb::dtype::of<T>(), std::move(shape), Shape{}, data, owner);
  pb::detail::array_proxy(a.ptr())->flags &= ~pb::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
template <class V>
pb::array view_vec3(pb::handle owner, const std::vector<V>& v) {
  return view(owner, reinterpret_cast<const double*>(v.data()), {pb::ssize_t(v.size()), 3});
}
template <std::size_t N>
pb::array view_ints(pb::handle owner, const std::vector<std::array<int, N>>& v) {
  return view(owner, reinterpret_cast<const int*>(v.data()), {pb::ssize_t(v.size()), pb::ssize_t(N)});
}
template <class T>
pb::array view_flat(pb::handle owner, const std::vector<T>& v) {
  return view(owner, v.data(), {pb::ssize_t(v.size())});
}
pb::object view_image(pb::handle owner, const Image& im) {
  if (im.width == 0) return pb::none();
  return view(owner, im.pixels.data(), {im.height, im.width, im.channels});
}
//! the face normals OpenMesh keeps in one property array (#F Vec3d)
const double* face_normal_data(const OMesh& m) {
  return reinterpret_cast<const double*>(m.property(m.face_normals_pph()).data());
}
//! (m, 3, 2): per-corner UVs of m triangles
pb::object view_corner_uvs(pb::handle owner, const std::vector<Vec2>& uvs) {
  if (uvs.empty()) return pb::none();
  return view(owner, reinterpret_cast<const double*>(uvs.data()), {pb::ssize_t(uvs.size() / 3), 3, 2});
}
template <class T, class F>
pb::array copy_column(std::size_t n, F get) {
  auto a = pb::array_t<T>(pb::ssize_t(n));
  auto r = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) r(pb::ssize_t(i)) = get(i);
  return a;
}
template <class F>
pb::array copy_rows(std::size_t n, int cols, F get) {
  pb::array_t<double> a({pb::ssize_t(n), pb::ssize_t(cols)});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = get(i);
    for (int k = 0; k < cols; ++k) r(pb::ssize_t(i), k) = v[k];
  }
  return a;
}
pb::array copy_int_rows(const std::vector<std::array<int, 2>>& rows) {
  pb::array_t<int> a({pb::ssize_t(rows.size()), pb::ssize_t(2)});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < 2; ++k) r(pb::ssize_t(i), k) = rows[i][k];
  return a;
}
pb::list copy_int_lists(const std::vector<std::vector<int>>& lists) {
  pb::list out;
  for (const auto& l : lists) out.append(pb::array_t<int>(pb::ssize_t(l.size()), l.data()));
  return out;
}

using Getter = std::function<pb::object(const Value&, pb::handle owner)>;
using FieldTable = std::vector<std::pair<std::string, Getter>>;

template <class T, class F>
std::pair<std::string, Getter> field(std::string name, F f) {
  return {std::move(name), [f](const Value& v, pb::handle owner) -> pb::object { return f(value_as<T>(v), owner); }};
}

// What each value type shows. Arrays named in docs/python.md as views point into the value;
// the others are built here (OpenMesh keeps faces as half-edges; tables of structs).
const std::map<std::string, FieldTable>& field_tables() {
  static const std::map<std::string, FieldTable> tables = [] {
    std::map<std::string, FieldTable> t;
    t["TriMesh"] = {
        field<TriMesh>("vertices",
                       [](const TriMesh& m, pb::handle o) {
                         return view(o, reinterpret_cast<const double*>(m.mesh.points()),
                                     {pb::ssize_t(m.num_vertices()), 3});
                       }),
        field<TriMesh>("faces",
                       [](const TriMesh& m, pb::handle) {
                         pb::array_t<int> a({pb::ssize_t(m.num_faces()), pb::ssize_t(3)});
                         auto r = a.mutable_unchecked<2>();
                         for (std::size_t f = 0; f < m.num_faces(); ++f) {
                           auto fv = m.face_vertices(int(f));
                           for (int k = 0; k < 3; ++k) r(pb::ssize_t(f), k) = fv[k];
                         }
                         return pb::object(std::move(a));
                       }),
        field<TriMesh>("face_normals",
                       [](const TriMesh& m, pb::handle o) -> pb::object {
                         if (!m.mesh.has_face_normals()) return pb::none();
                         return view(o, face_normal_data(m.mesh),
                                     {pb::ssize_t(m.num_faces()), 3});
                       }),
        field<TriMesh>("vertex_colors",
                       [](const TriMesh& m, pb::handle o) -> pb::object {
                         if (m.vertex_colors.empty()) return pb::none();
                         return view_vec3(o, m.vertex_colors);
                       }),
        field<TriMesh>("corner_uvs", [](const TriMesh& m, pb::handle o) { return view_corner_uvs(o, m.corner_uvs); }),
        field<TriMesh>("texture", [](const TriMesh& m, pb::handle o) { return view_image(o, m.texture); }),
        field<TriMesh>("texture_name", [](const TriMesh& m, pb::handle) { return pb::str(m.texture_name); }),
        field<TriMesh>("source_name", [](const TriMesh& m, pb::handle) { return pb::str(m.source_name); }),
    };
    t["Image"] = {field<Image>("pixels", [](const Image& im, pb::handle o) { return view_image(o, im); })};
    t["FaceField"] = {field<FaceField>("values", [](const FaceField& f, pb::handle o) { return view_vec3(o, f.values); })};
    t["Partition"] = {
        field<Partition>("labels", [](const Partition& p, pb::handle o) { return view_flat(o, p.labels); }),
        field<Partition>("num_regions", [](const Partition& p, pb::handle) { return pb::int_(p.num_regions); }),
        field<Partition>("regions",
                         [](const Partition& p, pb::handle) {
                           const auto& r = p.regions;
                           pb::dict d;
                           d["normal"] = copy_rows(r.size(), 3, [&](std::size_t i) { return r[i].normal; });
                           d["center"] = copy_rows(r.size(), 3, [&](std::size_t i) { return r[i].center; });
                           d["area"] = copy_column<double>(r.size(), [&](std::size_t i) { return r[i].area; });
                           d["faces"] = copy_column<int>(r.size(), [&](std::size_t i) { return r[i].faces; });
                           d["parent"] = copy_column<int>(r.size(), [&](std::size_t i) { return r[i].parent; });
                           return pb::object(d);
                         }),
    };
    t["Generators"] = {
        field<Generators>("face",
                          [](const Generators& g, pb::handle) {
                            return copy_column<int>(g.seeds.size(), [&](std::size_t i) { return g.seeds[i].face; });
                          }),
        field<Generators>("region",
                          [](const Generators& g, pb::handle) {
                            return copy_column<int>(g.seeds.size(), [&](std::size_t i) { return g.seeds[i].region; });
                          }),
        field<Generators>("point",
                          [](const Generators& g, pb::handle) {
                            return copy_rows(g.seeds.size(), 3, [&](std::size_t i) { return g.seeds[i].point; });
                          }),
    };
    t["Constraints"] = {
        field<Constraints>("edges",
                           [](const Constraints& c, pb::handle) {
                             std::vector<std::array<int, 2>> e;
                             for (const auto& x : c.edges) e.push_back({x.v0, x.v1});
                             return copy_int_rows(e);
                           }),
        field<Constraints>("tags",
                           [](const Constraints& c, pb::handle) {
                             return copy_column<std::uint8_t>(c.edges.size(),
                                                              [&](std::size_t i) { return std::uint8_t(c.edges[i].tag); });
                           }),
        field<Constraints>("curves", [](const Constraints& c, pb::handle) { return copy_int_lists(c.curves); }),
        field<Constraints>("curve_points",
                           [](const Constraints& c, pb::handle o) {
                             pb::list l;
                             for (const auto& pts : c.curve_points) l.append(view_vec3(o, pts));
                             return l;
                           }),
    };
    t["PolyMesh"] = {
        field<PolyMesh>("points", [](const PolyMesh& m, pb::handle o) { return view_vec3(o, m.points); }),
        field<PolyMesh>("point_input_vertex", [](const PolyMesh& m, pb::handle o) { return view_flat(o, m.point_input_vertex); }),
        field<PolyMesh>("faces", [](const PolyMesh& m, pb::handle) { return copy_int_lists(m.faces); }),
        field<PolyMesh>("face_region", [](const PolyMesh& m, pb::handle o) { return view_flat(o, m.face_region); }),
        field<PolyMesh>("edges",
                        [](const PolyMesh& m, pb::handle) {
                          const auto& e = m.edges;
                          std::vector<std::array<int, 2>> ends, faces;
                          std::vector<std::vector<int>> chains;
                          for (const auto& x : e) {
                            ends.push_back({x.v0, x.v1});
                            faces.push_back(x.faces);
                            chains.push_back(x.chain);
                          }
                          pb::dict d;
                          d["vertices"] = copy_int_rows(ends);
                          d["faces"] = copy_int_rows(faces);
                          d["sharp"] = copy_column<bool>(e.size(), [&](std::size_t i) { return e[i].sharp; });
                          d["boundary"] = copy_column<bool>(e.size(), [&](std::size_t i) { return e[i].boundary; });
                          d["chains"] = copy_int_lists(chains);
                          return pb::object(d);
                        }),
        field<PolyMesh>("euler_characteristic", [](const PolyMesh& m, pb::handle) { return pb::int_(m.euler_characteristic); }),
        field<PolyMesh>("boundary_loops", [](const PolyMesh& m, pb::handle) { return pb::int_(m.boundary_loops); }),
    };
    t["QuadMesh"] = {
        field<QuadMesh>("points", [](const QuadMesh& m, pb::handle o) { return view_vec3(o, m.points); }),
        field<QuadMesh>("faces", [](const QuadMesh& m, pb::handle o) { return view_ints(o, m.faces); }),
        field<QuadMesh>("face_coarse", [](const QuadMesh& m, pb::handle o) { return view_flat(o, m.face_coarse); }),
        field<QuadMesh>("shape_numbers", [](const QuadMesh& m, pb::handle o) { return view_flat(o, m.shape_numbers); }),
        field<QuadMesh>("valences", [](const QuadMesh& m, pb::handle o) { return view_flat(o, m.valences); }),
        field<QuadMesh>("on_boundary", [](const QuadMesh& m, pb::handle o) { return view_flat(o, m.on_boundary); }),
        field<QuadMesh>("creases", [](const QuadMesh& m, pb::handle o) { return view_ints(o, m.creases); }),
    };
    t["MultiresSurface"] = {
        field<MultiresSurface>("levels",
                               [](const MultiresSurface& s, pb::handle o) {
                                 pb::list l;
                                 for (const auto& lv : s.levels) {
                                   pb::dict d;
                                   d["points"] = view_vec3(o, lv.points);
                                   d["faces"] = view_ints(o, lv.faces);
                                   l.append(d);
                                 }
                                 return l;
                               }),
        field<MultiresSurface>("details",
                               [](const MultiresSurface& s, pb::handle o) {
                                 pb::list l;
                                 for (const auto& d : s.details) l.append(view_vec3(o, d));
                                 return l;
                               }),
        field<MultiresSurface>("creases", [](const MultiresSurface& s, pb::handle o) { return view_ints(o, s.creases); }),
        field<MultiresSurface>("finest_colors",
                               [](const MultiresSurface& s, pb::handle o) -> pb::object {
                                 if (s.finest_colors.empty()) return pb::none();
                                 return view_vec3(o, s.finest_colors);
                               }),
        field<MultiresSurface>("level_colors",
                               [](const MultiresSurface& s, pb::handle o) {
                                 pb::list l;
                                 for (const auto& c : s.level_colors) l.append(view_vec3(o, c));
                                 return l;
                               }),
        field<MultiresSurface>("level_uvs",
                               [](const MultiresSurface& s, pb::handle o) {
                                 pb::list l;
                                 for (const auto& u : s.level_uvs)
                                   l.append(view(o, reinterpret_cast<const double*>(u.data()), {pb::ssize_t(u.size()), 2}));
                                 return l;
                               }),
        field<MultiresSurface>("finest_split", [](const MultiresSurface& s, pb::handle o) { return view_flat(o, s.finest_split); }),
    };
    t["Atlas"] = {
        field<Atlas>("points", [](const Atlas& a, pb::handle o) { return view_vec3(o, a.points); }),
        field<Atlas>("faces", [](const Atlas& a, pb::handle o) { return view_ints(o, a.faces); }),
        field<Atlas>("corner_uvs", [](const Atlas& a, pb::handle o) { return view_corner_uvs(o, a.corner_uvs); }),
        field<Atlas>("face_chart", [](const Atlas& a, pb::handle o) { return view_flat(o, a.face_chart); }),
        field<Atlas>("image", [](const Atlas& a, pb::handle o) { return view_image(o, a.image); }),
        field<Atlas>("charts",
                     [](const Atlas& a, pb::handle) {
                       const auto& c = a.charts;
                       const std::size_t n = c.size();
                       pb::dict d;
                       d["region"] = copy_column<int>(n, [&](std::size_t i) { return c[i].region; });
                       d["normal"] = copy_rows(n, 3, [&](std::size_t i) { return c[i].normal; });
                       d["faces"] = copy_column<int>(n, [&](std::size_t i) { return c[i].faces; });
                       d["area_3d"] = copy_column<double>(n, [&](std::size_t i) { return c[i].area_3d; });
                       d["area_uv"] = copy_column<double>(n, [&](std::size_t i) { return c[i].area_uv; });
                       d["rect"] = copy_rows(n, 4, [&](std::size_t i) {
                         return std::array<double, 4>{double(c[i].x), double(c[i].y), double(c[i].w), double(c[i].h)};
                       });
                       d["angle"] = copy_column<double>(n, [&](std::size_t i) { return c[i].angle; });
                       d["relaxed"] = copy_column<bool>(n, [&](std::size_t i) { return c[i].relaxed; });
                       return pb::object(d);
                     }),
        field<Atlas>("texels_per_unit", [](const Atlas& a, pb::handle) { return pb::float_(a.texels_per_unit); }),
        field<Atlas>("padding", [](const Atlas& a, pb::handle) { return pb::int_(a.padding); }),
        field<Atlas>("image_format", [](const Atlas& a, pb::handle) { return pb::str(a.image_format); }),
    };
    t["ErrorField"] = {
        field<ErrorField>("points", [](const ErrorField& e, pb::handle o) { return view_vec3(o, e.points); }),
        field<ErrorField>("triangles", [](const ErrorField& e, pb::handle o) { return view_ints(o, e.triangles); }),
        field<ErrorField>("error", [](const ErrorField& e, pb::handle o) { return view_flat(o, e.error); }),
        field<ErrorField>("normalizer", [](const ErrorField& e, pb::handle) { return pb::float_(e.normalizer); }),
    };
    t["File"] = {
        field<FileValue>("path", [](const FileValue& f, pb::handle) { return pb::str(f.path.string()); }),
        field<FileValue>("content", [](const FileValue& f, pb::handle) { return pb::str(f.content.hex()); }),
    };
    t["ExportedFiles"] = {field<ExportedFiles>("files", [](const ExportedFiles& e, pb::handle) {
      pb::list l;
      for (const auto& [p, bytes] : e.files) l.append(pb::make_tuple(p, pb::bytes(bytes)));
      return l;
    })};
    return t;
  }();
  return tables;
}

const FieldTable& fields_of(const Value& v) {
  static const FieldTable none;
  auto it = field_tables().find(std::string(v.type_name()));
  return it == field_tables().end() ? none : it->second;
}

// --- checks of arrays handed in ----------------------------------------------------------

std::string shape_text(const pb::array& a) {
  std::string s = "(";
  for (pb::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

//! `h` as a float64 array of `ndim` dimensions whose trailing sizes are `trailing` (-1: any).
pb::array_t<double, pb::array::c_style | pb::array::forcecast> real_array(const std::string& what, const pb::handle& h,
                                                                         int ndim, std::vector<pb::ssize_t> trailing,
                                                                         const std::string& expected) {
  pb::array a = pb::array::ensure(h);
  if (!a) throw pb::type_error(what + " must be an array of numbers " + expected);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw pb::type_error(what + " must hold numbers, got dtype " + std::string(pb::str(a.dtype())));
  bool ok = a.ndim() == ndim;
  for (std::size_t k = 0; ok && k < trailing.size(); ++k)
    ok = trailing[k] < 0 || a.shape(ndim - pb::ssize_t(trailing.size()) + pb::ssize_t(k)) == trailing[k];
  if (!ok) throw pb::value_error(what + " must have shape " + expected + ", got " + shape_text(a));
  return pb::array_t<double, pb::array::c_style | pb::array::forcecast>::ensure(a);
}

//! `h` as vertex ids, shape (m, k >= 3). Ids within int go to the reader's checks; larger ones
//! get the reader's message here (they cannot be stored to be checked there).
std::vector<std::vector<int>> index_rows(const std::string& what, const pb::handle& h, const std::string& name,
                                         std::size_t num_vertices) {
  pb::array a = pb::array::ensure(h);
  if (!a) throw pb::type_error(what + " must be an (m, 3) array of vertex ids");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw pb::type_error(what + " must hold integer vertex ids, got dtype " + std::string(pb::str(a.dtype())));
  if (a.ndim() != 2 || a.shape(1) < 3)
    throw pb::value_error(what + " must have shape (m, 3) (triangles) or (m, k >= 3) (polygons), got " + shape_text(a));
  auto ids = pb::array_t<long long, pb::array::c_style | pb::array::forcecast>::ensure(a);
  auto r = ids.unchecked<2>();
  std::vector<std::vector<int>> rows(std::size_t(r.shape(0)));
  for (pb::ssize_t f = 0; f < r.shape(0); ++f)
    for (pb::ssize_t k = 0; k < r.shape(1); ++k) {
      const long long v = r(f, k);
      if (v < INT_MIN || v > INT_MAX)
        throw InvalidInput(name + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                           ", but the file has " + std::to_string(num_vertices) + " vertices (valid ids 0.." +
                           std::to_string(long(num_vertices) - 1) +
                           "); the file is truncated or its indices are corrupt (repair cannot fix this)");
      rows[std::size_t(f)].push_back(int(v));
    }
  return rows;
}

std::vector<Vec3> vec3_rows(const pb::array_t<double, pb::array::c_style | pb::array::forcecast>& a) {
  auto r = a.unchecked<2>();
  std::vector<Vec3> out(std::size_t(r.shape(0)));
  for (pb::ssize_t i = 0; i < r.shape(0); ++i) out[std::size_t(i)] = Vec3(r(i, 0), r(i, 1), r(i, 2));
  return out;
}

const TriMesh& mesh_arg(const pb::handle& h, const std::string& what) {
  ValuePtr v = unwrap(h, what);
  if (v->type_name() != TriMesh::kTypeName)
    throw pb::type_error(what + " must be a TriMesh value, got a " + std::string(v->type_name()));
  return static_cast<const TriMesh&>(*v);
}

//! Builds a TriMesh from arrays through the reader's validation (build_trimesh).
pb::object make_mesh(const pb::handle& vertices, const pb::handle& faces, const pb::handle& vertex_colors,
                     const pb::handle& corner_uvs, const std::string& name, bool repair) {
  RawMesh raw;
  raw.name = name;
  raw.points = vec3_rows(real_array("patina.mesh: vertices", vertices, 2, {3}, "(n, 3)"));
  raw.polygons = index_rows("patina.mesh: faces", faces, name, raw.points.size());
  if (!vertex_colors.is_none()) {
    auto c = real_array("patina.mesh: vertex_colors", vertex_colors, 2, {3}, "(n, 3), RGB in [0, 1]");
    if (std::size_t(c.shape(0)) != raw.points.size())
      throw pb::value_error("patina.mesh: vertex_colors has " + std::to_string(c.shape(0)) + " rows for " +
                            std::to_string(raw.points.size()) + " vertices");
    raw.vertex_colors = vec3_rows(c);
    for (std::size_t v = 0; v < raw.vertex_colors.size(); ++v)
      for (int k = 0; k < 3; ++k)
        if (!(raw.vertex_colors[v][k] >= 0 && raw.vertex_colors[v][k] <= 1))
          throw InvalidInput(name + ": vertex " + std::to_string(v) + " has color component " +
                             std::to_string(raw.vertex_colors[v][k]) + " outside [0, 1]");
  }
  if (!corner_uvs.is_none()) {
    auto u = real_array("patina.mesh: corner_uvs", corner_uvs, 3, {-1, 2}, "(m, k, 2), one (u, v) per face corner");
    auto r = u.unchecked<3>();
    if (std::size_t(r.shape(0)) != raw.polygons.size() || std::size_t(r.shape(1)) != raw.polygons[0].size())
      throw pb::value_error("patina.mesh: corner_uvs must have shape (" + std::to_string(raw.polygons.size()) + ", " +
                            std::to_string(raw.polygons[0].size()) + ", 2), got " + shape_text(u));
    raw.polygon_uvs.resize(raw.polygons.size());
    for (pb::ssize_t f = 0; f < r.shape(0); ++f)
      for (pb::ssize_t k = 0; k < r.shape(1); ++k) {
        if (!std::isfinite(r(f, k, 0)) || !std::isfinite(r(f, k, 1)))
          throw InvalidInput(name + ": face " + std::to_string(f) + " has a non-finite texture coordinate");
        raw.polygon_uvs[std::size_t(f)].push_back(Vec2(r(f, k, 0), r(f, k, 1)));
      }
  }
  LoadMeshOptions opts;
  opts.repair = repair;
  TriMesh m;
  {
    pb::gil_scoped_release nogil;
    m = build_trimesh(raw, opts);
  }
  return wrap(share_value(std::move(m)));
}

pb::object make_image(const pb::handle& pixels) {
  pb::array a = pb::array::ensure(pixels);
  if (!a) throw pb::type_error("patina.image: pixels must be an (h, w, c) array");
  const bool bytes = a.dtype().kind() == 'u' && a.dtype().itemsize() == 1;
  if (a.ndim() == 2) a = a.attr("reshape")(a.shape(0), a.shape(1), 1);
  auto f = real_array("patina.image: pixels", a, 3, {-1, -1, -1}, "(h, w) or (h, w, c), c = 1, 3 or 4");
  auto r = f.unchecked<3>();
  const pb::ssize_t h = r.shape(0), w = r.shape(1), c = r.shape(2);
  if (c != 1 && c != 3 && c != 4)
    throw pb::value_error("patina.image: pixels must have 1, 3 or 4 channels, got " + std::to_string(c));
  if (h == 0 || w == 0) throw InvalidInput("patina.image: the image is empty (" + shape_text(a) + ")");
  if (std::uint64_t(h) * std::uint64_t(w) > kMaxImagePixels)
    throw InvalidInput("patina.image: " + std::to_string(w) + " x " + std::to_string(h) +
                       " pixels is more than Patina reads (16384 x 16384)");
  Image im;
  im.width = int(w);
  im.height = int(h);
  im.channels = c == 1 ? 3 : int(c);  // grey is expanded to RGB, as load_image does
  im.pixels.resize(std::size_t(w) * std::size_t(h) * std::size_t(im.channels));
  for (pb::ssize_t y = 0; y < h; ++y)
    for (pb::ssize_t x = 0; x < w; ++x)
      for (int k = 0; k < im.channels; ++k) {
        double v = r(y, x, c == 1 ? 0 : k);
        if (bytes) v /= 255.0;
        if (!(v >= 0 && v <= 1))
          throw InvalidInput("patina.image: pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " +
                             std::to_string(k) + " is " + std::to_string(v) +
                             ", outside [0, 1] (give floats in [0, 1] or uint8)");
        im.at(int(x), int(y), k) = float(v);
      }
  return wrap(share_value(std::move(im)));
}

pb::object make_face_field(const pb::handle& mesh, const pb::handle& values) {
  const TriMesh& m = mesh_arg(mesh, "patina.face_field: mesh");
  auto a = real_array("patina.face_field: values", values, 2, {3}, "(m, 3), one vector per face");
  if (std::size_t(a.shape(0)) != m.num_faces())
    throw InvalidInput("patina.face_field: " + std::to_string(a.shape(0)) + " vectors for a mesh of " +
                       std::to_string(m.num_faces()) + " faces");
  FaceField f;
  f.values = vec3_rows(a);
  for (std::size_t i = 0; i < f.values.size(); ++i)
    if (!std::isfinite(f.values[i][0]) || !std::isfinite(f.values[i][1]) || !std::isfinite(f.values[i][2]))
      throw InvalidInput("patina.face_field: the vector of face " + std::to_string(i) + " is not finite");
  return wrap(share_value(std::move(f)));
}

pb::object make_partition(const pb::handle& mesh, const pb::handle& labels) {
  const TriMesh& m = mesh_arg(mesh, "patina.partition: mesh");
  pb::array a = pb::array::ensure(labels);
  if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u') || a.ndim() != 1)
    throw pb::type_error("patina.partition: labels must be a 1-D array of integer region ids");
  auto l = pb::array_t<long long, pb::array::c_style | pb::array::forcecast>::ensure(a);
  if (std::size_t(l.size()) != m.num_faces())
    throw InvalidInput("patina.partition: the partition labels " + std::to_string(l.size()) + " faces, the mesh has " +
                       std::to_string(m.num_faces()));
  Partition p;
  long long top = -1;
  for (pb::ssize_t f = 0; f < l.size(); ++f) {
    const long long v = l.at(f);
    if (v < 0 || v >= (long long)m.num_faces())
      throw InvalidInput("patina.partition: face " + std::to_string(f) + " has label " + std::to_string(v) +
                         ", outside [0, " + std::to_string(m.num_faces() - 1) + "]");
    top = std::max(top, v);
    p.labels.push_back(int(v));
  }
  p.num_regions = int(top + 1);
  std::vector<int> faces(std::size_t(p.num_regions), 0);
  for (int v : p.labels) ++faces[std::size_t(v)];
  for (std::size_t r = 0; r < faces.size(); ++r)
    if (!faces[r])
      throw InvalidInput("patina.partition: region " + std::to_string(r) + " has no face; number the regions 0.." +
                         std::to_string(p.num_regions - 1) + " without gaps");
  p.regions = region_table(face_geometry(m.mesh), p.labels, p.num_regions);
  return wrap(share_value(std::move(p)));
}

pb::object make_constraints(const pb::handle& mesh, const pb::handle& curves, const std::string& name) {
  const TriMesh& m = mesh_arg(mesh, "patina.constraints: mesh");
  // The load-constraints file format, so the same checks and messages apply.
  nlohmann::json doc = {{"curves", python_to_json(curves)}};
  return wrap(share_value(parse_constraints(m, doc.dump(), name)));
}

}  // namespace

pb::object json_to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return pb::none();
    case nlohmann::json::value_t::boolean: return pb::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return pb::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return pb::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return pb::float_(j.get<double>());
    case nlohmann::json::value_t::string: return pb::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      pb::list l;
      for (const auto& e : j) l.append(json_to_python(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      pb::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[pb::str(it.key())] = json_to_python(it.value());
      return d;
    }
    default: return pb::none();
  }
}

nlohmann::json python_to_json(const pb::handle& h) {
  if (h.is_none()) return nullptr;
  if (pb::isinstance<pb::bool_>(h)) return h.cast<bool>();
  if (pb::isinstance<pb::int_>(h)) return h.cast<long long>();
  if (pb::isinstance<pb::float_>(h)) return h.cast<double>();
  if (pb::isinstance<pb::str>(h)) return h.cast<std::string>();
  if (pb::isinstance<pb::dict>(h)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto [k, v] : h.cast<pb::dict>()) j[pb::str(k).cast<std::string>()] = python_to_json(v);
    return j;
  }
  if (pb::hasattr(h, "tolist")) return python_to_json(h.attr("tolist")());  // NumPy arrays and scalars
  if (pb::isinstance<pb::sequence>(h)) {
    nlohmann::json j = nlohmann::json::array();
    for (auto e : h.cast<pb::sequence>()) j.push_back(python_to_json(e));
    return j;
  }
  throw pb::type_error("cannot use a " + std::string(pb::str(h.get_type().attr("__name__"))) +
                       " as a parameter value (numbers, booleans, strings, lists and dicts are allowed)");
}

pb::object wrap(ValuePtr v) {
  if (v->type_name() == Metrics::kTypeName) return json_to_python(static_cast<const Metrics&>(*v).data);
  return pb::cast(PyValue{std::move(v)});
}

ValuePtr unwrap(const pb::handle& h, const std::string& what) {
  if (pb::isinstance<PyValue>(h)) return h.cast<const PyValue&>().value;
  if (pb::isinstance<pb::dict>(h)) {
    Metrics m;
    m.data = python_to_json(h);
    return share_value(std::move(m));
  }
  throw pb::type_error(what + ": expected a patina.Value, got a " + std::string(pb::str(h.get_type().attr("__name__"))));
}

void define_values(pb::module_& m, const Registry&) {
  pb::class_<PyValue>(m, "Value", "An immutable Patina value (mesh, partition, surface, atlas, ...); fields as NumPy arrays")
      .def_property_readonly("type", [](const PyValue& v) { return std::string(v.value->type_name()); })
      .def_property_readonly("fields",
                             [](const PyValue& v) {
                               std::vector<std::string> names;
                               for (const auto& [n, g] : fields_of(*v.value)) names.push_back(n);
                               return names;
                             })
      .def("__getattr__",
           [](pb::object self, const std::string& name) -> pb::object {
             const auto& v = self.cast<const PyValue&>();
             for (const auto& [n, g] : fields_of(*v.value))
               if (n == name) return g(*v.value, self);
             throw pb::attribute_error("a " + std::string(v.value->type_name()) + " value has no field '" + name + "'");
           })
      .def("to_dict",
           [](pb::object self) {
             const auto& v = self.cast<const PyValue&>();
             pb::dict d;
             for (const auto& [n, g] : fields_of(*v.value)) d[pb::str(n)] = g(*v.value, self);
             return d;
           })
      .def("__dir__",
           [](const PyValue& v) {
             std::vector<std::string> names = {"type", "fields", "to_dict"};
             for (const auto& [n, g] : fields_of(*v.value)) names.push_back(n);
             return names;
           })
      .def("__repr__", [](const PyValue& v) { return "<patina." + std::string(v.value->type_name()) + " value>"; })
      .def("_storage_address",
           [](const PyValue& v, const std::string& name) -> std::uintptr_t {
             // where a viewed field's data lives in the C++ value (tests compare it with the array's)
             const Value& x = *v.value;
             if (name == "vertices") return std::uintptr_t(value_as<TriMesh>(x).mesh.points());
             if (name == "face_normals") return std::uintptr_t(face_normal_data(value_as<TriMesh>(x).mesh));
             if (name == "vertex_colors") return std::uintptr_t(value_as<TriMesh>(x).vertex_colors.data());
             if (name == "corner_uvs") return std::uintptr_t(value_as<TriMesh>(x).corner_uvs.data());
             if (name == "labels") return std::uintptr_t(value_as<Partition>(x).labels.data());
             if (name == "pixels") return std::uintptr_t(value_as<Image>(x).pixels.data());
             if (name == "image") return std::uintptr_t(value_as<Atlas>(x).image.pixels.data());
             if (name == "shape_numbers") return std::uintptr_t(value_as<QuadMesh>(x).shape_numbers.data());
             throw pb::key_error(name);
           });

  m.def("mesh", &make_mesh, pb::arg("vertices"), pb::arg("faces"), pb::arg("vertex_colors") = pb::none(),
        pb::arg("corner_uvs") = pb::none(), pb::arg("name") = "python mesh", pb::arg("repair") = false,
        "A TriMesh from arrays, checked (or repaired) like a mesh file by load-mesh");
  m.def("image", &make_image, pb::arg("pixels"), "An Image from an (h, w[, c]) array: floats in [0, 1] or uint8");
  m.def("face_field", &make_face_field, pb::arg("mesh"), pb::arg("values"), "A FaceField: one 3-vector per face");
  m.def("partition", &make_partition, pb::arg("mesh"), pb::arg("labels"),
        "A Partition from per-face labels 0..k-1; the region table is computed from the mesh");
  m.def("constraints", &make_constraints, pb::arg("mesh"), pb::arg("curves"), pb::arg("name") = "python constraints",
        "Constraints from curves as in a load-constraints file: [{'vertices': [...]}, {'points': [[x, y, z], ...]}]");
}

}  // namespace patina::py
