#pragma once
//! Shared helpers for face partitions (segmentation, extract, atlas): per-face geometry,
//! face adjacency that knows constraint edges, connected components within labels, merging
//! of tiny components, region tables, and the MacQueen online k-means of Algorithm 1
//! (report, sections 3-4). All results are independent of the thread count.
//! \pre a triangle mesh (OpenMesh). Functions taking Constraints throw InvalidInput when a
//! constraint edge is not an edge of the mesh.
#include <cstdint>
#include <vector>

#include "nodes/geometry/types.h"

namespace patina {

//! The interior point of a boundary chain (chain[1 .. n-2]) farthest from both of its ends,
//! i.e. maximizing the smaller of its distances to chain.front() and chain.back() (the first
//! such point on ties); -1 when the chain has no interior point. This is where extract inserts
//! a coarse corner on a chain that closes on itself or doubles another (docs/domain.md,
//! inserted corners, rules 2 and 3), and so where cleanup expects it when it judges a region
//! enclosed by constraints on the polygon extract will build.
int farthest_from_ends(const std::vector<Vec3>& chain);

//! Per-face area, barycenter and unit geometric normal (#F each).
struct FaceGeometry {
  std::vector<double> area;
  std::vector<Vec3> centroid;
  std::vector<Vec3> normal;  //!< zero for degenerate faces
  std::size_t size() const { return area.size(); }
};
FaceGeometry face_geometry(const OMesh& mesh);

//! Edge adjacency of faces. For face f and its k-th halfedge (k = 0, 1, 2 in OpenMesh
//! face-halfedge order), `nbr[3f+k]` is the face across that edge (-1 on the mesh boundary)
//! and `cut[3f+k]` is 1 when the edge is a constraint edge (a clip boundary).
struct FaceAdjacency {
  int num_faces = 0;
  std::vector<int> nbr;            //!< 3 #F
  std::vector<std::uint8_t> cut;   //!< 3 #F
  std::vector<double> length;      //!< 3 #F, edge lengths
  std::vector<int> from, to;       //!< 3 #F, vertex ids of the halfedge
  //! the face across edge k of f if a region may grow over it, else -1
  int pass(int f, int k) const { return cut[3 * f + k] ? -1 : nbr[3 * f + k]; }
};
//! `constraints` may be null. \throw InvalidInput naming the first constraint edge that is
//! not a mesh edge.
FaceAdjacency face_adjacency(const OMesh& mesh, const Constraints* constraints);

//! Edge-connected components of each label class, not crossing constraint edges.
//! Components are numbered in order of their lowest face index. Returns their number.
int connected_components(const FaceAdjacency& adj, const std::vector<int>& labels,
                         std::vector<int>& components);

//! A component can still hold both sides of a constraint edge when the constraint curve
//! ends inside it (the faces connect around the curve's end). Splits such components in two
//! by growing both sides of the offending edge at once (BFS, never over constraints), until
//! no label holds both sides of a constraint edge. Returns the new number of labels.
int split_constraint_crossings(const FaceAdjacency& adj, std::vector<int>& labels, int num_labels);

//! Merges every component with fewer than `min_faces` faces into the neighbour sharing the
//! longest (non-constraint) boundary with it, smallest first; components enclosed by
//! constraint edges only are kept. Labels are then renumbered by lowest face index.
//! Returns the new number of labels. `labels` must be connected components already.
//! With `group_of_label` (size num_labels), a neighbour of the same group is preferred
//! (spatial-cvt keeps P_S inside its P_N region where it can).
//! With `mergeable` (size num_labels), only labels flagged 1 are merged away.
int merge_small_components(const FaceAdjacency& adj, std::vector<int>& labels, int num_labels,
                           int min_faces, const std::vector<int>& group_of_label = {},
                           const std::vector<char>& mergeable = {});

//! Faces of each label as CSR: faces of label l are faces[offsets[l] .. offsets[l+1]),
//! in increasing index order.
struct LabelFaces {
  std::vector<int> offsets, faces;
  int count(int l) const { return offsets[l + 1] - offsets[l]; }
  const int* begin(int l) const { return faces.data() + offsets[l]; }
  const int* end(int l) const { return faces.data() + offsets[l + 1]; }
};
LabelFaces label_faces(const std::vector<int>& labels, int num_labels);

//! Area-weighted region table (normal h = normalized sum of area * face normal, center =
//! area-weighted barycenter). `parents` may be empty (parent = -1).
std::vector<Partition::Region> region_table(const FaceGeometry& geo, const std::vector<int>& labels,
                                            int num_labels, const std::vector<int>& parents = {});

//! Builds a Partition from raw labels: connected components (constraints respected), merge
//! of components below `min_faces`, the region table. `parent_of_face` (may be empty) gives
//! each face's coarser region; a region's parent is that of its lowest face.
Partition make_partition(const FaceAdjacency& adj, const FaceGeometry& geo,
                         const std::vector<int>& raw_labels, int min_faces,
                         const std::vector<int>& parent_of_face = {});

//! MacQueen online k-means (Algorithm 1). Each face f is a point `pts[f]` with weight `w[f]`
//! and may only join the generators of its group: `gen_begin[group[f]] .. gen_begin[group[f]+1]`
//! (group empty = one group holding all generators). `centers` holds the initial generators
//! and returns the final centroids. Faces are first assigned to the nearest initial
//! generator; then, in face index order, each face moves to its nearest centroid and both
//! centroids are updated incrementally; sweeps repeat until no face moves or `max_sweeps`.
struct KMeansStats {
  int sweeps = 0;
  bool converged = false;
  long long moves = 0;
};
KMeansStats online_kmeans(const std::vector<Vec3>& pts, const std::vector<double>& w,
                          const std::vector<int>& group, const std::vector<int>& gen_begin,
                          std::vector<Vec3>& centers, std::vector<int>& labels, int max_sweeps);

//! Renumbers labels to 0..n-1 by lowest face index, dropping unused ones. Returns n.
int compact_labels(std::vector<int>& labels);

}  // namespace patina
