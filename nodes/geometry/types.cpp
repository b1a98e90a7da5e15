#include "nodes/geometry/types.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "framework/errors.h"
#include "framework/node.h"

namespace patina {

static_assert(std::is_trivially_copyable_v<Vec3> && sizeof(Vec3) == 24);
static_assert(std::is_trivially_copyable_v<Vec2> && sizeof(Vec2) == 16);

// --- TriMesh ---------------------------------------------------------------------------------

std::array<int, 3> TriMesh::face_vertices(int f) const {
  // add_face stores the face's halfedge as the one ending at the first vertex given
  auto h = mesh.halfedge_handle(OMesh::FaceHandle(f));
  std::array<int, 3> v;
  for (int k = 0; k < 3; ++k) {
    v[k] = mesh.to_vertex_handle(h).idx();
    h = mesh.next_halfedge_handle(h);
  }
  return v;
}

double TriMesh::face_area(int f) const {
  auto v = face_vertices(f);
  return 0.5 * OpenMesh::cross(point(v[1]) - point(v[0]), point(v[2]) - point(v[0])).norm();
}

Vec3 TriMesh::face_centroid(int f) const {
  auto v = face_vertices(f);
  return (point(v[0]) + point(v[1]) + point(v[2])) / 3.0;
}

double TriMesh::bbox_diagonal() const {
  // vertices no face uses (bun_zipper.ply has 1113) do not count, unless there are no faces
  const bool any_face = mesh.n_faces() > 0;
  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  bool any = false;
  for (auto vh : mesh.vertices()) {
    if (any_face && mesh.is_isolated(vh)) continue;
    lo.minimize(mesh.point(vh));
    hi.maximize(mesh.point(vh));
    any = true;
  }
  return any ? (hi - lo).norm() : 0.0;
}

double TriMesh::mean_edge_length() const {
  double sum = 0;
  std::size_t n = 0;
  for (auto eh : mesh.edges()) {
    sum += mesh.calc_edge_length(eh);
    ++n;
  }
  return n ? sum / double(n) : 0.0;
}

// --- serialization ---------------------------------------------------------------------------

namespace {

void write_image_bin(const Image& img, BinaryWriter& w) {
  w.i64(img.width);
  w.i64(img.height);
  w.i64(img.channels);
  w.vec(img.pixels);
}

Image read_image_bin(BinaryReader& r) {
  Image img;
  const auto w = r.i64(), h = r.i64(), c = r.i64();
  if (w < 0 || h < 0 || c < 0 || w > (1 << 20) || h > (1 << 20) || c > 64)
    throw IoError("corrupt Image entry: size " + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c));
  img.width = int(w);
  img.height = int(h);
  img.channels = int(c);
  img.pixels = r.vec<float>();
  if (img.width < 0 || img.height < 0 || img.channels < 0 ||
      img.pixels.size() != std::size_t(img.width) * img.height * img.channels)
    throw IoError("corrupt Image entry: pixel count does not match its size");
  return img;
}

void write_trimesh(const TriMesh& t, BinaryWriter& w) {
  const auto& m = t.mesh;
  std::vector<Vec3> points;
  points.reserve(m.n_vertices());
  for (auto vh : m.all_vertices()) points.push_back(m.point(vh));
  std::vector<std::array<int, 3>> faces;
  std::vector<Vec3> normals;
  faces.reserve(m.n_faces());
  normals.reserve(m.n_faces());
  for (auto fh : m.all_faces()) {
    if (m.has_face_status() && m.status(fh).deleted())
      throw InvalidInput("TriMesh has deleted faces; call garbage_collection() before putting it on a port");
    faces.push_back(t.face_vertices(fh.idx()));
    normals.push_back(m.normal(fh));
  }
  w.vec(points);
  w.vec(faces);
  w.vec(normals);
  w.vec(t.vertex_colors);
  w.vec(t.corner_uvs);
  write_image_bin(t.texture, w);
  w.str(t.texture_name);
  w.str(t.source_name);
}

ValuePtr read_trimesh(BinaryReader& r) {
  auto t = std::make_shared<TriMesh>();
  auto points = r.vec<Vec3>();
  auto faces = r.vec<std::array<int, 3>>();
  auto normals = r.vec<Vec3>();
  if (normals.size() != faces.size()) throw IoError("corrupt TriMesh entry: face/normal counts differ");
  auto& m = t->mesh;
  m.reserve(points.size(), faces.size() * 3 / 2, faces.size());
  for (auto& p : points) m.add_vertex(p);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int v : faces[f])
      if (v < 0 || std::size_t(v) >= points.size()) throw IoError("corrupt TriMesh entry: bad vertex index");
    auto fh = m.add_face(OMesh::VertexHandle(faces[f][0]), OMesh::VertexHandle(faces[f][1]),
                         OMesh::VertexHandle(faces[f][2]));
    if (!fh.is_valid()) throw IoError("corrupt TriMesh entry: face " + std::to_string(f) + " cannot be rebuilt");
    m.set_normal(fh, normals[f]);
  }
  t->vertex_colors = r.vec<Vec3>();
  t->corner_uvs = r.vec<Vec2>();
  t->texture = read_image_bin(r);
  t->texture_name = r.str();
  t->source_name = r.str();
  return t;
}

