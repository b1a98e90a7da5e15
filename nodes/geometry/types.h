#pragma once
//! The geometric value types carried on ports (docs/architecture.md, "Value types"). All are immutable once
//! on a port (`shared_ptr<const T>`); a node that changes one makes a new one.
//! Each registers its cache serialization in nodes/geometry/types.cpp and its exporters next to it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "framework/registry.h"
#include "framework/value.h"

namespace patina {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  using TexCoord2D = OpenMesh::Vec2d;
  using Color = OpenMesh::Vec3uc;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};
//! OpenMesh triangle mesh in double precision. Vertex i / face i of the file keep index i.
using OMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using Vec3 = OpenMesh::Vec3d;
using Vec2 = OpenMesh::Vec2d;

//! An RGB(A) image, row-major, top row first, channels interleaved, values in [0, 1].
struct Image : TypedValue<Image> {
  static constexpr const char* kTypeName = "Image";
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  //!< width * height * channels
  float at(int x, int y, int c) const { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  float& at(int x, int y, int c) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
};

//! The scanned surface. Face normals are kept up to date (unit length).
//! Optional attributes: per-vertex colors (RGB in [0,1]); per-corner UVs (3 per face, in face
//! order, `uv[3*f + k]` for the k-th vertex of face f as stored) with an optional texture.
struct TriMesh : TypedValue<TriMesh> {
  static constexpr const char* kTypeName = "TriMesh";
  OMesh mesh;
  std::vector<Vec3> vertex_colors;  //!< empty or #V
  std::vector<Vec2> corner_uvs;     //!< empty or 3 #F
  Image texture;                    //!< width 0 when none
  std::string texture_name;         //!< file name of the texture as the input named it
  std::string source_name;          //!< file name it was loaded from (for messages)

  std::size_t num_vertices() const { return mesh.n_vertices(); }
  std::size_t num_faces() const { return mesh.n_faces(); }
  //! the three vertex ids of face f, in stored order
  std::array<int, 3> face_vertices(int f) const;
  Vec3 point(int v) const { return mesh.point(OMesh::VertexHandle(v)); }
  Vec3 face_normal(int f) const { return mesh.normal(OMesh::FaceHandle(f)); }
  double face_area(int f) const;
  Vec3 face_centroid(int f) const;
  double bbox_diagonal() const;
  double mean_edge_length() const;
};

//! One 3-vector per face (#F), e.g. smoothed unit normals.
struct FaceField : TypedValue<FaceField> {
  static constexpr const char* kTypeName = "FaceField";
  std::vector<Vec3> values;
};

//! Per-face region labels in [0, num_regions) plus a region table.
struct Partition : TypedValue<Partition> {
  static constexpr const char* kTypeName = "Partition";
  std::vector<int> labels;  //!< #F
  int num_regions = 0;
  struct Region {
    Vec3 normal{0, 0, 0};  //!< height direction h (area-weighted mean normal), unit
    Vec3 center{0, 0, 0};  //!< area-weighted centroid
    double area = 0;
    int faces = 0;
    int parent = -1;       //!< region of the coarser partition it refines (-1 = none)
  };
  std::vector<Region> regions;  //!< num_regions
};

//! Generator seeds for a CVT: a face and a point (or normal) each, grouped by region.
struct Generators : TypedValue<Generators> {
  static constexpr const char* kTypeName = "Generators";
  struct Seed {
    int face = -1;     //!< face the seed lies on
    int region = -1;   //!< region of the partition it was sampled in
    Vec3 point{0, 0, 0};
  };
  std::vector<Seed> seeds;
};

//! Tagged input edges (vertex id pairs, a < b) forming feature curves. No region may cross
//! a constraint edge. Curves are the edges chained into polylines, for export and checks.
struct Constraints : TypedValue<Constraints> {
  static constexpr const char* kTypeName = "Constraints";
  enum class Tag : std::uint8_t { Feature = 0, Boundary = 1, User = 2 };
  struct Edge {
    int v0 = -1, v1 = -1;
    Tag tag = Tag::Feature;
  };
  std::vector<Edge> edges;  //!< sorted by (v0, v1), unique
  std::vector<std::vector<int>> curves;  //!< polylines of vertex ids
  //! positions of the curve vertices, parallel to `curves` (so exporters need no mesh)
  std::vector<std::vector<Vec3>> curve_points;
};

//! Registers the types above, their serialization and their exporters.
void register_types(Registry& registry);

//! Mesh IO used by load-mesh / save-mesh and by tests (OpenMesh; formats by extension).
//! \throw IoError / InvalidInput with the file and the first offending element.
struct LoadMeshOptions {
  bool repair = false;  //!< drop degenerate faces, fix orientation, split non-manifold vertices
  //! texture image for meshes with UVs but no usable mtllib/map_Kd (e.g. spot_triangulated.obj);
  //! a relative path is taken relative to the mesh file's folder; "" = the OBJ's map_Kd, if any
  std::string texture;
  //! drop vertices no face uses (renumbers vertices); default keeps ids as in the file
  bool remove_unreferenced = false;
};
TriMesh read_mesh(const std::string& path, const LoadMeshOptions& opts = {});
void write_mesh(const TriMesh& mesh, const std::string& path);
//! a PLY of the mesh with an int per-face property `region`
void write_partition_ply(const TriMesh& mesh, const Partition& p, const std::string& path);
//! recomputes unit face normals (zero for degenerate faces)
void update_face_normals(TriMesh& mesh);
//! builds a TriMesh from arrays (tests, fixtures). \throw InvalidInput on bad indices
TriMesh make_trimesh(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& faces);

}  // namespace patina
