#pragma once
//! Two-sided Hausdorff distance between triangle soups in the style of Metro (Cignoni,
//! Rocchini, Scopigno 1998), as used by the report's Table 1 (HD column).
//!
//! Samples on a soup S (per direction, budget N = `samples`):
//!   1. every referenced vertex (V samples);
//!   2. edges: with R = N - V and density rho = R / area(S), Metro's linear density
//!      sqrt(rho) along the unique undirected edges, capped at R / 2 samples, placed evenly
//!      along the concatenation of all edges (no randomness);
//!   3. faces: the rest, area-uniform and stratified: sample j picks the face containing
//!      area coordinate (j + u_j) area(S) / N_F, then a uniform point in it (u_j and the
//!      barycentric numbers from std::mt19937_64 seeded per fixed chunk of samples).
//! Each sample's distance to the other soup is exact (double precision point-triangle,
//! Ericson's algorithm) found through Embree's rtcPointQuery over conservative float bounds.
//! max uses all samples; mean and RMS use the area-uniform face samples only (they estimate
//! the surface integrals; vertex and edge samples would bias them); when there are no face
//! samples they fall back to all samples. The sample set depends only on (soup, N, seed),
//! never on the thread count, and sums run in sample order, so results are bit-identical
//! with any number of threads.
//! \throw InvalidInput for empty soups or bad vertex ids.
#include <cstdint>
#include <memory>
#include <vector>

#include "nodes/metrics/mesh_measures.h"

