#pragma once
// The steps of resample (nodes/multires/resample.h) that live in their own files, and the
// small chart and quad helpers they share: the M_H0 layout's balancing (resample_layout.cpp),
// the relaxation and untangling of the finest vertices (resample_relax.cpp), the crease and
// chain snapping (resample_snap.cpp) and the diagonal choice (resample_diagonals.cpp).
// Internal to resample: included only by its files.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "nodes/multires/resample.h"

namespace patina::resample_detail {

using EdgeKey = std::pair<int, int>;
inline EdgeKey key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

inline double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }

// twice the signed chart area of quad p
inline double area2(const std::array<Vec2, 4>& p) {
  double a = 0;
  for (int j = 0; j < 4; ++j) a += cross2(p[j], p[(j + 1) % 4]);
  return a;
}

// quad p (a moved corner's quad) strictly convex in the chart and turning the way it did before
// the move (`area0`: twice its signed area then): every corner's turn above 1e-3 of |area0|
inline bool strictly_convex(const std::array<Vec2, 4>& p, double area0) {
  const double sign = area0 > 0 ? 1.0 : -1.0;
  for (int j = 0; j < 4; ++j)
    if (!(sign * cross2(p[(j + 1) % 4] - p[j], p[(j + 2) % 4] - p[(j + 1) % 4]) > 1e-3 * std::fabs(area0))) return false;
  return true;
}

// The unit input normal at a surface point: barycentric blend of the area-weighted vertex
// normals of the input (untangle's and snap_to_creases' fold measure).
struct InputNormals {
  std::vector<Vec3> vn;
  explicit InputNormals(const TriMesh& mesh) : vn(mesh.num_vertices(), Vec3(0, 0, 0)) {
    for (int f = 0; f < int(mesh.num_faces()); ++f) {
      const auto fv = mesh.face_vertices(f);
      const Vec3 n = OpenMesh::cross(mesh.point(fv[1]) - mesh.point(fv[0]), mesh.point(fv[2]) - mesh.point(fv[0]));
      for (int v : fv) vn[v] += n;
    }
  }
  Vec3 operator()(const SurfacePoint& sp) const {
    Vec3 n(0, 0, 0);
    for (int j = 0; j < 3; ++j)
      if (sp.v[j] >= 0 && sp.b[j] != 0) {
        const double l = vn[sp.v[j]].norm();
        if (l > 0) n += vn[sp.v[j]] * (sp.b[j] / l);
      }
    const double l = n.norm();
    return l > 0 ? Vec3(n / l) : n;
  }
};

// Quads around each finest vertex: inc[start[v] .. start[v + 1]) lists 4 f + j for every quad
// f whose corner j is v.
struct VertexQuads {
  std::vector<int> start, inc;
  VertexQuads(int nv, const std::vector<std::array<int, 4>>& faces) : start(nv + 1, 0), inc(4 * faces.size()) {
    for (const auto& f : faces)
      for (int v : f) ++start[v + 1];
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int f = 0; f < int(faces.size()); ++f)
      for (int j = 0; j < 4; ++j) inc[fill[faces[f][j]]++] = 4 * f + j;
  }
  //! centroid of v's edge neighbours in 3D (each counted once per incident quad)
  Vec3 neighbour_centroid(int v, const std::vector<std::array<int, 4>>& faces, const std::vector<Vec3>& pos) const {
    Vec3 cen(0, 0, 0);
    for (int i = start[v]; i < start[v + 1]; ++i) {
      const int f = inc[i] / 4, j = inc[i] % 4;
      cen += pos[faces[f][(j + 1) % 4]] + pos[faces[f][(j + 3) % 4]];
    }
    return cen / double(2 * (start[v + 1] - start[v]));
  }
};

