// Writing meshes through OpenMesh, and a TriMesh built from arrays.
// OpenMesh's IO headers must come before any mesh header (OpenMesh documentation).
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include "nodes/io/mesh_io_internal.h"

#include <algorithm>
#include <fstream>

#include "framework/errors.h"

namespace patina {
namespace fs = std::filesystem;

using namespace mesh_io_detail;

namespace {

//! a compacted copy of the mesh (OpenMesh's writers index elements by handle)
OMesh export_copy(const TriMesh& mesh) {
  OMesh m = mesh.mesh;
  m.garbage_collection();
  return m;
}

void check_writable(const std::string& path) {
  auto parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw IoError("cannot write '" + path + "': folder '" + parent.string() + "' does not exist");
}

void om_write(const OMesh& m, const std::string& path, OpenMesh::IO::Options opt, std::streamsize precision) {
  bool ok;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::write_mesh(m, path, opt, precision);
  }
  if (!ok) throw IoError("cannot write '" + path + "' (OpenMesh's writer failed; is the folder writable?)");
}

}  // namespace

void write_mesh(const TriMesh& mesh, const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
    throw IoError("cannot write '" + path + "': unsupported mesh format '" + ext + "' (use .ply, .obj, .off or .stl)");
  check_writable(path);
  if (mesh.mesh.has_face_status())
    for (auto fh : mesh.mesh.all_faces())
      if (mesh.mesh.status(fh).deleted())
        throw InvalidInput("write_mesh: the mesh has deleted faces; call garbage_collection() before writing");
  OMesh m = export_copy(mesh);
  using O = OpenMesh::IO::Options;
  O opt;
  const bool colors = mesh.vertex_colors.size() == m.n_vertices() && m.n_vertices() > 0;
  // OpenMesh 9's OBJ writer refuses vertex colors; STL has none
  if (colors && ext != ".stl" && ext != ".obj") {
    m.request_vertex_colors();
    for (auto vh : m.vertices()) {
      auto c = mesh.vertex_colors[vh.idx()];
      auto q = [](double x) { return (unsigned char)std::lround(std::clamp(x, 0.0, 1.0) * 255.0); };
      m.set_color(vh, OMesh::Color(q(c[0]), q(c[1]), q(c[2])));
    }
    opt += O::VertexColor;
  }
  if (ext == ".ply") {
    om_write(m, path, opt + O::Binary, 9);
    return;
  }
  if (ext == ".stl") {
    om_write(m, path, O::Binary, 9);
    return;
  }
  if (ext == ".off") {
    om_write(m, path, opt, 9);
    return;
  }
  // OBJ: UVs as per-halfedge texcoords (OpenMesh's OBJ writer keys them by the halfedge's
  // to-vertex); a texture goes next to it as <stem>_texture.png and the writer's material file
  // (<stem>.mat, OpenMesh's name) is rewritten to reference it through map_Kd.
  const bool uvs = mesh.corner_uvs.size() == 3 * m.n_faces() && m.n_faces() > 0;
  const bool tex = uvs && mesh.texture.width > 0;
  if (uvs) {
    m.request_halfedge_texcoords2D();
    // OpenMesh's writer lists the texcoords of every halfedge, boundary ones included: give
    // those a value that is used anyway so no garbage `vt` lines appear
    for (auto h : m.halfedges()) m.set_texcoord2D(h, mesh.corner_uvs[0]);
    for (auto fh : m.faces()) {
      auto fv = mesh.face_vertices(fh.idx());
      for (auto h : m.fh_range(fh)) {
        int k = 0;
        while (k < 2 && fv[k] != m.to_vertex_handle(h).idx()) ++k;
        m.set_texcoord2D(h, mesh.corner_uvs[3 * fh.idx() + k]);
      }
    }
    opt += O::FaceTexCoord;
  }
  if (tex) {
    m.request_face_colors();
    for (auto fh : m.faces()) m.set_color(fh, OMesh::Color(255, 255, 255));
    opt += O::FaceColor;
  }
  om_write(m, path, opt, 10);
  if (tex) {
    const fs::path p(path);
    const std::string png = p.stem().string() + "_texture.png";
    write_image(mesh.texture, (p.parent_path() / png).string());
    const fs::path mat = p.parent_path() / (p.stem().string() + ".mat");
    std::ofstream out(mat, std::ios::trunc);
    out << "# written by Patina; texture '" << mesh.texture_name << "'\n"
        << "newmtl mat0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " << png << "\n";
    if (!out) throw IoError("cannot write material file '" + mat.string() + "'");
  }
}

void write_partition_ply(const TriMesh& mesh, const Partition& p, const std::string& path) {
  if (p.labels.size() != mesh.num_faces())
    throw InvalidInput("write_partition_ply: the partition has " + std::to_string(p.labels.size()) +
                       " labels but the mesh has " + std::to_string(mesh.num_faces()) +
                       " faces; export the partition with the mesh it was computed on");
  if (extension_of(path) != ".ply") throw IoError("write_partition_ply: '" + path + "' must end in .ply");
  check_writable(path);
  OMesh m = export_copy(mesh);
  m.request_face_colors();
  OpenMesh::FPropHandleT<int> region;
  m.add_property(region, "region");
  m.property(region).set_persistent(true);
  for (auto fh : m.faces()) {
    int r = p.labels[fh.idx()];
    m.property(region, fh) = r;
    auto c = region_color(r);
    m.set_color(fh, OMesh::Color(c[0], c[1], c[2]));
  }
  using O = OpenMesh::IO::Options;
  om_write(m, path, O::Binary | O::FaceColor | O::Custom, 9);
}

void update_face_normals(TriMesh& mesh) {
  for (auto fh : mesh.mesh.faces()) {
    auto v = mesh.face_vertices(fh.idx());
    Vec3 n = OpenMesh::cross(mesh.point(v[1]) - mesh.point(v[0]), mesh.point(v[2]) - mesh.point(v[0]));
    double len = n.norm();
    mesh.mesh.set_normal(fh, (len > 0 && std::isfinite(len)) ? Vec3(n / len) : Vec3(0, 0, 0));
  }
}

TriMesh make_trimesh(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& faces) {
  TriMesh out;
  out.source_name = "make_trimesh";
  const long nv = long(points.size());
  for (std::size_t v = 0; v < points.size(); ++v)
    if (!std::isfinite(points[v][0]) || !std::isfinite(points[v][1]) || !std::isfinite(points[v][2]))
      throw InvalidInput("make_trimesh: vertex " + std::to_string(v) + " has a non-finite coordinate " +
                         fmt_vec(points[v]));
  out.mesh.reserve(points.size(), faces.size() * 3 / 2, faces.size());
  for (auto& p : points) out.mesh.add_vertex(p);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    auto& t = faces[f];
    for (int v : t)
      if (v < 0 || v >= nv)
        throw InvalidInput("make_trimesh: face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                           " but there are " + std::to_string(nv) + " vertices");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InvalidInput("make_trimesh: face " + std::to_string(f) + " (" + tri_vertices(t) + ") repeats a vertex");
    OMesh::FaceHandle fh =
        out.mesh.add_face(OMesh::VertexHandle(t[0]), OMesh::VertexHandle(t[1]), OMesh::VertexHandle(t[2]));
    if (!fh.is_valid())
      throw InvalidInput("make_trimesh: face " + std::to_string(f) + " (" + tri_vertices(t) +
                         ") makes the mesh non-manifold or flips orientation (OpenMesh rejected it)");
  }
  update_face_normals(out);
  return out;
}

}  // namespace patina
