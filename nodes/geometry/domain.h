#pragma once
//! The base-domain types of the shape path (report section 3.4): the coarse polygon mesh
//! M_B extracted from the partition P_S, and the all-quad mesh M_H0 after quadrangulation
//! and one Catmull-Clark step. Resampling needs, for each coarse edge, its chain of input
//! vertices, and for each M_H0 quad, where it sits in its coarse face.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nodes/geometry/types.h"

namespace patina {

//! M_B. Coarse vertices are input vertices; coarse edges are chains of input edges along
//! region boundaries; coarse faces are regions of P_S, oriented like the input.
struct PolyMesh : TypedValue<PolyMesh> {
  static constexpr const char* kTypeName = "PolyMesh";
  std::vector<Vec3> points;             //!< #CV coarse vertex positions
  std::vector<int> point_input_vertex;  //!< #CV input vertex id of each corner
  std::vector<std::vector<int>> faces;  //!< #CF coarse vertex loops, input orientation
  std::vector<int> face_region;         //!< #CF region of P_S for each coarse face
  struct Edge {
    int v0 = -1, v1 = -1;    //!< coarse vertex ids
    std::vector<int> chain;  //!< input vertex ids from corner v0 to corner v1, inclusive
    bool sharp = false;      //!< lies on a constraint curve (becomes a crease)
    bool boundary = false;   //!< lies on the input's open boundary
    std::vector<Vec3> chain_points;  //!< positions of `chain` (so exports need no input mesh)
    std::array<int, 2> faces{-1, -1};  //!< coarse faces on its left (v0 -> v1) / right; -1 = none
  };
  std::vector<Edge> edges;                   //!< #CE
  std::vector<std::vector<int>> face_edges;  //!< #CF: edge of side i (faces[f][i] -> faces[f][i+1])
  //! #CF: per side, true when side i runs v0 -> v1 of its edge (false: v1 -> v0). Coarse edges
  //! never join a vertex to itself and no two join the same pair, so this is also derivable.
  std::vector<std::vector<std::uint8_t>> face_edge_forward;
  int input_vertices = 0;       //!< #V of the input mesh (for checks)
  int euler_characteristic = 0; //!< V - E + F of M_B (equal to the input's)
  int boundary_loops = 0;       //!< open boundary loops of M_B (equal to the input's)
};

//! Where an M_H0 vertex sits on M_B, for resampling (docs/domain.md). A Corner is coarse
//! vertex `id`; an Edge vertex lies on coarse edge `id` at parameter weight[0] in [0, 1] from
//! its v0 to its v1 (0.5 after one Catmull-Clark step); a Face vertex lies inside coarse face
//! `id` at sum_k weight[k] * u(corner[k]) (the weights sum to 1), u being any parameterization
//! of that face over a polygon and corner[k] local corner indices into PolyMesh::faces[id]
//! (-1 = unused slot). Up to kLocationCorners slots: a vertex made from a fan centre or a ring
//! vertex (docs/domain.md, "Fans", "Rings") uses the centre's four corners and up to four more.
constexpr int kLocationCorners = 8;
struct QuadVertexLocation {
  enum class Kind : std::uint8_t { Corner = 0, Edge = 1, Face = 2 };
  Kind kind = Kind::Corner;
  int id = -1;
  std::array<int, kLocationCorners> corner{-1, -1, -1, -1, -1, -1, -1, -1};
  std::array<double, kLocationCorners> weight{0, 0, 0, 0, 0, 0, 0, 0};
  //! adds weight w to local corner c (merging with its slot if it has one)
  void add(int c, double w);
};

//! M_H0: all quads. `face_coarse` says which coarse face of M_B each quad lies in.
struct QuadMesh : TypedValue<QuadMesh> {
  static constexpr const char* kTypeName = "QuadMesh";
  std::vector<Vec3> points;                 //!< #V
  std::vector<std::array<int, 4>> faces;    //!< #F, counter-clockwise seen from outside
  std::vector<int> face_coarse;             //!< #F coarse face of M_B
  std::vector<double> shape_numbers;        //!< #F, 1 = square (docs/architecture.md, "The method")
  std::vector<int> valences;                //!< #V number of incident edges
  //! #V 1 on the open boundary: a regular vertex has valence 4 inside, 3 (two quads) there
  std::vector<std::uint8_t> on_boundary;
  std::vector<std::array<int, 2>> creases;  //!< sharp edges (vertex id pairs, a < b)
  std::vector<QuadVertexLocation> vertex_location;  //!< #V where each vertex sits on M_B
  //! The quadrangulation of M_B before the Catmull-Clark step (M_Q: quads and triangles over
  //! the coarse vertices and the new vertices); its vertex i < #V(M_B) is coarse vertex i, the
  //! vertices after those are the fan centres and ring vertices (corner -1 in split_face_corners).
  std::vector<std::vector<int>> split_faces;
  std::vector<int> split_face_coarse;  //!< coarse face of each split face
  //! #split faces: local corner indices (into PolyMesh::faces[coarse]) of each split face
  std::vector<std::vector<int>> split_face_corners;
};

// Serialization and exporters (nodes/geometry/domain_types.cpp). The binary form is versioned by the
// registered ValueType; read reproduces the value exactly. \throw IoError on truncated data.
void write_polymesh(const PolyMesh& m, BinaryWriter& w);
std::shared_ptr<PolyMesh> read_polymesh(BinaryReader& r);
void write_quadmesh(const QuadMesh& m, BinaryWriter& w);
std::shared_ptr<QuadMesh> read_quadmesh(BinaryReader& r);
//! OBJ: object `coarse_faces` (polygons over the coarse vertices) then object `chains` (each
//! coarse edge's input vertex chain as an `l` polyline, group `sharp`/`boundary`/`inner`).
void export_polymesh_obj(const PolyMesh& m, const std::string& path);
//! only the chains, as OBJ polylines (vertices = chain points)
void export_chains_obj(const PolyMesh& m, const std::string& path);
//! ASCII PLY polygons with face properties `region` and `sides`
void export_polymesh_ply(const PolyMesh& m, const std::string& path);
//! OBJ quads (with `# shape` comments per quad group-free)
void export_quadmesh_obj(const QuadMesh& m, const std::string& path);
//! ASCII PLY quads with face properties `coarse_face`, `shape_number`, vertex `valence`, `kind`
void export_quadmesh_ply(const QuadMesh& m, const std::string& path);
//! Registers PolyMesh / QuadMesh (serialization + .obj/.ply exporters). Called by
//! register_domain_nodes.
void register_domain_types(Registry& registry);

}  // namespace patina
