// PolyMesh / QuadMesh: cache serialization and exporters (.obj, .ply).
#include <cmath>
#include <fstream>
#include <iomanip>
#include <type_traits>

#include "framework/errors.h"
#include "nodes/geometry/domain.h"

namespace patina {
namespace {

static_assert(std::is_trivially_copyable_v<Vec3>);
static_assert(std::is_trivially_copyable_v<QuadVertexLocation>);

template <class T>
void write_nested(BinaryWriter& w, const std::vector<std::vector<T>>& v) {
  w.u64(v.size());
  for (const auto& x : v) w.vec(x);
}
template <class T>
std::vector<std::vector<T>> read_nested(BinaryReader& r) {
  const auto n = r.u64();
  std::vector<std::vector<T>> v;
  for (std::uint64_t i = 0; i < n; ++i) v.push_back(r.vec<T>());  // each read is bounds-checked
  return v;
}

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw IoError("cannot write '" + path + "'; check that its folder exists and is writable");
  f << std::setprecision(17);
  return f;
}
void close_out(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f) throw IoError("writing '" + path + "' failed (disk full?)");
}

}  // namespace

void QuadVertexLocation::add(int c, double w) {
  for (int k = 0; k < kLocationCorners; ++k)
    if (corner[k] == c) {
      weight[k] += w;
      return;
    }
  for (int k = 0; k < kLocationCorners; ++k)
    if (corner[k] < 0) {
      corner[k] = c;
      weight[k] = w;
      return;
    }
  throw InvalidInput("QuadVertexLocation: more than " + std::to_string(kLocationCorners) + " corners");
}

void write_polymesh(const PolyMesh& m, BinaryWriter& w) {
  w.vec(m.points);
  w.vec(m.point_input_vertex);
  write_nested(w, m.faces);
  w.vec(m.face_region);
  w.u64(m.edges.size());
  for (const auto& e : m.edges) {
    w.i64(e.v0);
    w.i64(e.v1);
    w.vec(e.chain);
    w.u32(e.sharp);
    w.u32(e.boundary);
    w.vec(e.chain_points);
    w.i64(e.faces[0]);
    w.i64(e.faces[1]);
  }
  write_nested(w, m.face_edges);
  write_nested(w, m.face_edge_forward);
  w.i64(m.input_vertices);
  w.i64(m.euler_characteristic);
  w.i64(m.boundary_loops);
}

std::shared_ptr<PolyMesh> read_polymesh(BinaryReader& r) {
  auto m = std::make_shared<PolyMesh>();
  m->points = r.vec<Vec3>();
  m->point_input_vertex = r.vec<int>();
  m->faces = read_nested<int>(r);
  m->face_region = r.vec<int>();
  const auto ne = r.u64();
  for (std::uint64_t i = 0; i < ne; ++i) {
    PolyMesh::Edge e;
    e.v0 = int(r.i64());
    e.v1 = int(r.i64());
    e.chain = r.vec<int>();
    e.sharp = r.u32() != 0;
    e.boundary = r.u32() != 0;
    e.chain_points = r.vec<Vec3>();
    e.faces[0] = int(r.i64());
    e.faces[1] = int(r.i64());
    m->edges.push_back(std::move(e));
  }
  m->face_edges = read_nested<int>(r);
  m->face_edge_forward = read_nested<std::uint8_t>(r);
  m->input_vertices = int(r.i64());
  m->euler_characteristic = int(r.i64());
  m->boundary_loops = int(r.i64());
  return m;
}

void write_quadmesh(const QuadMesh& m, BinaryWriter& w) {
  w.vec(m.points);
  w.vec(m.faces);
  w.vec(m.face_coarse);
  w.vec(m.shape_numbers);
  w.vec(m.valences);
  w.vec(m.on_boundary);
  w.vec(m.creases);
  w.vec(m.vertex_location);
  write_nested(w, m.split_faces);
  w.vec(m.split_face_coarse);
  write_nested(w, m.split_face_corners);
}

std::shared_ptr<QuadMesh> read_quadmesh(BinaryReader& r) {
  auto m = std::make_shared<QuadMesh>();
  m->points = r.vec<Vec3>();
  m->faces = r.vec<std::array<int, 4>>();
  m->face_coarse = r.vec<int>();
  m->shape_numbers = r.vec<double>();
  m->valences = r.vec<int>();
  m->on_boundary = r.vec<std::uint8_t>();
  m->creases = r.vec<std::array<int, 2>>();
  m->vertex_location = r.vec<QuadVertexLocation>();
  m->split_faces = read_nested<int>(r);
  m->split_face_coarse = r.vec<int>();
  m->split_face_corners = read_nested<int>(r);
  return m;
}

void export_polymesh_obj(const PolyMesh& m, const std::string& path) {
  auto f = open_out(path);
  f << "# Patina coarse mesh M_B: " << m.points.size() << " vertices, " << m.edges.size()
    << " edges, " << m.faces.size() << " faces; then each coarse edge's input chain\n";
  f << "o coarse_faces\n";
  for (const auto& p : m.points) f << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (const auto& face : m.faces) {
    f << 'f';
    for (int v : face) f << ' ' << v + 1;
    f << '\n';
  }
  f << "o chains\n";
  std::size_t base = m.points.size() + 1;
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    const auto& E = m.edges[e];
    for (const auto& p : E.chain_points) f << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    f << "g " << (E.sharp ? "sharp" : E.boundary ? "boundary" : "inner") << "\nl";
    for (std::size_t i = 0; i < E.chain_points.size(); ++i) f << ' ' << base + i;
    f << '\n';
    base += E.chain_points.size();
  }
  close_out(f, path);
}

