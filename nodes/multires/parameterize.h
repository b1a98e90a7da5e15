#pragma once
//! Parameterization of the regions of P_S over their coarse polygons (report section 3.4,
//! "Resampling"; SGP 2004, "Parameterization of triangle meshes over quadrilateral domains").
//! Each region is a topological disk bounded by the chains of its coarse edges; it is mapped
//! onto the convex polygon of its coarse face (chart_polygon: corners on the unit circle, spaced by
//! the sides' arc lengths).
//! Boundary chains go to the polygon sides by arc length, so both regions sharing a chain map
//! it identically (the map is seamless); the interior by Floater's mean-value weights (or
//! clamped cotangent weights), solved with Eigen's SparseLU. A convex boundary with positive
//! weights makes the mean-value map bijective.
//! \pre the partition labels every face; each coarse face's region is a disk whose boundary is
//! the concatenation of its side chains. \throw InvalidInput naming the region otherwise.
#include <array>
#include <vector>

#include "nodes/geometry/domain.h"
#include "nodes/geometry/types.h"

namespace patina {

enum class ParamWeights { MeanValue, Harmonic };
//! the chart polygon: corners spaced by the sides' arc lengths, or the regular k-gon
enum class ChartPolygon { ArcLength, Regular, Ellipse, Angles };

struct ParameterizeParams {
  ParamWeights weights = ParamWeights::MeanValue;  // interior map; harmonic = cotangent clamped to >= 0
  ChartPolygon polygon = ChartPolygon::Angles;  // chart polygon of each coarse face
  //! stretch-minimizing reweighting rounds (Yoshizawa, Belyaev, Seidel 2004): each round divides
  //! the weight of edge i-j by the L2 stretch at j and solves again (weights stay positive, so
  //! the map stays bijective); the round of least L2 stretch is kept. 0 = the plain map.
  int stretch_iterations = 0;
};

//! A location on the input surface: p = b0 p[v0] + b1 p[v1] + b2 p[v2].
struct SurfacePoint {
  std::array<int, 3> v{-1, -1, -1};
  Vec3 b{0, 0, 0};
  int tri = -1;  //!< chart-local triangle (index into RegionChart::tris) when located in a chart, else -1
  Vec3 position(const TriMesh& mesh) const {
    return mesh.point(v[0]) * b[0] + mesh.point(v[1]) * b[1] + mesh.point(v[2]) * b[2];
  }
};

//! The map of one region onto its k-gon.
struct RegionChart {
  int coarse_face = -1;                 //!< coarse face of M_B
  int region = -1;                      //!< region of P_S
  int sides = 0;                        //!< k, the number of polygon sides
  std::vector<Vec2> corners;            //!< k chart polygon corners (chart_polygon)
  //! local id -> input vertex id; -1 for a chart vertex added on an input edge (see tris)
  std::vector<int> vertices;
  std::vector<Vec2> uv;                 //!< local id -> position in the k-gon
  std::vector<Vec3> pos;                //!< local id -> position on the input surface
  //! Chart triangles: local vertex ids, and faces[i] = the input face that triangle i lies in.
  //! Every input face of the region is one chart triangle (its corners in TriMesh face order),
  //! except where an interior edge joins two vertices of the same polygon side: such an edge
  //! would be squashed onto the side with the triangles between it and the side (Floater's
  //! embedding needs no such "dividing" edge), so it is split at its midpoint, a free chart
  //! vertex, and its two faces become four chart triangles.
  std::vector<int> faces;
  std::vector<std::array<int, 3>> tris;
  //! barycentric coordinates of tris[i]'s corners in the input face faces[i] (corner order of
  //! the TriMesh face); the unit vectors for an unsplit face
  std::vector<std::array<Vec3, 3>> face_bary;
  int split_edges = 0;                  //!< dividing edges split
  double stretch = 0;                   //!< L2 stretch (Sander et al. 2001) of the map, chart area normalized to the surface's
  //! the input surface point at barycentric coordinates `b` of chart triangle t
  SurfacePoint surface_point(const TriMesh& mesh, int t, const Vec3& b) const;
  //! per side i: input vertex ids from corner i to corner i+1, and their arc-length parameter
  //! in [0, 1] (first 0, last 1)
  std::vector<std::vector<int>> side_chain;
  std::vector<std::vector<double>> side_t;
};

//! corner i of the regular k-gon
Vec2 polygon_corner(int k, int i);

//! The chart polygon of coarse face cf: corner i on the unit circle at the angle 2 pi times
//! the arc length of sides 0..i-1 over the perimeter (side lengths from the chains'
//! chain_points, else the corner distance), each side's share clamped to [0.25/k, 0.4] so
//! the polygon stays convex and no side degenerates. Equal sides give the regular k-gon.
//! With ChartPolygon::Regular, the regular k-gon (polygon_corner). With ChartPolygon::Ellipse,
//! the same perimeter fractions on an ellipse of the region's shape instead of the circle: the
//! principal axes of the boundary chains projected onto the plane of their Newell normal,
//! aspect sqrt(l1 / l2) capped at 40, the first corner at its own ellipse angle (the circle
//! when the chains carry no points). With ChartPolygon::Angles (the default), a polygon with
//! the region's corner angles: each measured on the surface between the corner's two chains
//! (towards the chain points a quarter of each chain's length away, signed about the Newell
//! normal), scaled to sum to (k - 2) pi and clamped to [10, 135] degrees, the side lengths
//! closest (relative least squares) to the chains' arc lengths that close the polygon,
//! centred and scaled into the unit circle; the Ellipse polygon where that does not exist
//! (k > 8, a side shrinking below a fifth of its length, chains without points).
std::vector<Vec2> chart_polygon(const PolyMesh& coarse, int cf, ChartPolygon mode = ChartPolygon::Angles);

//! Oriented chain of side `side` of coarse face `cf` (corner i -> corner i+1).
//! \throw InvalidInput when the coarse edge does not match the face's corners.
std::vector<int> side_chain(const TriMesh& mesh, const Partition& partition, const PolyMesh& coarse, int cf,
                            int side);

RegionChart parameterize_region(const TriMesh& mesh, const Partition& partition, const PolyMesh& coarse,
                                int coarse_face, const ParameterizeParams& p = {});
//! all coarse faces (in parallel; results do not depend on the thread count)
std::vector<RegionChart> parameterize(const TriMesh& mesh, const Partition& partition, const PolyMesh& coarse,
                                      const ParameterizeParams& p = {});

//! Point location in a chart (uniform grid over the k-gon's bounding box).
class ChartLocator {
 public:
  explicit ChartLocator(const RegionChart& chart);
  //! the input surface point at chart position uv; outside the chart (rounding), the nearest
  //! triangle's clamped barycentric point
  SurfacePoint locate(const TriMesh& mesh, const Vec2& uv) const;
  //! same result as locate when uv lies inside chart triangle `hint` (checked first; a cheap
  //! path for small moves), else locate
  SurfacePoint locate_hinted(const TriMesh& mesh, const Vec2& uv, int hint) const;

 private:
  const RegionChart* chart_;
  int n_ = 1;
  Vec2 lo_{-1, -1};
  double cell_ = 1;
  std::vector<int> start_, items_;  // CSR: cell -> triangles
};

//! The point of a side chain at arc-length parameter t in [0, 1].
SurfacePoint chain_point(const RegionChart& chart, int side, double t);

}  // namespace patina