// The chart step for a 3D move d of a vertex lying in chart triangle `tri`: d's part in the
// plane of that (input) triangle, mapped through the triangle's chart image (one linear step).
// False for a degenerate triangle.
inline bool chart_step(const RegionChart& ch, int tri, const Vec3& d, Vec2& du) {
  const auto& t = ch.tris[tri];
  const Vec3 p0 = ch.pos[t[0]];
  const Vec3 e1 = ch.pos[t[1]] - p0, e2 = ch.pos[t[2]] - p0;
  const double a11 = OpenMesh::dot(e1, e1), a12 = OpenMesh::dot(e1, e2), a22 = OpenMesh::dot(e2, e2);
  const double det = a11 * a22 - a12 * a12;
  if (!(det > 1e-12 * a11 * a22)) return false;
  const double b1 = OpenMesh::dot(e1, d), b2 = OpenMesh::dot(e2, d);
  const double al = (b1 * a22 - b2 * a12) / det, be = (a11 * b2 - a12 * b1) / det;
  du = (ch.uv[t[1]] - ch.uv[t[0]]) * al + (ch.uv[t[2]] - ch.uv[t[0]]) * be;
  return true;
}

// strictly inside the chart polygon (by 1e-9)
inline bool inside_chart(const RegionChart& ch, const Vec2& u) {
  const int k = ch.sides;
  for (int i = 0; i < k; ++i)
    if (cross2(ch.corners[(i + 1) % k] - ch.corners[i], u - ch.corners[i]) <= 1e-9) return false;
  return true;
}

// true when chart segment a-b lies on one side of the chart polygon (by 1e-9)
inline bool on_one_side(const RegionChart& ch, const Vec2& a, const Vec2& b) {
  for (int i = 0; i < ch.sides; ++i) {
    const Vec2 c = ch.corners[i], d = ch.corners[(i + 1) % ch.sides];
    const Vec2 cd = d - c;
    const double l = cd.norm();
    if (!(l > 0)) continue;
    if (std::abs(cross2(cd, a - c)) <= 1e-9 * l && std::abs(cross2(cd, b - c)) <= 1e-9 * l) return true;
  }
  return false;
}

// Untangling of folded finest quads (docs/resample.md, "Where the finest vertices go"). A finest
// quad is folded when one of the two triangles it is split into (split_quad, as the finest
// TriMesh splits it) faces away from the input there: cosine with the input normal (area-weighted
// vertex normals blended at the corners' surface points) below kFoldCos. Each free vertex of a
// folded quad (strictly inside its chart) moves towards the centroid of its edge neighbours in
// 3D: the step is mapped to the chart through the input triangle the vertex lies in (as in
// relax_in_charts) and the vertex is located back on the input, so it stays on the surface. A
// move is kept only if it lowers the fold energy sum(max(0, kFoldCos - score)^2) of the quads
// around the vertex, does not raise the largest deviation of those quads' triangles from the
// surface (3D distance between a triangle's centroid / edge midpoints and the surface point at
// the same chart position), and keeps the vertex within reach_factor x its shortest incident
// edge of where it was placed (`untangle_reach`, 0 = no bound); else the step is halved up to 6
// times or dropped. Without the last two checks the moves raised the Hausdorff max (bunny,
// fandisk with 20 degree features). Chart borders never move, and a chart's quads read only its own free
// vertices and fixed border vertices, so charts run in parallel and the result does not depend
// on the thread count.
constexpr double kFoldCos = 0.0;

// Worst cosine between quad q's two triangles (as split_quad splits it) and the input normal at
// their corners (nrm: the unit input normal at each finest vertex); below kFoldCos the quad is
// folded. Shared by untangle and the crease snapping.
inline double fold_score(const std::array<int, 4>& q, const std::vector<Vec3>& pos, const std::vector<Vec3>& nrm) {
  double m = 1e300;
  for (const auto& t : split_quad(q, pos)) {
    const Vec3 n = OpenMesh::cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]);
    const Vec3 r = nrm[t[0]] + nrm[t[1]] + nrm[t[2]];
    const double l = n.norm() * r.norm();
    m = std::min(m, l > 0 ? OpenMesh::dot(n, r) / l : 0.0);
  }
  return m;
}

