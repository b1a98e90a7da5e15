#pragma once
//! Geometric measures used by the metrics node (report section 5, Table 1): triangle soups
//! and the orientation-independent quad split, bounding boxes, closedness, signed volume
//! (divergence theorem), and the M_H0 histograms (shape numbers H_S, valences H_V).
//! All results are deterministic whatever the thread count (sums in a fixed order).
//! \throw InvalidInput for out-of-range vertex ids.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nodes/geometry/types.h"

namespace patina {

//! #V points and #T triangles of point ids (orientation as given). Points need not all be
//! referenced; measures below only look at referenced ones.
struct TriangleSoup {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
};

//! The triangles of an OpenMesh mesh, vertex ids kept.
TriangleSoup soup_from_mesh(const OMesh& mesh);

//! Splits quad (q0 q1 q2 q3) into two triangles, keeping the orientation: along the diagonal
//! whose two triangles face the same way (positive dot product of their normals) when only one
//! does (a non-convex quad: the other diagonal runs outside it and one of its triangles is
//! flipped), else along the shorter diagonal. The choice depends only on the set of corners,
//! not on which corner the quad starts at nor on its orientation: each triangle normal is
//! evaluated from its smallest vertex id, lengths are compared exactly (the squared length is
//! evaluated with the diagonal's smaller vertex id first), and an exact tie picks the
//! diagonal containing the smallest vertex id.
std::array<std::array<int, 3>, 2> split_quad(const std::array<int, 4>& q,
                                              const std::vector<Vec3>& points);
//! Splits every quad of a quad mesh: by `split_quad`, except that a quad with an interior
//! corner of valence 2 is split through that corner (its two quads would otherwise both use the
//! diagonal joining its two neighbours, an edge with four triangles). Quad i gives triangles
//! 2i and 2i+1.
std::vector<std::array<int, 3>> split_quads(const std::vector<std::array<int, 4>>& quads,
                                            const std::vector<Vec3>& points);
//! Every quad split by `split_quads`: triangles 2i, 2i+1 come from quad i.
TriangleSoup soup_from_quads(const std::vector<Vec3>& points,
                             const std::vector<std::array<int, 4>>& quads);

struct BBox {
  Vec3 min{0, 0, 0}, max{0, 0, 0};
  bool empty = true;
  double diagonal() const;
};
//! bbox of the points referenced by triangles
BBox referenced_bbox(const TriangleSoup& soup);
//! Metro's normalizer: the union of both bboxes, grown by 2 % of its diagonal on every side
//! (each axis gets 2 * 0.02 * diag longer), then its diagonal.
double metro_diagonal(const TriangleSoup& a, const TriangleSoup& b);

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c);
double total_area(const TriangleSoup& soup);

//! Closed = every undirected edge is used by exactly two triangles, in opposite directions
//! (a consistently oriented 2-manifold without boundary). `reason` says why not.
struct ClosedCheck {
  bool closed = false;
  std::size_t boundary_edges = 0;     //!< used once
  std::size_t nonmanifold_edges = 0;  //!< used 3+ times
  std::size_t misoriented_edges = 0;  //!< used twice in the same direction
  std::size_t degenerate_triangles = 0;  //!< repeated vertex id
  std::string reason;                 //!< empty when closed
};
ClosedCheck check_closed(const TriangleSoup& soup);

//! (1/6) sum p0 . (p1 x p2), summed per fixed chunk of triangles then in chunk order.
//! Positive for an outward-oriented closed surface; meaningless if not closed.
double signed_volume(const TriangleSoup& soup);

//! The volume if the soup is closed, else nullopt and check.reason.
struct VolumeResult {
  std::optional<double> volume;
  ClosedCheck check;
};
VolumeResult closed_volume(const TriangleSoup& soup);

//! A histogram as the reports draw it: {"bins": [labels], "counts": [...]}.
struct Histogram {
  std::vector<std::string> bins;
  std::vector<long long> counts;
  nlohmann::json to_json() const;
};

//! H_S bin edges 1, 1.1, 1.25, 1.5, 2, 3: bins [1,1.1) [1.1,1.25) [1.25,1.5) [1.5,2) [2,3)
//! [3,inf]. Values below 1 (rounding; 1 is the minimum) go to the first bin, +inf and NaN
//! (degenerate quads) to the last.
const std::vector<double>& shape_bin_edges();
Histogram shape_number_histogram(const std::vector<double>& shape_numbers);
//! mean (finite values only), median, 90th percentile, max, count, non-finite count
nlohmann::json shape_number_stats(const std::vector<double>& shape_numbers);

//! H_V: valence = number of distinct neighbours along face edges. A vertex is on the
//! boundary if one of its edges is used by a single face. Vertices used by no face are
//! counted with valence 0 so that the counts always sum to #V.
struct ValenceHistogram {
  std::vector<int> valences;          //!< the bins, ascending, contiguous from min to max
  std::vector<long long> counts;      //!< all vertices
  std::vector<long long> interior;    //!< interior vertices
  std::vector<long long> boundary;    //!< boundary vertices
  //! {"bins": ["3","4",...], "counts": [...], "interior": [...], "boundary": [...]}
  nlohmann::json to_json() const;
};
//! per-vertex valence and boundary flag of a polygon mesh with #V = num_vertices
void polygon_valences(std::size_t num_vertices, const std::vector<std::array<int, 4>>& quads,
                      std::vector<int>& valence, std::vector<char>& on_boundary);
ValenceHistogram valence_histogram(std::size_t num_vertices,
                                   const std::vector<std::array<int, 4>>& quads);

}  // namespace patina
