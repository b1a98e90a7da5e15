#pragma once
//! Variational shape editing of a multiresolution surface (report section 3.2, Figure 1: "a
//! free-form variational editing tool"; the method of Kobbelt et al., "Interactive
//! multi-resolution modeling on arbitrary meshes", SIGGRAPH 1998, on the Catmull-Clark
//! hierarchy). On one control level, handles (control points) get prescribed displacements; the
//! other points of the region of interest (ROI) take the displacements that minimise the
//! thin-plate energy sum_i |(L d)_i|^2, L the umbrella Laplacian of the control net; points
//! outside the ROI stay fixed, which holds the ROI border to first order (the energy's stencil
//! reaches two rings outside the free points). The finer levels are then rebuilt inside the
//! Catmull-Clark support of the ROI only, from the stored details in their local frames.
//!
//! `VariationalRegion` factorises the ROI's system once (Eigen SimplicialLDLT); each solve is a
//! back-substitution. `SupportSynthesis` holds the refinement stencils and topology of every
//! level and re-synthesises the support of a set of control points; everything outside it is
//! left untouched (bit for bit).
//! \throw InvalidInput for bad ids, a handle on a fixed vertex, an ROI with nothing holding it.
#include <array>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "nodes/geometry/multires.h"
#include "nodes/multires/analysis.h"

namespace patina {

//! What a drag does to the handles, about the handles' centroid c and with their average unit
//! normal n: p' = c + scale * R(axis, angle) (p - c) + translate + normal_offset * n.
struct EditTransform {
  Vec3 translate{0, 0, 0};  // world units
  double normal_offset = 0;  // world units along the handles' average normal
  Vec3 rotate_axis{0, 0, 1};  // rotation axis (normalised here), needed when rotate_deg != 0
  double rotate_deg = 0;      // degrees, right-handed about rotate_axis
  double scale = 1;           // uniform scale factor, > 0
};

//! The ROI of a variational edit on one control level.
struct RoiSpec {
  int rings = 3;               //!< ROI = the handles and every point within `rings` edges of them
  std::vector<int> vertices;   //!< explicit ROI (replaces `rings` when not empty); must hold the handles
  std::vector<int> fixed;      //!< points that never move (taken out of the ROI); a handle here is refused
};

//! area-weighted unit vertex normals of a quad level (zero where the faces cancel)
std::vector<Vec3> level_vertex_normals(const MultiresSurface::Level& level);

//! Displacement of each handle under `t` (handles in the order given). `points`/`faces`: the
//! control level. \throw InvalidInput for a zero rotation axis with a rotation, scale <= 0.
std::vector<Vec3> handle_displacements(const MultiresSurface::Level& level, const std::vector<int>& handles,
                                       const EditTransform& t);

class VariationalRegion {
 public:
  //! `level`: the control level's points and quads (`level_index` only for messages).
  VariationalRegion(const MultiresSurface::Level& level, int level_index, std::vector<int> handles, const RoiSpec& roi);
  const std::vector<int>& handles() const { return handles_; }
  //! the ROI: handles and free points, sorted
  const std::vector<int>& roi() const { return roi_; }
  int num_free() const { return int(free_.size()); }
  //! displacement of every ROI point (in roi() order) for these handle displacements
  std::vector<Vec3> solve(const std::vector<Vec3>& handle_displacements) const;

 private:
  std::vector<int> handles_, roi_, free_;
  bool anchored_ = true;  // some point outside the ROI is fixed
  Eigen::SparseMatrix<double> coupling_;  // (L_F^T L_H): free x handles
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;  // of L_F^T L_F
};

class SupportSynthesis {
 public:
  explicit SupportSynthesis(const MultiresSurface& s);
  const CatmarkHierarchy& hierarchy() const { return h_; }
  //! per level, the vertices whose position depends on the given points of `level` (their
  //! Catmull-Clark support): out[level] = the points (sorted), out[l] for l > level the
  //! vertices of level l whose refinement stencil or detail frame reads a changed vertex
  //! of level l - 1; out[l] for l < level empty
  std::vector<std::vector<int>> support(int level, const std::vector<int>& points) const;
  //! Sets s.levels[level].points[verts[i]] = positions[i], re-expresses their details (level >= 1)
  //! against the unchanged coarser level, and rebuilds the finer levels' points in `support`
  //! (from support(level, verts)). Points outside the support are not touched.
  void apply(MultiresSurface& s, int level, const std::vector<int>& verts, const std::vector<Vec3>& positions,
             const std::vector<std::vector<int>>& support) const;

 private:
  struct LevelTopology {
    std::vector<int> offs, cols;  // refinement rows of level l+1 (compressed rows)
    std::vector<double> vals;
    std::vector<std::vector<int>> faces, face_edges, vertex_faces;
    std::vector<int> face_child, edge_child, vertex_child;
  };
  CatmarkHierarchy h_;
  std::vector<LevelTopology> topo_;  // per level l < L-1
  Vec3 refine(int l, int w, const std::vector<Vec3>& p) const;
};

//! The variational edit of `start` on `level` by `t` into `out` (a copy of `start`, or a surface
//! that differs from it only inside `support`): handle displacements from `start`, the thin-plate
//! solve, the ROI's new points and the re-synthesis of `support` (= syn.support(level, region.roi())).
void apply_variational(const SupportSynthesis& syn, const VariationalRegion& region,
                       const std::vector<std::vector<int>>& support, const MultiresSurface& start, int level,
                       const EditTransform& t, MultiresSurface& out);

}  // namespace patina