// Balancing of the M_H0 layout (docs/resample.md, "Balancing the M_H0 layout"): the M_H0
// vertices strictly inside a chart (quadrangulate's face points) move in the chart so that the
// M_H0 quads around them get more even areas on the surface. Each Gauss-Seidel sweep moves a
// vertex by `step` towards the centroid of its quads' chart centroids weighted by A^2 / a
// (A: the quad's area on the surface, from a 3 x 3 sample of its bilinear chart map located
// on the input; a: its chart area), whose fixed point in 1D is equal areas A. A move that would
// make one of its quads non-convex in the chart or leave the polygon is halved up to 4 times
// or dropped, so the bilinear finest grid stays a bijection. Charts run in parallel in a fixed
// vertex order: the result does not depend on the thread count.
void balance_layout(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                    const std::vector<std::unique_ptr<ChartLocator>>& locators, const QuadMesh& quads, int sweeps,
                    double step, std::vector<std::array<Vec2, 4>>& cuv);

// Relaxation of the finest vertices inside their charts (docs/resample.md, "Relaxation"):
// Gauss-Seidel sweeps, chart by chart (charts share only fixed border vertices, so charts run
// in parallel and the result does not depend on the thread count). Each free vertex moves in
// its chart by the tangential part of (centroid of its edge neighbours - its position), mapped
// to the chart through the input triangle it lies in, and is placed back on the input there.
// A move leaving the polygon or making an incident quad's corner worse than before and
// non-convex is halved (up to 4 times) or dropped, so the layout never folds.
void relax_in_charts(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                     const std::vector<std::unique_ptr<ChartLocator>>& locators,
                     const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                     const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<int>& vchart,
                     const std::vector<char>& on_border, const VertexQuads& vq, int iterations, std::vector<Vec2>& vuv,
                     std::vector<SurfacePoint>& where, std::vector<Vec3>& pos);

// Untangling of folded finest quads (see kFoldCos above). Returns the number of moved vertices.
int untangle_in_charts(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                       const std::vector<std::unique_ptr<ChartLocator>>& locators,
                       const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                       const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                       const VertexQuads& vq, const InputNormals& normal_at, int sweeps, double reach_factor,
                       std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos);

// Input creases below the feature angle are followed by no chain, and a finest edge crossing
// one cuts the bend off: up to a quarter of the edge times the sine of the bend. Where a finest
// edge crosses (in its chart) an interior input edge bent by at least `min_deg`, the endpoint
// nearer the crossing (else the other one) moves onto it, if it is free (strictly inside its
// chart), no other crossing took it, its quads stay strictly convex in the chart, their
// triangles get no farther from the input (surface_deviation: true distances, so sliding along
// the surface does not count) and none of them turns to face
// away from the input (cosine with the input normal below kFoldCos, unless it did already and
// gets no worse). The finest level then has a vertex on the crease at each crossing, and its
// edges between them follow the crease. Most bent edges first, each chart in a fixed order,
// charts in parallel over disjoint vertices: the result does not depend on the thread count.
// Returns the number of moved vertices.
int snap_to_creases(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                    const std::vector<std::unique_ptr<ChartLocator>>& locators,
                    const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                    const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                    const VertexQuads& vq, const InputNormals& normal_at, const ClosestPointIndex& cpi, double min_deg,
                    std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos);

// Chain vertices: an input vertex inside a coarse edge chain where the input is bent (an edge
// bent by at least `min_deg` ends there) is a point the finest level's chain polyline cuts
// off unless a finest vertex sits on it. The nearest finest vertex on the chain (one on a chain
// edge ending there) moves onto it, on both sides of the chain at once, if the quads around it
// stay strictly convex in their charts and get no farther from the input. Serial, most bent
// first. Returns the number of moved vertices.
int snap_chain_vertices(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                        const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                        std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                        const VertexQuads& vq, const ClosestPointIndex& cpi, double min_deg,
                        std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos);

}  // namespace patina::resample_detail
