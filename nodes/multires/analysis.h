#pragma once
//! Catmull-Clark multiresolution analysis and synthesis (report section 3.4, "Resampling and
//! multiresolution analysis"). A `CatmarkHierarchy` is the refinement topology of a control
//! mesh (OpenSubdiv Far TopologyRefiner, uniform, with infinitely sharp creases and
//! OpenSubdiv's edge-and-corner boundary rule); `analyze` turns finest-level points into
//! coarser levels plus detail vectors in local frames, `synthesize` rebuilds the finer levels.
//! OpenSubdiv stays behind this header (it is linked PRIVATE to patina_nodes).
//! \throw InvalidInput for bad topology or point counts.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/SparseCore>

#include "nodes/geometry/multires.h"

namespace patina {

//! A local frame: unit tangent u, unit tangent v, unit normal n (right-handed, orthonormal).
struct Frame {
  Vec3 u{1, 0, 0}, v{0, 1, 0}, n{0, 0, 1};
  Vec3 to_world(const Vec3& d) const { return u * d[0] + v * d[1] + n * d[2]; }
  Vec3 to_local(const Vec3& w) const { return Vec3(OpenMesh::dot(w, u), OpenMesh::dot(w, v), OpenMesh::dot(w, n)); }
};

//! What a level-(l+1) vertex was made from at level l.
enum class ParentKind : std::uint8_t { Face = 0, Edge = 1, Vertex = 2 };

class CatmarkHierarchy {
 public:
  //! `faces`: level-0 polygons (>= 3 vertices, consistently oriented); `creases`: level-0
  //! vertex pairs joined by an edge, made infinitely sharp; `num_levels` >= 1 (1 = level 0 only).
  CatmarkHierarchy(int num_vertices, const std::vector<std::vector<int>>& faces,
                   const std::vector<std::array<int, 2>>& creases, int num_levels);
  //! quad convenience constructor
  static CatmarkHierarchy from_quads(int num_vertices, const std::vector<std::array<int, 4>>& faces,
                                     const std::vector<std::array<int, 2>>& creases, int num_levels);
  ~CatmarkHierarchy();
  CatmarkHierarchy(CatmarkHierarchy&&) noexcept;
  CatmarkHierarchy& operator=(CatmarkHierarchy&&) noexcept;

  int num_levels() const;
  int num_vertices(int level) const;
  int num_faces(int level) const;
  //! polygons of a level (all quads for level >= 1)
  std::vector<std::vector<int>> faces(int level) const;
  //! quads of a level >= 1 (or of level 0 when it is all quads). \throw InvalidInput otherwise
  std::vector<std::array<int, 4>> quads(int level) const;
  //! sharp edges of a level (vertex pairs, a < b): the level-0 creases and their children
  std::vector<std::array<int, 2>> creases(int level) const;
  //! edges of a level (vertex pairs, in OpenSubdiv's edge order)
  std::vector<std::array<int, 2>> edges(int level) const;
  //! level-0 face each face of `level` descends from
  std::vector<int> face_ancestors(int level) const;
  //! for each vertex of level+1: what it was made from at `level` and that element's index
  std::vector<std::pair<ParentKind, int>> vertex_parents(int level) const;
  //! level+1 child vertex of each level vertex
  std::vector<int> vertex_children(int level) const;
  //! child faces of each face of `level` (in level+1)
  std::vector<std::vector<int>> face_children(int level) const;
  //! edges (as indices into edges(level)) of each face of level, side i = corner i -> i+1
  std::vector<std::vector<int>> face_edges(int level) const;

  //! S: Catmull-Clark refinement of level points (#V(level)) to level+1 points.
  std::vector<Vec3> subdivide(int level, const std::vector<Vec3>& points) const;
  //! the refinement matrix R (#V(level+1) x #V(level)): subdivide(level, P) = R P
  Eigen::SparseMatrix<double> refinement_matrix(int level) const;
  //! R in compressed rows: row r's columns cols[offs[r]..offs[r+1]) (sorted) and weights vals
  void refinement_rows(int level, std::vector<int>& offs, std::vector<int>& cols, std::vector<double>& vals) const;
  //! limit positions of the last level's control points (OpenSubdiv PrimvarRefiner::Limit)
  std::vector<Vec3> limit(const std::vector<Vec3>& finest) const;
  //! detail frames of the level+1 vertices, each computed only from the level points its
  //! refinement stencil uses (face: its corners; edge: its adjacent faces; vertex: its
  //! incident faces), so that edits stay inside the Catmull-Clark support.
  std::vector<Frame> frames(int level, const std::vector<Vec3>& points) const;
  //! the frame of one level+1 vertex `w` (the same computation as frames())
  Frame frame(int level, int w, const std::vector<Vec3>& points) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  explicit CatmarkHierarchy(std::unique_ptr<Impl> impl);
};

enum class AnalysisMethod {
  LeastSquares,  //!< P_(l-1) = argmin |S(P_(l-1)) - P_l|^2 (sparse normal equations)
  Restriction,   //!< P_(l-1) = the level-l children of the level-(l-1) vertices
};

//! Multiresolution analysis: from the finest points (#V(num_levels-1)) derive every coarser
//! level and the details, d_l = F_l^T (P_l - S(P_(l-1))). The stored levels are the
//! synthesized ones, so `synthesize` reproduces them up to rounding.
//! `level0_faces` / `creases` are copied into the result (they must be those of `h`).
MultiresSurface analyze(const CatmarkHierarchy& h, const std::vector<Vec3>& finest,
                        const std::vector<std::array<int, 4>>& level0_faces,
                        const std::vector<std::array<int, 2>>& creases,
                        AnalysisMethod method = AnalysisMethod::LeastSquares);

//! Rebuilds levels from_level+1 .. last from surface.levels[from_level] and the stored details
//! (in place). Faces of every level are filled in if missing.
void synthesize(const CatmarkHierarchy& h, MultiresSurface& surface, int from_level = 0);

//! The hierarchy of a surface (topology of levels[0], its creases, levels.size() levels).
CatmarkHierarchy hierarchy_of(const MultiresSurface& surface);

}  // namespace patina