namespace patina {

//! closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5);
//! degenerate triangles fall back to the closest point on their three edges
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

struct SampleSet {
  std::vector<Vec3> points;        //!< vertex samples, then edge samples, then face samples
  std::size_t vertex_samples = 0;  //!< points[0, vertex_samples) are the referenced vertices
  std::size_t edge_samples = 0;
  std::size_t face_samples = 0;
  std::vector<int> vertex_ids;  //!< #vertex_samples: which soup point each vertex sample is
  //! per sample, the soup points it lies between (vertex: itself; edge: its two ends; face:
  //! the triangle's three), -1 when unused; filled only when asked for (metro_samples)
  std::vector<std::array<int, 3>> sources;
};
//! `stream` separates the two directions' random streams (0 forward, 1 backward).
SampleSet metro_samples(const TriangleSoup& soup, std::size_t samples, std::uint64_t seed,
                        std::uint64_t stream = 0, bool with_sources = false);

//! Exact closest-point distances to a triangle soup (Embree BVH over float bounds rounded
//! outward; exact double-precision distance in the callback).
class ClosestPointIndex {
 public:
  //! keeps a pointer to `soup`, which must outlive the index
  explicit ClosestPointIndex(const TriangleSoup& soup);
  explicit ClosestPointIndex(TriangleSoup&&) = delete;  // a temporary would dangle
  ~ClosestPointIndex();
  ClosestPointIndex(const ClosestPointIndex&) = delete;
  ClosestPointIndex& operator=(const ClosestPointIndex&) = delete;
  //! distance from p to the soup; `triangle` receives the closest triangle
  double distance(const Vec3& p, int* triangle = nullptr) const;
  //! same, starting from the upper bound given by triangle `hint` (ignored if < 0); the
  //! result does not depend on the hint
  double distance_hinted(const Vec3& p, int hint, int* triangle = nullptr) const;
  //! distances of many points (TBB parallel over the calling arena); `triangles`, when
  //! given, receives each point's closest triangle
  std::vector<double> distances(const std::vector<Vec3>& points, std::vector<int>* triangles = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct HausdorffParams {
  long long samples = 500000;  // samples per direction (vertices + edges + faces), >= 1
  std::uint64_t seed = 1;      // random stream of the face samples
  int threads = 0;             // 0 = all cores; does not change results
  bool certified = true;       // also prove an upper bound (certified_hausdorff)
  double tolerance = 0.01;     // certified: stop when upper - lower <= tolerance x lower ...
  double tolerance_diag = 1e-6;  // ... or <= tolerance_diag x the input's bbox diagonal
  int max_depth = 16;          // certified: 1-to-4 splits of a triangle at most (then the bound is looser)
  //! certified: bracket each direction within the tolerance of its own value (else only the
  //! two-sided value is: the smaller direction is proven to be below the larger, no more)
  bool per_direction = true;
};

//! A certified bound of one direction sup_{p in S} d(p, O) (S = source soup, O = other soup).
struct DirectedBound {
  double lower = 0;   //!< an exact distance d(p, O) at a point p of S (as exact as a sample's)
  double upper = 0;   //!< proven: sup_{p in S} d(p, O) <= upper (rounded up)
  Vec3 lower_at{0, 0, 0};   //!< the point p of `lower`
  int lower_triangle = -1;  //!< a triangle of S containing lower_at
  int lower_closest = -1;   //!< the triangle of O closest to lower_at
  int upper_triangle = -1;  //!< the triangle of S whose bound is `upper` (-1: upper == lower)
  bool converged = true;    //!< false if max_depth stopped a refinement (upper is still a bound)
  std::size_t triangles = 0;   //!< triangles of S
  std::size_t splits = 0;      //!< 1-to-4 splits of (sub)triangles
  std::size_t cuts = 0;        //!< plane cuts of pieces (see certified_hausdorff)
  std::size_t queries = 0;     //!< exact closest-point queries beyond the samples
  std::size_t rounds = 0;      //!< refinement rounds
};

struct DistanceStats {
  double max = 0, mean = 0, rms = 0;  //!< absolute, in the meshes' units
  std::size_t samples = 0, vertex_samples = 0, edge_samples = 0, face_samples = 0;
  Vec3 max_at{0, 0, 0};  //!< the sample where max is reached (first one in sample order)
};

struct HausdorffResult {
  DistanceStats forward;   //!< samples on A, distances to B
  DistanceStats backward;  //!< samples on B, distances to A
  double max = 0;          //!< max(forward.max, backward.max): the sampled Hausdorff distance
  bool certified = false;  //!< the bounds below were computed (HausdorffParams::certified)
  DirectedBound forward_bound, backward_bound;  //!< certified, A -> B and B -> A
  double max_lower = 0, max_upper = 0;  //!< two-sided: max of the directions' lower / upper
  double mean = 0, rms = 0;  //!< over both directions' mean/RMS samples pooled
  double diag_a = 0;       //!< bbox diagonal of A (the input)
  double diag_metro = 0;   //!< Metro's normalizer, see metro_diagonal
  //! #points of B, the two-sided error around each point of B: the largest distance of any
  //! sample (of either direction) lying on a triangle, edge or vertex of B at that point; for
  //! samples on A, the B triangle closest to them. Its maximum is `max` exactly.
  std::vector<double> b_vertex_error;
};

//! Certified bounds of the two directed distances (branch and bound over the triangles of
//! each source soup against the other soup's Embree index; docs/metrics.md, "Certified
//! bounds"). `lower_*` give each direction's starting lower bound: the exact distance of every
//! referenced vertex of the soup (indexed by point id, with its closest triangle of the other
//! soup) and, optionally, a larger distance found at a sample (`seed_lower`, `seed_at`).
//! Deterministic whatever the thread count. Called by hausdorff() (which reuses the sampled
//! vertex distances).
struct CertifiedInput {
  const TriangleSoup* soup = nullptr;        //!< the source S
  const ClosestPointIndex* other = nullptr;  //!< index of the other soup O
  const TriangleSoup* other_soup = nullptr;  //!< O itself (the soup `other` was built on)
  std::vector<double> vertex_distance;       //!< #points of S (unreferenced: any value)
  std::vector<int> vertex_closest;           //!< #points of S: closest triangle of O
  double seed_lower = 0;
  Vec3 seed_at{0, 0, 0};
  int seed_closest = -1;
};
void certified_hausdorff(const CertifiedInput& forward, const CertifiedInput& backward, double diag,
                         const HausdorffParams& p, DirectedBound& fwd, DirectedBound& bwd);

//! A is the input (the scan), B the output surface.
HausdorffResult hausdorff(const TriangleSoup& a, const TriangleSoup& b,
                          const HausdorffParams& p = {});

}  // namespace patina