void write_partition(const Partition& p, BinaryWriter& w) {
  w.vec(p.labels);
  w.i64(p.num_regions);
  w.u64(p.regions.size());
  for (auto& g : p.regions) {  // field by field: the struct has padding
    w.pod(g.normal);
    w.pod(g.center);
    w.f64(g.area);
    w.i64(g.faces);
    w.i64(g.parent);
  }
}

ValuePtr read_partition(BinaryReader& r) {
  auto p = std::make_shared<Partition>();
  p->labels = r.vec<int>();
  p->num_regions = int(r.i64());
  auto n = r.count(72, "Partition regions");
  p->regions.resize(n);
  for (auto& g : p->regions) {
    g.normal = r.pod<Vec3>();
    g.center = r.pod<Vec3>();
    g.area = r.f64();
    g.faces = int(r.i64());
    g.parent = int(r.i64());
  }
  return p;
}

void write_generators(const Generators& g, BinaryWriter& w) {
  w.u64(g.seeds.size());
  for (auto& s : g.seeds) {
    w.i64(s.face);
    w.i64(s.region);
    w.pod(s.point);
  }
}

ValuePtr read_generators(BinaryReader& r) {
  auto g = std::make_shared<Generators>();
  auto n = r.count(40, "Generators seeds");
  g->seeds.resize(n);
  for (auto& s : g->seeds) {
    s.face = int(r.i64());
    s.region = int(r.i64());
    s.point = r.pod<Vec3>();
  }
  return g;
}

void write_constraints(const Constraints& c, BinaryWriter& w) {
  w.u64(c.edges.size());
  for (auto& e : c.edges) {
    w.i64(e.v0);
    w.i64(e.v1);
    w.u32(std::uint32_t(e.tag));
  }
  w.u64(c.curves.size());
  for (auto& curve : c.curves) w.vec(curve);
  w.u64(c.curve_points.size());
  for (auto& pts : c.curve_points) {
    w.u64(pts.size());
    for (auto& q : pts) w.f64(q[0]), w.f64(q[1]), w.f64(q[2]);
  }
}

ValuePtr read_constraints(BinaryReader& r) {
  auto c = std::make_shared<Constraints>();
  auto n = r.count(20, "Constraints edges");
  c->edges.resize(n);
  for (auto& e : c->edges) {
    e.v0 = int(r.i64());
    e.v1 = int(r.i64());
    auto tag = r.u32();
    if (tag > 2) throw IoError("corrupt Constraints entry: edge tag " + std::to_string(tag));
    e.tag = Constraints::Tag(tag);
  }
  auto nc = r.count(8, "Constraints curves");
  c->curves.resize(nc);
  for (auto& curve : c->curves) curve = r.vec<int>();
  auto np = r.count(8, "Constraints curve point lists");
  c->curve_points.resize(np);
  for (auto& pts : c->curve_points) {
    auto k = r.count(24, "Constraints curve points");
    pts.resize(k);
    for (auto& q : pts) q[0] = r.f64(), q[1] = r.f64(), q[2] = r.f64();
  }
  return c;
}

}  // namespace

void register_types(Registry& registry) {
  registry.add_type({Image::kTypeName, 1, "RGB(A) image, float channels in [0, 1], top row first",
                     [](const Value& v, BinaryWriter& w) { write_image_bin(value_as<Image>(v), w); },
                     [](BinaryReader& r) -> ValuePtr { return std::make_shared<Image>(read_image_bin(r)); }});
  registry.add_type({TriMesh::kTypeName, 1,
                     "triangle mesh (OpenMesh, double) with optional vertex colors, corner UVs and texture",
                     [](const Value& v, BinaryWriter& w) { write_trimesh(value_as<TriMesh>(v), w); },
                     read_trimesh});
  registry.add_type({FaceField::kTypeName, 1, "one 3-vector per face, e.g. smoothed unit normals",
                     [](const Value& v, BinaryWriter& w) { w.vec(value_as<FaceField>(v).values); },
                     [](BinaryReader& r) -> ValuePtr {
                       auto f = std::make_shared<FaceField>();
                       f->values = r.vec<Vec3>();
                       return f;
                     }});
  registry.add_type({Partition::kTypeName, 1, "per-face region labels and a region table",
                     [](const Value& v, BinaryWriter& w) { write_partition(value_as<Partition>(v), w); },
                     read_partition});
  registry.add_type({Generators::kTypeName, 1, "CVT generator seeds (face, region, point)",
                     [](const Value& v, BinaryWriter& w) { write_generators(value_as<Generators>(v), w); },
                     read_generators});
  registry.add_type({Constraints::kTypeName, 2, "tagged feature edges and their polylines",
                     [](const Value& v, BinaryWriter& w) { write_constraints(value_as<Constraints>(v), w); },
                     read_constraints});
}

}  // namespace patina