void export_chains_obj(const PolyMesh& m, const std::string& path) {
  auto f = open_out(path);
  f << "# Patina coarse edge chains: " << m.edges.size() << " polylines\n";
  std::size_t base = 1;
  for (const auto& E : m.edges) {
    for (const auto& p : E.chain_points) f << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    f << 'l';
    for (std::size_t i = 0; i < E.chain_points.size(); ++i) f << ' ' << base + i;
    f << '\n';
    base += E.chain_points.size();
  }
  close_out(f, path);
}

void export_polymesh_ply(const PolyMesh& m, const std::string& path) {
  auto f = open_out(path);
  f << "ply\nformat ascii 1.0\ncomment Patina coarse mesh M_B\nelement vertex " << m.points.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nproperty int input_vertex\n"
    << "element face " << m.faces.size()
    << "\nproperty list uchar int vertex_indices\nproperty int region\nproperty int sides\nend_header\n";
  for (std::size_t v = 0; v < m.points.size(); ++v)
    f << m.points[v][0] << ' ' << m.points[v][1] << ' ' << m.points[v][2] << ' '
      << (v < m.point_input_vertex.size() ? m.point_input_vertex[v] : -1) << '\n';
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    if (m.faces[i].size() > 255) throw InvalidInput("PLY export: coarse face " + std::to_string(i) + " has more than 255 sides");
    f << m.faces[i].size();
    for (int v : m.faces[i]) f << ' ' << v;
    f << ' ' << (i < m.face_region.size() ? m.face_region[i] : -1) << ' ' << m.faces[i].size() << '\n';
  }
  close_out(f, path);
}

void export_quadmesh_obj(const QuadMesh& m, const std::string& path) {
  auto f = open_out(path);
  f << "# Patina quad domain M_H0: " << m.points.size() << " vertices, " << m.faces.size() << " quads\n";
  for (const auto& p : m.points) f << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (const auto& q : m.faces) f << "f " << q[0] + 1 << ' ' << q[1] + 1 << ' ' << q[2] + 1 << ' ' << q[3] + 1 << '\n';
  close_out(f, path);
}

void export_quadmesh_ply(const QuadMesh& m, const std::string& path) {
  auto f = open_out(path);
  f << "ply\nformat ascii 1.0\ncomment Patina quad domain M_H0; vertex kind 0 corner 1 coarse edge 2 coarse face\n"
    << "element vertex " << m.points.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nproperty int valence\nproperty int kind\n"
    << "element face " << m.faces.size()
    << "\nproperty list uchar int vertex_indices\nproperty int coarse_face\nproperty double shape_number\nend_header\n";
  for (std::size_t v = 0; v < m.points.size(); ++v)
    f << m.points[v][0] << ' ' << m.points[v][1] << ' ' << m.points[v][2] << ' '
      << (v < m.valences.size() ? m.valences[v] : 0) << ' '
      << (v < m.vertex_location.size() ? int(m.vertex_location[v].kind) : -1) << '\n';
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    const double s = i < m.shape_numbers.size() ? m.shape_numbers[i] : 0;
    f << "4 " << m.faces[i][0] << ' ' << m.faces[i][1] << ' ' << m.faces[i][2] << ' ' << m.faces[i][3] << ' '
      << (i < m.face_coarse.size() ? m.face_coarse[i] : -1) << ' ' << (std::isfinite(s) ? s : 1e30) << '\n';
  }
  close_out(f, path);
}

void register_domain_types(Registry& registry) {
  ValueType pm;
  pm.name = PolyMesh::kTypeName;
  pm.version = 1;
  pm.doc = "coarse polygon mesh M_B: coarse vertices, edges with their input chains, faces = regions";
  pm.write = [](const Value& v, BinaryWriter& w) { write_polymesh(value_as<PolyMesh>(v), w); };
  pm.read = [](BinaryReader& r) -> ValuePtr { return read_polymesh(r); };
  registry.add_type(std::move(pm));
  ValueType qm;
  qm.name = QuadMesh::kTypeName;
  qm.version = 1;
  qm.doc = "all-quad base domain M_H0 with shape numbers, valences and vertex locations on M_B";
  qm.write = [](const Value& v, BinaryWriter& w) { write_quadmesh(value_as<QuadMesh>(v), w); };
  qm.read = [](BinaryReader& r) -> ValuePtr { return read_quadmesh(r); };
  registry.add_type(std::move(qm));

  registry.add_exporter(PolyMesh::kTypeName, ".obj",
                        "coarse polygons (object coarse_faces) and each coarse edge's input chain as a polyline (object chains)",
                        [](const Value& v, const std::filesystem::path& p) { export_polymesh_obj(value_as<PolyMesh>(v), p.string()); });
  registry.add_exporter(PolyMesh::kTypeName, ".ply", "coarse polygons with face properties region, sides",
                        [](const Value& v, const std::filesystem::path& p) { export_polymesh_ply(value_as<PolyMesh>(v), p.string()); });
  registry.add_exporter(QuadMesh::kTypeName, ".obj", "quads",
                        [](const Value& v, const std::filesystem::path& p) { export_quadmesh_obj(value_as<QuadMesh>(v), p.string()); });
  registry.add_exporter(QuadMesh::kTypeName, ".ply",
                        "quads with face coarse_face, shape_number and vertex valence, kind",
                        [](const Value& v, const std::filesystem::path& p) { export_quadmesh_ply(value_as<QuadMesh>(v), p.string()); });
}

}  // namespace patina
