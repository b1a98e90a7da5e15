#include "nodes/multires/resample.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <Eigen/SparseCholesky>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"
#include "framework/node.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/metrics/mesh_measures.h"

namespace patina {

namespace {

using EdgeKey = std::pair<int, int>;
EdgeKey key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }


double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }

// twice the signed chart area of quad p
double area2(const std::array<Vec2, 4>& p) {
  double a = 0;
  for (int j = 0; j < 4; ++j) a += cross2(p[j], p[(j + 1) % 4]);
  return a;
}

// quad p (a moved corner's quad) strictly convex in the chart and turning the way it did before
// the move (`area0`: twice its signed area then): every corner's turn above 1e-3 of |area0|
bool strictly_convex(const std::array<Vec2, 4>& p, double area0) {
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
bool chart_step(const RegionChart& ch, int tri, const Vec3& d, Vec2& du) {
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
bool inside_chart(const RegionChart& ch, const Vec2& u) {
  const int k = ch.sides;
  for (int i = 0; i < k; ++i)
    if (cross2(ch.corners[(i + 1) % k] - ch.corners[i], u - ch.corners[i]) <= 1e-9) return false;
  return true;
}

// true when chart segment a-b lies on one side of the chart polygon (by 1e-9)
bool on_one_side(const RegionChart& ch, const Vec2& a, const Vec2& b) {
  for (int i = 0; i < ch.sides; ++i) {
    const Vec2 c = ch.corners[i], d = ch.corners[(i + 1) % ch.sides];
    const Vec2 cd = d - c;
    const double l = cd.norm();
    if (!(l > 0)) continue;
    if (std::abs(cross2(cd, a - c)) <= 1e-9 * l && std::abs(cross2(cd, b - c)) <= 1e-9 * l) return true;
  }
  return false;
}

// The point of chart segment a-b halfway along its image on the input surface, by arc length
// of the image sampled at `steps` + 1 points (docs/resample.md, "Surface midpoints").
Vec2 surface_midpoint(const TriMesh& mesh, const ChartLocator& loc, const Vec2& a, const Vec2& b, int steps) {
  std::vector<double> len(steps + 1, 0.0);
  Vec3 prev = loc.locate(mesh, a).position(mesh);
  int hint = -1;
  for (int i = 1; i <= steps; ++i) {
    const Vec2 u = a + (b - a) * (double(i) / steps);
    const SurfacePoint sp = hint >= 0 ? loc.locate_hinted(mesh, u, hint) : loc.locate(mesh, u);
    hint = sp.tri;
    const Vec3 q = sp.position(mesh);
    len[i] = len[i - 1] + (q - prev).norm();
    prev = q;
  }
  const double half = 0.5 * len[steps];
  if (!(half > 0)) return (a + b) * 0.5;
  int i = 1;
  while (i < steps && len[i] < half) ++i;
  const double seg = len[i] - len[i - 1];
  const double t = (double(i - 1) + (seg > 0 ? (half - len[i - 1]) / seg : 0.5)) / steps;
  return a + (b - a) * t;
}

// where chart segments a-c and b-d cross; false when they do not (strictly inside both)
bool segments_cross(const Vec2& a, const Vec2& c, const Vec2& b, const Vec2& d, Vec2& x) {
  const Vec2 r = c - a, s = d - b;
  const double den = cross2(r, s);
  if (!(std::abs(den) > 0)) return false;
  const double t = cross2(b - a, s) / den, w = cross2(b - a, r) / den;
  if (!(t > 0 && t < 1 && w > 0 && w < 1)) return false;
  x = a + r * t;
  return true;
}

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
                     std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const int nv = int(vuv.size()), nf = int(faces.size());
  const auto& start = vq.start;
  const auto& inc = vq.inc;
  auto corner = [&](int f, int j) {
    const int w = faces[f][j];
    return on_border[w] ? corner_uv[f][j] : vuv[w];
  };
  // orientation of each chart's layout (+1: quads counter-clockwise in the chart)
  std::vector<double> area(charts.size(), 0.0);
  for (int f = 0; f < nf; ++f) {
    const Vec2 c0 = corner(f, 0), c1 = corner(f, 1), c2 = corner(f, 2), c3 = corner(f, 3);
    area[face_chart[f]] += cross2(c2 - c0, c3 - c1);
  }
  std::vector<std::vector<int>> free_of(charts.size());
  for (int v = 0; v < nv; ++v)
    if (!on_border[v] && where[v].tri >= 0) free_of[vchart[v]].push_back(v);
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    if (free_of[c].empty()) return;
    const RegionChart& ch = charts[c];
    const double sigma = area[c] >= 0 ? 1.0 : -1.0;
    auto score = [&](int f) {  // smallest corner cross product of quad f in the chart
      std::array<Vec2, 4> q{corner(f, 0), corner(f, 1), corner(f, 2), corner(f, 3)};
      double m = 1e300;
      for (int j = 0; j < 4; ++j) m = std::min(m, sigma * cross2(q[(j + 1) % 4] - q[j], q[(j + 3) % 4] - q[j]));
      return m;
    };
    std::vector<double> before;
    for (int it = 0; it < iterations; ++it)
      for (int v : free_of[c]) {
        const int tri = where[v].tri;
        Vec2 du;
        if (!chart_step(ch, tri, vq.neighbour_centroid(v, faces, pos) - pos[v], du)) continue;
        const Vec2 old = vuv[v];
        before.clear();
        for (int i = start[v]; i < start[v + 1]; ++i) before.push_back(score(inc[i] / 4));
        for (int s = 0; s < 4; ++s, du *= 0.5) {
          const Vec2 nu = old + du;
          if (!inside_chart(ch, nu)) continue;
          vuv[v] = nu;
          bool ok = true;
          for (int i = start[v]; i < start[v + 1] && ok; ++i) {
            const double sc = score(inc[i] / 4);
            ok = sc > 0 || sc >= before[i - start[v]];
          }
          if (ok) {
            where[v] = locators[c]->locate_hinted(mesh, nu, tri);
            pos[v] = where[v].position(mesh);
            break;
          }
          vuv[v] = old;
        }
      }
  });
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
                    double step, std::vector<std::array<Vec2, 4>>& cuv) {
  const int nq = int(quads.faces.size()), nv = int(quads.points.size());
  std::vector<std::vector<std::pair<int, int>>> inc(nv);
  for (int f = 0; f < nq; ++f)
    for (int j = 0; j < 4; ++j) inc[quads.faces[f][j]].push_back({f, j});
  std::vector<std::vector<int>> free_of(charts.size());
  for (int v = 0; v < nv; ++v) {
    if (inc[v].empty()) continue;
    const int c = quads.face_coarse[inc[v][0].first];
    bool ok = c >= 0 && c < int(charts.size());
    for (const auto& [f, j] : inc[v]) ok = ok && quads.face_coarse[f] == c;
    if (ok && inside_chart(charts[c], cuv[inc[v][0].first][inc[v][0].second])) free_of[c].push_back(v);
  }
  std::vector<double> sigma(nq);
  for (int f = 0; f < nq; ++f) sigma[f] = cross2(cuv[f][2] - cuv[f][0], cuv[f][3] - cuv[f][1]) >= 0 ? 1.0 : -1.0;
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    if (free_of[c].empty()) return;
    const RegionChart& ch = charts[c];
    const ChartLocator& loc = *locators[c];
    auto convex = [&](int f) {
      const auto& q = cuv[f];
      for (int j = 0; j < 4; ++j)
        if (!(sigma[f] * cross2(q[(j + 1) % 4] - q[j], q[(j + 3) % 4] - q[j]) > 0)) return false;
      return true;
    };
    auto surface_area = [&](int f) {
      const auto& q = cuv[f];
      Vec3 x[3][3];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double s = 0.5 * a, t = 0.5 * b;
          const Vec2 u = q[0] * ((1 - s) * (1 - t)) + q[1] * (s * (1 - t)) + q[2] * (s * t) + q[3] * ((1 - s) * t);
          x[a][b] = loc.locate(mesh, u).position(mesh);
        }
      double A = 0;
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          A += 0.5 * OpenMesh::cross(x[a + 1][b + 1] - x[a][b], x[a][b + 1] - x[a + 1][b]).norm();
      return A;
    };
    for (int it = 0; it < sweeps; ++it)
      for (int v : free_of[c]) {
        Vec2 target(0, 0);
        double wsum = 0;
        const Vec2 old = cuv[inc[v][0].first][inc[v][0].second];
        for (const auto& [f, j] : inc[v]) {
          const auto& q = cuv[f];
          const double a = 0.5 * std::abs(cross2(q[2] - q[0], q[3] - q[1]));
          if (!(a > 0)) continue;
          const double A = surface_area(f);
          const double w = A * A / a;
          target += (q[0] + q[1] + q[2] + q[3]) * (0.25 * w);
          wsum += w;
        }
        if (!(wsum > 0)) continue;
        Vec2 du = (target / wsum - old) * step;
        for (int s = 0; s < 5; ++s, du *= 0.5) {
          const Vec2 nu = old + du;
          if (!inside_chart(ch, nu)) continue;
          for (const auto& [f, j] : inc[v]) cuv[f][j] = nu;
          bool ok = true;
          for (const auto& [f, j] : inc[v]) ok = ok && convex(f);
          if (ok) break;
          for (const auto& [f, j] : inc[v]) cuv[f][j] = old;
        }
      }
  });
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
double fold_score(const std::array<int, 4>& q, const std::vector<Vec3>& pos, const std::vector<Vec3>& nrm) {
  double m = 1e300;
  for (const auto& t : split_quad(q, pos)) {
    const Vec3 n = OpenMesh::cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]);
    const Vec3 r = nrm[t[0]] + nrm[t[1]] + nrm[t[2]];
    const double l = n.norm() * r.norm();
    m = std::min(m, l > 0 ? OpenMesh::dot(n, r) / l : 0.0);
  }
  return m;
}

// Chart positions of quad f's corners: a chart-border vertex's from the quad's own corner (it
// has one per chart), a free vertex's from vuv.
std::array<Vec2, 4> quad_chart_uv(const std::array<int, 4>& q, const std::array<Vec2, 4>& corner,
                                  const std::vector<char>& on_border, const std::vector<Vec2>& vuv) {
  std::array<Vec2, 4> u;
  for (int j = 0; j < 4; ++j) u[j] = on_border[q[j]] ? corner[j] : vuv[q[j]];
  return u;
}

// How far quad q's triangles leave the surface: the largest distance of a triangle's centroid or
// edge midpoint to the surface point at the same chart position (quv: q's corners in the chart
// of `loc`). `hint` carries the chart triangle of the last located sample between calls
// (locate_hinted returns what locate would). Untangle's measure.
double chart_deviation(const TriMesh& mesh, const std::array<int, 4>& q, const std::array<Vec2, 4>& quv,
                       const std::vector<Vec3>& pos, const ChartLocator& loc, int& hint) {
  static constexpr double w[4][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}};
  double m = 0;
  for (const auto& t : split_quad(q, pos)) {
    Vec2 u[3] = {Vec2(0, 0), Vec2(0, 0), Vec2(0, 0)};  // every triangle corner is a corner of q
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        if (q[j] == t[i]) u[i] = quv[j];
    for (const auto& s : w) {
      const Vec2 uu = u[0] * s[0] + u[1] * s[1] + u[2] * s[2];
      const Vec3 c = pos[t[0]] * s[0] + pos[t[1]] * s[1] + pos[t[2]] * s[2];
      const SurfacePoint sp = loc.locate_hinted(mesh, uu, hint);
      hint = sp.tri;
      m = std::max(m, (sp.position(mesh) - c).norm());
    }
  }
  return m;
}
// How far quad q's triangles leave the input: the largest distance to the input surface
// (exact closest-point distances) of their centroids and the midpoints of the quad's sides and
// diagonal; stops at the first one above `bound`. `hint`: an input triangle near the quad (-1:
// none); the result does not depend on it. The crease snapping's measure.
double surface_deviation(const std::array<int, 4>& q, const std::vector<Vec3>& pos, const ClosestPointIndex& cpi,
                         int hint, double bound) {
  const auto tris = split_quad(q, pos);
  // the centroids of both triangles, the midpoints of the quad's sides and of its diagonal
  std::array<Vec3, 7> at;
  for (int t = 0; t < 2; ++t) at[t] = (pos[tris[t][0]] + pos[tris[t][1]] + pos[tris[t][2]]) / 3.0;
  for (int j = 0; j < 4; ++j) at[2 + j] = (pos[q[j]] + pos[q[(j + 1) % 4]]) * 0.5;
  const auto& t1 = tris[1];
  const int d = tris[0][std::find(t1.begin(), t1.end(), tris[0][0]) != t1.end() ? 0 : 1];  // shares the diagonal with
  at[6] = (pos[d] + pos[tris[0][2]]) * 0.5;                                                   // tris[0][2]
  double m = 0;
  for (const Vec3& x : at) {
    int closest = -1;
    m = std::max(m, cpi.distance_hinted(x, hint, &closest));
    if (m > bound) break;
    hint = closest;
  }
  return m;
}

int untangle_in_charts(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                       const std::vector<std::unique_ptr<ChartLocator>>& locators,
                       const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                       const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                       const VertexQuads& vq, const InputNormals& normal_at, int sweeps, double reach_factor,
                       std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const int nv = int(vuv.size()), nf = int(faces.size());
  std::vector<Vec3> nrm(nv);
  for (int v = 0; v < nv; ++v) nrm[v] = normal_at(where[v]);
  const auto& start = vq.start;
  const auto& inc = vq.inc;
  std::vector<std::vector<int>> quads_of(charts.size());
  for (int f = 0; f < nf; ++f) quads_of[face_chart[f]].push_back(f);
  auto score = [&](int f) { return fold_score(faces[f], pos, nrm); };
  // each vertex stays within reach_factor x its shortest incident edge of its first position
  std::vector<Vec3> pos0 = pos;
  std::vector<double> reach(nv, 1e300);
  for (const auto& q : faces)
    for (int j = 0; j < 4; ++j) {
      const double l = (pos[q[j]] - pos[q[(j + 1) % 4]]).norm();
      if (reach_factor > 0)
        reach[q[j]] = std::min(reach[q[j]], reach_factor * l),
        reach[q[(j + 1) % 4]] = std::min(reach[q[(j + 1) % 4]], reach_factor * l);
    }
  auto deviation = [&](int f, const ChartLocator& loc) {
    int hint = -1;
    return chart_deviation(mesh, faces[f], quad_chart_uv(faces[f], corner_uv[f], on_border, vuv), pos, loc, hint);
  };
  auto energy = [&](int f) {  // how far quad f is from fold-free
    const double s = kFoldCos - score(f);
    return s > 0 ? s * s : 0.0;
  };
  std::vector<int> moved(charts.size(), 0);
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    const RegionChart& ch = charts[c];
    std::vector<int> todo, check = quads_of[c];  // sweep 0 checks every quad, later sweeps those around the last todo
    for (int it = 0; it < sweeps; ++it) {
      todo.clear();
      for (int f : check)
        if (score(f) < kFoldCos)
          for (int v : faces[f])
            if (!on_border[v] && where[v].tri >= 0) todo.push_back(v);
      if (todo.empty()) break;
      std::sort(todo.begin(), todo.end());
      todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
      int moves = 0;
      for (int v : todo) {
        double worst = 0, dev = 0;
        for (int i = start[v]; i < start[v + 1]; ++i) {
          worst += energy(inc[i] / 4);
          dev = std::max(dev, deviation(inc[i] / 4, *locators[c]));
        }
        const int tri = where[v].tri;
        // chart step towards the centroid of the edge neighbours
        Vec2 du;
        if (!chart_step(ch, tri, vq.neighbour_centroid(v, faces, pos) - pos[v], du)) continue;
        const Vec2 old_uv = vuv[v];
        const SurfacePoint old_where = where[v];
        const Vec3 old_pos = pos[v], old_n = nrm[v];
        for (int s = 0; s < 7; ++s, du *= 0.5) {
          const Vec2 nu = old_uv + du;
          if (!inside_chart(ch, nu)) continue;
          const SurfacePoint sp = locators[c]->locate_hinted(mesh, nu, tri);
          if (sp.tri < 0) continue;
          const Vec3 np = sp.position(mesh);
          if ((np - pos0[v]).sqrnorm() > reach[v] * reach[v]) continue;
          vuv[v] = nu, where[v] = sp, pos[v] = np, nrm[v] = normal_at(sp);
          double now = 0, ndev = 0;
          for (int i = start[v]; i < start[v + 1]; ++i) now += energy(inc[i] / 4);
          if (now < worst)
            for (int i = start[v]; i < start[v + 1]; ++i) ndev = std::max(ndev, deviation(inc[i] / 4, *locators[c]));
          if (now < worst && ndev <= dev) {
            ++moves;
            break;
          }
          vuv[v] = old_uv, where[v] = old_where, pos[v] = old_pos, nrm[v] = old_n;
        }
      }
      moved[c] += moves;
      if (moves == 0) break;
      check.clear();
      for (int v : todo)
        for (int i = start[v]; i < start[v + 1]; ++i) check.push_back(inc[i] / 4);
      std::sort(check.begin(), check.end());
      check.erase(std::unique(check.begin(), check.end()), check.end());
    }
  });
  int total = 0;
  for (int m : moved) total += m;
  return total;
}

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
                    std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const int nv = int(vuv.size());
  const double min_cos = std::cos(min_deg * M_PI / 180.0);
  auto uv_at = [&](int f, int j, int moved, const Vec2& to) {
    const int v = faces[f][j];
    return v == moved ? to : on_border[v] ? corner_uv[f][j] : vuv[v];
  };
  auto convex_after = [&](int v, const Vec2& to) {
    for (int k = vq.start[v]; k < vq.start[v + 1]; ++k) {
      const int f = vq.inc[k] / 4;
      std::array<Vec2, 4> before, after;
      for (int j = 0; j < 4; ++j) before[j] = uv_at(f, j, -1, to), after[j] = uv_at(f, j, v, to);
      if (!strictly_convex(after, area2(before))) return false;
    }
    return true;
  };
  std::vector<Vec3> fn(mesh.num_faces());
  for (int f = 0; f < int(mesh.num_faces()); ++f) {
    const auto fv = mesh.face_vertices(f);
    const Vec3 n = OpenMesh::cross(mesh.point(fv[1]) - mesh.point(fv[0]), mesh.point(fv[2]) - mesh.point(fv[0]));
    fn[f] = n.norm() > 0 ? Vec3(n.normalized()) : n;
  }
  std::vector<std::vector<int>> quads_of(charts.size());
  for (int f = 0; f < int(faces.size()); ++f) quads_of[face_chart[f]].push_back(f);
  std::vector<Vec3> nrm(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 4096), [&](const auto& r) {
    for (int v = r.begin(); v < r.end(); ++v) nrm[v] = normal_at(where[v]);
  });
  std::vector<char> taken(nv, 0);  // each vertex belongs to one chart: disjoint writes
  // worst fold score / largest deviation over the quads of v
  auto quads_fold = [&](int v) {
    double m = 1;
    for (int k = vq.start[v]; k < vq.start[v + 1]; ++k) m = std::min(m, fold_score(faces[vq.inc[k] / 4], pos, nrm));
    return m;
  };
  // each quad's surface deviation, computed when first needed and kept while its corners stay
  // (a free vertex's quads all lie in its chart: disjoint writes)
  std::vector<double> qdev(faces.size(), -1.0);
  auto quads_deviation = [&](int v, const RegionChart& ch, bool cached, double* out, double bound) {
    double m = 0;
    const int hint = where[v].tri >= 0 ? ch.faces[where[v].tri] : -1;
    for (int k = vq.start[v], i = 0; k < vq.start[v + 1] && m <= bound; ++k, ++i) {
      const int f = vq.inc[k] / 4;
      const double d = cached && qdev[f] >= 0 ? qdev[f] : surface_deviation(faces[f], pos, cpi, hint, bound);
      if (cached) qdev[f] = d;
      if (out) out[i] = d;
      m = std::max(m, d);
    }
    return m;
  };
  std::vector<int> moved(charts.size(), 0);
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    const RegionChart& ch = charts[c];
    std::vector<double> after;
    // the chart's bent interior edges, most bent first
    std::vector<std::pair<EdgeKey, int>> half;  // chart edge, triangle
    half.reserve(3 * ch.tris.size());
    for (int t = 0; t < int(ch.tris.size()); ++t)
      for (int j = 0; j < 3; ++j) half.emplace_back(key(ch.tris[t][j], ch.tris[t][(j + 1) % 3]), t);
    std::sort(half.begin(), half.end());
    std::vector<std::pair<double, EdgeKey>> bent;
    for (std::size_t i = 0; i + 1 < half.size(); ++i) {
      if (half[i].first != half[i + 1].first) continue;
      const int f0 = ch.faces[half[i].second], f1 = ch.faces[half[i + 1].second];
      ++i;
      if (f0 == f1) continue;
      const double cs = OpenMesh::dot(fn[f0], fn[f1]);
      if (cs <= min_cos) bent.emplace_back(cs, half[i].first);
    }
    if (bent.empty()) return;
    std::sort(bent.begin(), bent.end());
    // the chart's finest edges, once each, and a grid over their chart boxes
    std::vector<std::array<int, 3>> fe;  // quad, corner j, corner j + 1
    {
      // in order of first appearance over the chart's quads (face order, corner order)
      std::vector<std::pair<EdgeKey, int>> all;
      all.reserve(4 * quads_of[c].size());
      for (int f : quads_of[c])
        for (int j = 0; j < 4; ++j) all.emplace_back(key(faces[f][j], faces[f][(j + 1) % 4]), int(all.size()));
      std::sort(all.begin(), all.end());
      std::vector<int> first;
      for (std::size_t i = 0; i < all.size(); ++i)
        if (i == 0 || all[i].first != all[i - 1].first) first.push_back(all[i].second);
      std::sort(first.begin(), first.end());
      for (int o : first) {
        const int f = quads_of[c][o / 4], j = o % 4;
        fe.push_back({f, j, (j + 1) % 4});
      }
    }
    Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& q : ch.uv) lo.minimize(q), hi.maximize(q);
    const int g = std::clamp(int(std::sqrt(double(fe.size()) / 4.0)) + 1, 1, 1024);
    const double cell = std::max(std::max(hi[0] - lo[0], hi[1] - lo[1]) / g, 1e-12) * (1 + 1e-9);
    auto cell_range = [&](Vec2 a, Vec2 b, int& x0, int& x1, int& y0, int& y1) {
      Vec2 mn = a, mx = a;
      mn.minimize(b), mx.maximize(b);
      x0 = std::clamp(int((mn[0] - lo[0]) / cell), 0, g - 1), x1 = std::clamp(int((mx[0] - lo[0]) / cell), 0, g - 1);
      y0 = std::clamp(int((mn[1] - lo[1]) / cell), 0, g - 1), y1 = std::clamp(int((mx[1] - lo[1]) / cell), 0, g - 1);
    };
    std::vector<std::vector<int>> grid(std::size_t(g) * g);
    for (int i = 0; i < int(fe.size()); ++i) {
      int x0, x1, y0, y1;
      cell_range(uv_at(fe[i][0], fe[i][1], -1, Vec2()), uv_at(fe[i][0], fe[i][2], -1, Vec2()), x0, x1, y0, y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) grid[std::size_t(y) * g + x].push_back(i);
    }
    std::vector<int> cand;
    for (const auto& [cs, e] : bent) {
      const Vec2 a = ch.uv[e.first], b = ch.uv[e.second];
      int x0, x1, y0, y1;
      cell_range(a, b, x0, x1, y0, y1);
      cand.clear();
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          for (int i : grid[std::size_t(y) * g + x]) cand.push_back(i);
      std::sort(cand.begin(), cand.end());
      cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
      for (int i : cand) {
        const int f = fe[i][0];
        const Vec2 p = uv_at(f, fe[i][1], -1, Vec2()), q = uv_at(f, fe[i][2], -1, Vec2());
        // proper crossing of the segments p-q and a-b
        const double d = cross2(q - p, b - a);
        if (!(std::fabs(d) > 0)) continue;
        const double s = cross2(a - p, b - a) / d, t = cross2(a - p, q - p) / d;
        if (!(s > 0.02 && s < 0.98 && t > 0 && t < 1)) continue;
        const Vec2 x = p + (q - p) * s;
        const int near = s < 0.5 ? faces[f][fe[i][1]] : faces[f][fe[i][2]];
        const int far = s < 0.5 ? faces[f][fe[i][2]] : faces[f][fe[i][1]];
        for (int v : {near, far}) {
          if (on_border[v] || where[v].tri < 0 || taken[v]) continue;
          if (!convex_after(v, x)) continue;
          // a vertex with a quad facing away from the input stays; else no quad may face away
          // after the move, nor get farther from the surface (the cheap check first: the
          // deviation makes 7 closest-point queries per quad)
          const double fold_before = quads_fold(v);
          const Vec2 u0 = vuv[v];
          const SurfacePoint w0 = where[v];
          const Vec3 p0 = pos[v], n0 = nrm[v];
          const SurfacePoint w1 = locators[c]->locate_hinted(mesh, x, where[v].tri);
          const Vec3 p1 = w1.position(mesh), n1 = normal_at(w1);
          auto set = [&](const Vec2& u, const SurfacePoint& w, const Vec3& p, const Vec3& n) {
            vuv[v] = u, where[v] = w, pos[v] = p, nrm[v] = n;
          };
          set(x, w1, p1, n1);
          if (fold_before < kFoldCos || quads_fold(v) < kFoldCos) {
            set(u0, w0, p0, n0);
            continue;
          }
          set(u0, w0, p0, n0);
          const double before = quads_deviation(v, ch, true, nullptr, 1e300);
          set(x, w1, p1, n1);
          after.resize(vq.start[v + 1] - vq.start[v]);
          if (quads_deviation(v, ch, false, after.data(), before) > before) {
            set(u0, w0, p0, n0);
            continue;
          }
          for (int k = vq.start[v], i = 0; k < vq.start[v + 1]; ++k, ++i) qdev[vq.inc[k] / 4] = after[i];
          taken[v] = 1;
          ++moved[c];
          break;
        }
      }
    }
  });
  int total = 0;
  for (int m : moved) total += m;
  return total;
}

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
                        std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const double min_cos = std::cos(min_deg * M_PI / 180.0);
  const int nin = int(mesh.num_vertices());
  std::vector<double> bend(nin, 0.0);  // per input vertex: the largest 1 - cos of its edges' bends
  for (auto e : mesh.mesh.edges()) {
    if (mesh.mesh.is_boundary(e)) continue;
    const auto h = mesh.mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.mesh.face_handle(h), f1 = mesh.mesh.face_handle(mesh.mesh.opposite_halfedge_handle(h));
    const double cs = OpenMesh::dot(mesh.mesh.normal(f0), mesh.mesh.normal(f1));
    if (cs > min_cos) continue;
    for (auto v : {mesh.mesh.from_vertex_handle(h), mesh.mesh.to_vertex_handle(h)})
      bend[v.idx()] = std::max(bend[v.idx()], 1 - cs);
  }
  // per chart, where each interior chain vertex sits in the chart
  std::vector<std::map<int, Vec2>> chain_uv(charts.size());
  std::vector<std::pair<double, int>> targets;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const RegionChart& ch = charts[c];
    for (int i = 0; i < int(ch.side_chain.size()); ++i) {
      const auto& chain = ch.side_chain[i];
      const Vec2 a = ch.corners[i], b = ch.corners[(i + 1) % ch.corners.size()];
      for (std::size_t j = 1; j + 1 < chain.size(); ++j) {
        // a vertex on two sides of one chart (a region along both sides of a chain) has two
        // chart positions there: it is left alone (NaN)
        const auto [it, fresh] = chain_uv[c].emplace(chain[j], a + (b - a) * ch.side_t[i][j]);
        if (!fresh) it->second = Vec2(std::nan(""), std::nan(""));
        if (bend[chain[j]] > 0) targets.emplace_back(-bend[chain[j]], chain[j]);
      }
    }
  }
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  // finest chain vertices by the chain vertices their chain edge ends at
  std::vector<std::vector<int>> on_chain_edge(nin);
  for (int v = 0; v < int(where.size()); ++v) {
    if (!on_border[v] || where[v].tri >= 0) continue;
    const auto& sp = where[v];
    if (sp.b[0] > 0 && sp.b[1] > 0) on_chain_edge[sp.v[0]].push_back(v), on_chain_edge[sp.v[1]].push_back(v);
  }
  std::vector<char> taken(where.size(), 0);
  auto uv_of = [&](int f, int j) {
    const int v = faces[f][j];
    return on_border[v] ? corner_uv[f][j] : vuv[v];
  };
  int count = 0;
  for (const auto& [negb, k] : targets) {
    std::vector<std::pair<double, int>> cand;
    for (int v : on_chain_edge[k]) cand.emplace_back((pos[v] - mesh.point(k)).norm(), v);
    std::sort(cand.begin(), cand.end());
    for (std::size_t n = 0; n < cand.size() && n < 2; ++n) {
      const int v = cand[n].second;
      if (taken[v]) continue;
      // the new chart position of v in each of its quads' charts
      bool ok = true;
      std::vector<std::pair<int, Vec2>> new_uv;  // (quad * 4 + corner, uv)
      for (int q = vq.start[v]; q < vq.start[v + 1] && ok; ++q) {
        const int f = vq.inc[q] / 4;
        const auto u = chain_uv[face_chart[f]].find(k);
        ok = u != chain_uv[face_chart[f]].end() && std::isfinite(u->second[0]);
        if (ok) new_uv.emplace_back(vq.inc[q], u->second);
      }
      if (!ok || new_uv.empty()) continue;
      // strictly convex quads in their charts after the move
      for (const auto& [fj, u] : new_uv) {
        std::array<Vec2, 4> before, after;
        for (int j = 0; j < 4; ++j) before[j] = uv_of(fj / 4, j), after[j] = j == fj % 4 ? u : before[j];
        if (!(ok = strictly_convex(after, area2(before)))) break;
      }
      if (!ok) continue;
      // no quad farther from the input
      double before = 0, after = 0;
      for (int q = vq.start[v]; q < vq.start[v + 1]; ++q)
        before = std::max(before, surface_deviation(faces[vq.inc[q] / 4], pos, cpi, -1, 1e300));
      const Vec3 p0 = pos[v];
      pos[v] = mesh.point(k);
      for (int q = vq.start[v]; q < vq.start[v + 1] && after <= before; ++q)
        after = std::max(after, surface_deviation(faces[vq.inc[q] / 4], pos, cpi, -1, before));
      if (after > before) {
        pos[v] = p0;
        continue;
      }
      for (const auto& [fj, u] : new_uv) corner_uv[fj / 4][fj % 4] = u;
      vuv[v] = new_uv.front().second;
      SurfacePoint sp;
      sp.v = {k, k, k};
      sp.b = Vec3(1, 0, 0);
      where[v] = sp;
      taken[v] = 1;
      ++count;
      break;
    }
  }
  return count;
}
}  // namespace

// Each finest quad's triangles: split_quads' choice (the shorter diagonal, or the one a
// non-convex quad or an interior valence-2 corner forces), unless the quad is bent (the
// midpoints of its diagonals more than 2 `tol` apart), the midpoint of that diagonal lies more
// than `tol` off the input, and the other diagonal, with both its triangles facing the same way,
// lies nearer the input: the largest distance to the input of the diagonal's midpoint and the
// two triangles' centroids, exact closest points (`near`: an input triangle at each vertex, a
// hint that does not change the result). An input crease under the feature angle that runs
// along a finest quad's longer diagonal is then kept. A choice that would give an edge more than
// two triangles (the new diagonal is an edge of the quad mesh or another quad's chosen
// diagonal) is undone, in quad order. 0 = split along q0-q2, 1 = along q1-q3. Per-quad work in
// parallel, the undoing serial: the result does not depend on the thread count.
std::vector<std::uint8_t> choose_diagonals(const std::vector<std::array<int, 4>>& faces, const std::vector<Vec3>& pos,
                                           const std::vector<int>& near, const ClosestPointIndex& cpi, double tol) {
  const int nf = int(faces.size());
  const auto tris = split_quads(faces, pos);
  std::vector<std::uint8_t> split(nf), forced(nf, 0);
  for (int f = 0; f < nf; ++f) split[f] = tris[2 * f][2] == faces[f][2] && tris[2 * f][0] == faces[f][0] ? 0 : 1;
  {  // split_quads' forced choices: through an interior valence-2 corner
    const auto shorter = [&](int f) {
      const auto t = split_quad(faces[f], pos);
      return t[0][0] == faces[f][0] && t[0][2] == faces[f][2] ? 0 : 1;
    };
    for (int f = 0; f < nf; ++f) forced[f] = split[f] != shorter(f);
  }
  auto normal = [&](int a, int b, int c) { return OpenMesh::cross(pos[b] - pos[a], pos[c] - pos[a]); };
  // stops once above `bound`
  auto deviation = [&](const std::array<int, 4>& q, int d, double bound, int points) {
    const int a = q[d], b = q[d + 1], c = q[(d + 2) % 4], e = q[(d + 3) % 4];  // diagonal a-c
    double m = 0;
    int hint = near[a];
    int k = 0;
    for (const Vec3& x : {(pos[a] + pos[c]) * 0.5, (pos[a] + pos[b] + pos[c]) / 3.0, (pos[a] + pos[c] + pos[e]) / 3.0}) {
      if (k++ >= points) break;
      int closest = -1;
      m = std::max(m, cpi.distance_hinted(x, hint, &closest));
      if (m >= bound) break;
      hint = closest;
    }
    return m;
  };
  std::vector<std::uint8_t> flip(nf, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 2048), [&](const auto& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      if (forced[f]) continue;
      const auto& q = faces[f];
      if ((pos[q[0]] + pos[q[2]] - pos[q[1]] - pos[q[3]]).norm() * 0.5 <= tol) continue;
      const int other = 1 - split[f];
      const int a = q[other], b = q[other + 1], c = q[(other + 2) % 4], e = q[(other + 3) % 4];
      if (!(OpenMesh::dot(normal(a, b, c), normal(a, c, e)) > 0)) continue;
      if (deviation(q, split[f], tol, 1) < tol) continue;  // its diagonal's midpoint is on the input
      const double now = deviation(q, split[f], std::numeric_limits<double>::infinity(), 3);
      if (deviation(q, other, now, 3) < now) flip[f] = 1;
    }
  });
  // undo a flip whose diagonal is already an edge or the chosen diagonal of another quad
  const VertexQuads vq(int(pos.size()), faces);
  for (int f = 0; f < nf; ++f) {
    if (!flip[f]) continue;
    const int d = 1 - split[f], a = faces[f][d], c = faces[f][d + 2];
    bool clash = false;
    for (int i = vq.start[a]; i < vq.start[a + 1] && !clash; ++i) {
      const int g = vq.inc[i] / 4, j = vq.inc[i] % 4;
      clash = faces[g][(j + 1) % 4] == c || faces[g][(j + 3) % 4] == c ||
              (g != f && faces[g][(j + 2) % 4] == c && (flip[g] ? 1 - split[g] : split[g]) == j % 2);
    }
    if (clash) flip[f] = 0;
    else split[f] = std::uint8_t(d);
  }
  return split;
}

std::vector<std::array<Vec2, 4>> layout_quads_in_charts(const PolyMesh& c, const QuadMesh& q, ChartPolygon polygon) {
  const int nf = int(q.faces.size());
  if (int(q.face_coarse.size()) != nf)
    throw InvalidInput("resample: M_H0 has " + std::to_string(nf) + " quads but " +
                       std::to_string(q.face_coarse.size()) + " face_coarse entries");
  std::map<EdgeKey, std::vector<int>> edge_faces;
  for (int f = 0; f < nf; ++f) {
    const int cf = q.face_coarse[f];
    if (cf < 0 || cf >= int(c.faces.size()))
      throw InvalidInput("resample: M_H0 quad " + std::to_string(f) + " lies in coarse face " + std::to_string(cf) +
                         ", outside [0, " + std::to_string(c.faces.size()) + ")");
    for (int j = 0; j < 4; ++j) {
      const int v = q.faces[f][j];
      if (v < 0 || v >= int(q.points.size()))
        throw InvalidInput("resample: M_H0 quad " + std::to_string(f) + " has vertex id " + std::to_string(v) +
                           " outside [0, " + std::to_string(q.points.size()) + ")");
      edge_faces[key(v, q.faces[f][(j + 1) % 4])].push_back(f);
    }
  }
  // coarse edge -> coarse faces
  std::vector<std::vector<int>> coarse_edge_faces(c.edges.size());
  for (int cf = 0; cf < int(c.faces.size()); ++cf)
    for (int e : c.face_edges[cf])
      if (e >= 0 && e < int(c.edges.size())) coarse_edge_faces[e].push_back(cf);
  std::vector<std::vector<int>> patch(c.faces.size());
  for (int f = 0; f < nf; ++f) patch[q.face_coarse[f]].push_back(f);
  // coarse faces quadrangulate split with new vertices, as a fan around a centre or a ring
  // around an inner polygon (a split face with a vertex after the coarse ones), keep the Tutte
  // layout below: measured against their straight-edged split, it spreads the spokes more
  // evenly (docs/resample.md)
  std::vector<char> fan(c.faces.size(), 0);
  for (std::size_t sf = 0; sf < q.split_faces.size() && sf < q.split_face_coarse.size(); ++sf)
    for (int v : q.split_faces[sf])
      if (v >= int(c.points.size()) && q.split_face_coarse[sf] >= 0 && q.split_face_coarse[sf] < int(c.faces.size()))
        fan[q.split_face_coarse[sf]] = 1;

  std::vector<std::array<Vec2, 4>> out(nf);
  std::vector<Vec2> uv(q.points.size());
  std::vector<int> local(q.points.size(), -1);
  for (int cf = 0; cf < int(c.faces.size()); ++cf) {
    const int k = int(c.faces[cf].size());
    const std::vector<Vec2> poly = chart_polygon(c, cf, polygon);
    const std::string where = "resample: the M_H0 quads of coarse face " + std::to_string(cf);
    if (patch[cf].empty()) throw InvalidInput(where + ": there are none (face_coarse never names it)");
    // directed boundary edges of the patch (the patch on the left)
    std::map<int, int> next;
    std::map<int, int> across;  // start vertex -> coarse face on the other side (-1: mesh boundary)
    for (int f : patch[cf])
      for (int j = 0; j < 4; ++j) {
        const int a = q.faces[f][j], b = q.faces[f][(j + 1) % 4];
        const auto& ef = edge_faces[key(a, b)];
        int other = -1;
        bool inside = false;
        for (int g : ef)
          if (g != f) {
            if (q.face_coarse[g] == cf) inside = true;
            else other = q.face_coarse[g];
          }
        if (inside) continue;
        if (!next.emplace(a, b).second)
          throw InvalidInput(where + " do not form a disk: vertex " + std::to_string(a) +
                             " appears twice on their boundary");
        across[a] = other;
      }
    if (int(next.size()) != 2 * k)
      throw InvalidInput(where + " have " + std::to_string(next.size()) + " boundary edges; a " + std::to_string(k) +
                         "-sided coarse face needs " + std::to_string(2 * k) + " (two per side)");
    std::vector<int> loop{next.begin()->first};
    while (int(loop.size()) < 2 * k) {
      auto it = next.find(loop.back());
      if (it == next.end() || it->second == loop.front())
        throw InvalidInput(where + ": their boundary is not a single loop");
      loop.push_back(it->second);
    }
    if (next[loop.back()] != loop.front()) throw InvalidInput(where + ": their boundary is not a single loop");
    // what each coarse side borders
    std::vector<int> side_other(k, -1);
    for (int i = 0; i < k; ++i) {
      const int e = c.face_edges[cf][i];
      if (e < 0 || e >= int(c.edges.size())) throw InvalidInput(where + ": side edge id out of range");
      int other = -1;
      int self = 0;
      for (int g : coarse_edge_faces[e]) {
        if (g == cf) ++self;
        else other = g;
      }
      if (self > 1 && other < 0) other = cf;
      side_other[i] = other;
    }
    // the cyclic shift that puts corner 0 on the loop: neighbours must match side by side;
    // among matching shifts, the one whose corners are nearest M_B's corners
    int best = -1;
    double best_cost = 1e300;
    for (int s = 0; s < 2 * k; ++s) {
      bool ok = true;
      double cost = 0;
      for (int i = 0; i < k && ok; ++i) {
        const int v0 = loop[(s + 2 * i) % (2 * k)], v1 = loop[(s + 2 * i + 1) % (2 * k)];
        ok = across[v0] == side_other[i] && across[v1] == side_other[i];
        cost += (q.points[v0] - c.points[c.faces[cf][i]]).sqrnorm();
      }
      if (ok && cost < best_cost) best_cost = cost, best = s;
    }
    if (best < 0)
      throw InvalidInput(where + ": their boundary does not follow the coarse face's sides (neighbouring coarse "
                         "faces do not match); check face_coarse and the orientation of M_H0");
    // boundary on the k-gon, interior by a uniform (Tutte) embedding
    std::vector<int> verts;
    for (int f : patch[cf])
      for (int v : q.faces[f])
        if (local[v] < 0) local[v] = int(verts.size()), verts.push_back(v);
    std::vector<char> fixed(verts.size(), 0);
    for (int i = 0; i < k; ++i) {
      const int v0 = loop[(best + 2 * i) % (2 * k)], v1 = loop[(best + 2 * i + 1) % (2 * k)];
      uv[v0] = poly[i];
      uv[v1] = (poly[i] + poly[(i + 1) % k]) * 0.5;
      fixed[local[v0]] = fixed[local[v1]] = 1;
    }
    std::vector<int> unknown(verts.size(), -1);
    int nu = 0;
    for (std::size_t i = 0; i < verts.size(); ++i)
      if (!fixed[i]) unknown[i] = nu++;
    if (nu > 0) {
      std::map<EdgeKey, int> pe;
      for (int f : patch[cf])
        for (int j = 0; j < 4; ++j) pe[key(local[q.faces[f][j]], local[q.faces[f][(j + 1) % 4]])] = 1;
      std::vector<Eigen::Triplet<double>> trip;
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nu, 2);
      std::vector<double> deg(nu, 0);
      auto add = [&](int i, int j) {
        if (unknown[i] < 0) return;
        deg[unknown[i]] += 1;
        if (unknown[j] >= 0) trip.emplace_back(unknown[i], unknown[j], -1.0);
        else rhs(unknown[i], 0) += uv[verts[j]][0], rhs(unknown[i], 1) += uv[verts[j]][1];
      };
      for (const auto& [e, one] : pe) add(e.first, e.second), add(e.second, e.first);
      for (int i = 0; i < nu; ++i) trip.emplace_back(i, i, deg[i] > 0 ? deg[i] : 1.0);
      Eigen::SparseMatrix<double> a(nu, nu);
      a.setFromTriplets(trip.begin(), trip.end());
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(a);
      const Eigen::MatrixXd x = solver.solve(rhs);
      if (solver.info() != Eigen::Success || !x.allFinite())
        throw SolverError(where + ": the layout of their interior vertices failed");
      for (std::size_t i = 0; i < verts.size(); ++i)
        if (unknown[i] >= 0) uv[verts[i]] = Vec2(x(unknown[i], 0), x(unknown[i], 1));
    }
    for (int f : patch[cf])
      for (int j = 0; j < 4; ++j) out[f][j] = uv[q.faces[f][j]];
    for (int v : verts) local[v] = -1;
    // where quadrangulate recorded each M_H0 vertex on M_B, use that layout instead (the
    // straight-edged split of the k-gon); the Tutte layout above stays as the check of the
    // patch structure and as the fallback for a face whose locations do not resolve
    if (q.vertex_location.size() == q.points.size() && !fan[cf]) {
      bool ok = true;
      std::vector<std::array<Vec2, 4>> loc(patch[cf].size());
      for (std::size_t pf = 0; pf < patch[cf].size() && ok; ++pf)
        for (int j = 0; j < 4 && ok; ++j) {
          const auto& L = q.vertex_location[q.faces[patch[cf][pf]][j]];
          const auto& corners = c.faces[cf];
          if (L.kind == QuadVertexLocation::Kind::Corner) {
            const auto it = std::find(corners.begin(), corners.end(), L.id);
            ok = it != corners.end() && std::count(corners.begin(), corners.end(), L.id) == 1;
            if (ok) loc[pf][j] = poly[int(it - corners.begin())];
          } else if (L.kind == QuadVertexLocation::Kind::Edge) {
            const auto& fe = c.face_edges[cf];
            const auto it = std::find(fe.begin(), fe.end(), L.id);
            ok = it != fe.end() && std::count(fe.begin(), fe.end(), L.id) == 1 && L.id < int(c.edges.size());
            if (ok) {
              const int i = int(it - fe.begin());
              const bool fwd = c.edges[L.id].v0 == corners[i];
              const double t = fwd ? L.weight[0] : 1.0 - L.weight[0];
              loc[pf][j] = poly[i] * (1.0 - t) + poly[(i + 1) % k] * t;
            }
          } else {
            ok = L.id == cf;
            Vec2 u(0, 0);
            double wsum = 0;
            for (int m = 0; m < kLocationCorners && ok; ++m) {
              if (L.corner[m] < 0) continue;
              ok = L.corner[m] < k;
              u += poly[L.corner[m]] * L.weight[m];
              wsum += L.weight[m];
            }
            ok = ok && std::fabs(wsum - 1.0) < 1e-9;
            loc[pf][j] = u;
          }
        }
      if (ok)
        for (std::size_t pf = 0; pf < patch[cf].size(); ++pf) out[patch[cf][pf]] = loc[pf];
    }
  }
  return out;
}

TriMesh level_trimesh(const MultiresSurface& s, int level) {
  TriMesh t;  // returned without a copy (an OpenMesh mesh has no move: assignment copies it)
  level_trimesh(s, level, t);
  return t;
}

void level_trimesh(const MultiresSurface& s, int level, TriMesh& t) {
  const auto& lv = s.levels.at(level);
  t.mesh.clear();
  t.vertex_colors.clear();
  t.corner_uvs.clear();
  t.mesh.reserve(lv.points.size(), 3 * lv.faces.size() + lv.points.size(), 2 * lv.faces.size());
  for (const auto& p : lv.points) t.mesh.add_vertex(p);
  for (const auto& tri : level_triangles(s, level, lv.points)) {
    const auto fh = t.mesh.add_face(OMesh::VertexHandle(tri[0]), OMesh::VertexHandle(tri[1]),
                                    OMesh::VertexHandle(tri[2]));
    if (!fh.is_valid())
      throw InvalidInput("resample: level " + std::to_string(level) + " is not a manifold quad mesh (triangle " +
                         std::to_string(tri[0]) + " " + std::to_string(tri[1]) + " " + std::to_string(tri[2]) +
                         " could not be added); report this with the graph");
  }
  t.mesh.update_face_normals();
  if (level < int(s.level_colors.size()) && s.level_colors[level].size() == lv.points.size())
    t.vertex_colors = s.level_colors[level];
  if (level < int(s.level_uvs.size()) && s.level_uvs[level].size() == lv.points.size()) {
    t.corner_uvs.reserve(3 * t.mesh.n_faces());
    for (int f = 0; f < int(t.mesh.n_faces()); ++f)
      for (int v : t.face_vertices(f)) t.corner_uvs.push_back(s.level_uvs[level][v]);
  }
  t.source_name = "multires level " + std::to_string(level);
}

ResampleResult resample(const TriMesh& mesh, const Partition& part, const PolyMesh& coarse, const QuadMesh& quads,
                        const ResampleParams& p) {
  resample_params().check(p);
  if (quads.faces.empty()) throw InvalidInput("resample: M_H0 has no quads");
  std::unique_ptr<tbb::global_control> gc;
  if (p.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, p.threads);

  ParameterizeParams pp;
  pp.weights = p.weights;
  pp.polygon = p.polygon;
  pp.stretch_iterations = p.stretch;
  const std::vector<RegionChart> charts = parameterize(mesh, part, coarse, pp);
  std::vector<std::unique_ptr<ChartLocator>> locators(charts.size());
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t i) { locators[i] = std::make_unique<ChartLocator>(charts[i]); });

  const CatmarkHierarchy h = CatmarkHierarchy::from_quads(int(quads.points.size()), quads.faces, quads.creases, p.levels);
  // chart position of every face corner, level by level (bilinear subdivision of the layout)
  std::vector<std::array<Vec2, 4>> corner_uv = layout_quads_in_charts(coarse, quads, p.polygon);
  if (p.balance > 0) balance_layout(mesh, charts, locators, quads, p.balance, 0.5, corner_uv);
  std::vector<int> face_chart = quads.face_coarse;
  for (int l = 0; l + 1 < p.levels; ++l) {
    const auto fv = h.faces(l);
    const auto fe = h.face_edges(l);
    const auto children = h.face_children(l);
    const auto parents = h.vertex_parents(l);
    const auto child_faces = h.quads(l + 1);
    std::vector<std::array<Vec2, 4>> next(child_faces.size());
    std::vector<int> next_chart(child_faces.size());
    // surface midpoints of the chart-interior edges, computed once per edge from its first face
    std::vector<Vec2> emid;
    std::vector<char> ehas;
    if (p.midpoints > 0) {
      const int ne = int(h.edges(l).size());
      std::vector<std::array<int, 2>> first(ne, {-1, -1});
      for (int f = 0; f < int(fe.size()); ++f)
        for (int s = 0; s < 4; ++s)
          if (first[fe[f][s]][0] < 0) first[fe[f][s]] = {f, s};
      emid.resize(ne);
      ehas.assign(ne, 0);
      tbb::parallel_for(tbb::blocked_range<int>(0, ne, 256), [&](const auto& range) {
        for (int e = range.begin(); e < range.end(); ++e) {
          const auto [f, s] = first[e];
          if (f < 0) continue;
          const int c = face_chart[f];
          const Vec2 a = corner_uv[f][s], b = corner_uv[f][(s + 1) % 4];
          if (on_one_side(charts[c], a, b)) continue;
          emid[e] = surface_midpoint(mesh, *locators[c], a, b, p.midpoints);
          ehas[e] = 1;
        }
      });
    }
    for (std::size_t f = 0; f < fv.size(); ++f) {
      const auto& c = corner_uv[f];
      std::array<Vec2, 4> ep;
      for (int s = 0; s < 4; ++s) ep[s] = ehas.empty() || !ehas[fe[f][s]] ? (c[s] + c[(s + 1) % 4]) * 0.5 : emid[fe[f][s]];
      Vec2 fp = (c[0] + c[1] + c[2] + c[3]) * 0.25;  // the face centre, unless the edge children's segments cross
      if (!ehas.empty()) segments_cross(ep[0], ep[2], ep[1], ep[3], fp);
      for (int g : children[f]) {
        next_chart[g] = face_chart[f];
        for (int j = 0; j < 4; ++j) {
          const auto [kind, idx] = parents[child_faces[g][j]];
          Vec2 u(0, 0);
          if (kind == ParentKind::Face) {
            u = fp;
          } else if (kind == ParentKind::Edge) {
            const int s = int(std::find(fe[f].begin(), fe[f].end(), idx) - fe[f].begin());
            u = ep[s % 4];
          } else {
            const int s = int(std::find(fv[f].begin(), fv[f].end(), idx) - fv[f].begin());
            u = c[s % 4];
          }
          next[g][j] = u;
        }
      }
    }
    corner_uv = std::move(next);
    face_chart = std::move(next_chart);
  }
  // one chart position per finest vertex: its first face corner
  const int last = p.levels - 1;
  const auto finest_faces = h.quads(last);
  const int nv = h.num_vertices(last);
  const int nff = int(finest_faces.size());
  std::vector<int> vchart(nv, -1);
  std::vector<Vec2> vuv(nv);
  for (int f = 0; f < nff; ++f)
    for (int j = 0; j < 4; ++j) {
      const int v = finest_faces[f][j];
      if (vchart[v] < 0) vchart[v] = face_chart[f], vuv[v] = corner_uv[f][j];
    }
  for (int v = 0; v < nv; ++v)
    if (vchart[v] < 0) throw InvalidInput("resample: finest vertex " + std::to_string(v) + " has no face");
  // where each finest vertex lands on the input: on a side chain (seams, creases) or inside a chart
  std::vector<SurfacePoint> where(nv);
  std::vector<char> on_border(nv, 0);
  std::vector<Vec3> finest(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      const RegionChart& ch = charts[vchart[v]];
      const Vec2 u = vuv[v];
      bool on_side = false;
      for (int i = 0; i < ch.sides && !on_side; ++i) {
        const Vec2 a = ch.corners[i], b = ch.corners[(i + 1) % ch.sides];
        const Vec2 ab = b - a;
        const double t = OpenMesh::dot(u - a, ab) / ab.sqrnorm();
        if (t < -1e-9 || t > 1 + 1e-9) continue;
        if ((u - (a + ab * t)).norm() > 1e-9) continue;
        where[v] = chain_point(ch, i, std::clamp(t, 0.0, 1.0));
        on_side = true;
      }
      on_border[v] = on_side;
      if (!on_side) where[v] = locators[vchart[v]]->locate(mesh, u);
      finest[v] = where[v].position(mesh);
    }
  });
  // exact closest points on the input, built when first needed
  const TriangleSoup input_soup = soup_from_mesh(mesh.mesh);
  std::unique_ptr<ClosestPointIndex> cpi_index;
  auto cpi = [&]() -> const ClosestPointIndex& {
    if (!cpi_index) cpi_index = std::make_unique<ClosestPointIndex>(input_soup);
    return *cpi_index;
  };
  // the moves after placement: quads around each finest vertex, input normals, built once
  if (p.relax > 0 || p.untangle > 0 || p.snap_creases > 0) {
    const VertexQuads vq(nv, finest_faces);
    const InputNormals normals(mesh);
    if (p.relax > 0)
      relax_in_charts(mesh, charts, locators, finest_faces, face_chart, corner_uv, vchart, on_border, vq, p.relax, vuv,
                      where, finest);
    if (p.untangle > 0)
      untangle_in_charts(mesh, charts, locators, finest_faces, face_chart, corner_uv, on_border, vq, normals, p.untangle,
                         p.untangle_reach, vuv, where, finest);
    if (p.snap_creases > 0)
      snap_to_creases(mesh, charts, locators, finest_faces, face_chart, corner_uv, on_border, vq, normals, cpi(),
                      p.snap_creases, vuv, where, finest);
    if (p.snap_creases > 0 && p.snap_chains)
      snap_chain_vertices(mesh, charts, finest_faces, face_chart, corner_uv, on_border, vq, cpi(), p.snap_creases, vuv,
                          where, finest);
  }
  std::vector<std::uint8_t> finest_split;
  if (p.diagonals) {
    std::vector<int> near(nv, -1);  // an input triangle at each finest vertex (a hint)
    for (int v = 0; v < nv; ++v) {
      const SurfacePoint& sp = where[v];
      if (sp.tri >= 0) near[v] = charts[vchart[v]].faces[sp.tri];
      else if (sp.v[0] >= 0)
        for (auto fh : mesh.mesh.vf_range(OMesh::VertexHandle(sp.v[0]))) near[v] = fh.idx();
    }
    finest_split = choose_diagonals(finest_faces, finest, near, cpi(), 1e-5 * referenced_bbox(input_soup).diagonal());
  }
  const bool colors = !mesh.vertex_colors.empty();
  std::vector<Vec3> finest_colors(colors ? nv : 0);
  if (colors)
    for (int v = 0; v < nv; ++v) {
      Vec3 col(0, 0, 0);
      for (int j = 0; j < 3; ++j) col += mesh.vertex_colors[where[v].v[j]] * where[v].b[j];
      finest_colors[v] = col;
    }

  // texture coordinates: barycentric in the input face the vertex lands in (for a vertex on a
  // side chain, the face of its chart's region along that chain edge / at that corner)
  const bool uvs = mesh.num_faces() > 0 && mesh.corner_uvs.size() == 3 * mesh.num_faces();
  std::vector<Vec2> finest_uvs(uvs ? nv : 0);
  if (uvs) {
    auto corner_uv_of = [&](int f, int v) {
      const auto fv = mesh.face_vertices(f);
      for (int k = 0; k < 3; ++k)
        if (fv[k] == v) return mesh.corner_uvs[3 * std::size_t(f) + k];
      return mesh.corner_uvs[3 * std::size_t(f)];
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
      for (int v = range.begin(); v < range.end(); ++v) {
        const SurfacePoint& sp = where[v];
        const RegionChart& ch = charts[vchart[v]];
        int f = -1;
        if (sp.tri >= 0) {
          f = ch.faces[sp.tri];
        } else {
          const auto a = OMesh::VertexHandle(sp.v[0]), b = OMesh::VertexHandle(sp.v[1]);
          if (sp.v[0] != sp.v[1] && sp.b[1] > 0) {
            const auto he = mesh.mesh.find_halfedge(a, b);
            for (auto hh : {he, he.is_valid() ? mesh.mesh.opposite_halfedge_handle(he) : he})
              if (hh.is_valid() && f < 0) {
                const auto fh = mesh.mesh.face_handle(hh);
                if (fh.is_valid() && part.labels[fh.idx()] == ch.region) f = fh.idx();
              }
          }
          if (f < 0)
            for (auto fh : mesh.mesh.vf_range(a))
              if (part.labels[fh.idx()] == ch.region && (f < 0 || fh.idx() < f)) f = fh.idx();
        }
        Vec2 u(0, 0);
        if (f >= 0)
          for (int j = 0; j < 3; ++j)
            if (sp.b[j] != 0) u += corner_uv_of(f, sp.v[j]) * sp.b[j];
        finest_uvs[v] = u;
      }
    });
  }

  ResampleResult r;
  r.surface = analyze(h, finest, quads.faces, quads.creases, p.analysis);
  r.surface.finest_split = std::move(finest_split);
  if (uvs) {
    r.surface.level_uvs.resize(p.levels);
    r.surface.level_uvs[last] = finest_uvs;
    for (int l = last - 1; l >= 0; --l) {
      const auto child = h.vertex_children(l);
      r.surface.level_uvs[l].resize(child.size());
      for (std::size_t v = 0; v < child.size(); ++v) r.surface.level_uvs[l][v] = r.surface.level_uvs[l + 1][child[v]];
    }
  }
  if (colors) {
    r.surface.level_colors.resize(p.levels);
    r.surface.level_colors[last] = finest_colors;
    for (int l = last - 1; l >= 0; --l) {
      const auto child = h.vertex_children(l);
      r.surface.level_colors[l].resize(child.size());
      for (std::size_t v = 0; v < child.size(); ++v) r.surface.level_colors[l][v] = r.surface.level_colors[l + 1][child[v]];
    }
    r.surface.finest_colors = finest_colors;
  }
  level_trimesh(r.surface, last, r.finest);
  r.finest.source_name = mesh.source_name;
  if (uvs) r.finest.texture = mesh.texture, r.finest.texture_name = mesh.texture_name;
  return r;
}

}  // namespace patina

namespace patina {

const ParamBinding<ResampleParams>& resample_params() {
  using P = ResampleParams;
  static const auto b =
      ParamBinding<P>("resample")
          .integer("levels", &P::levels, 1, 8, "L, the number of levels M_H0..M_H(L-1)")
          .choice("analysis", &P::analysis,
                  {{AnalysisMethod::LeastSquares, "least-squares"}, {AnalysisMethod::Restriction, "restriction"}},
                  "coarser levels: least-squares fit of the refinement, or the vertex children")
          .choice("weights", &P::weights, {{ParamWeights::MeanValue, "mean-value"}, {ParamWeights::Harmonic, "harmonic"}},
                  "interior parameterization weights (harmonic = cotangent clamped >= 0)")
          .choice("polygon", &P::polygon,
                  {{ChartPolygon::Angles, "angles"},
                   {ChartPolygon::Ellipse, "ellipse"},
                   {ChartPolygon::ArcLength, "arc-length"},
                   {ChartPolygon::Regular, "regular"}},
                  "chart polygon of each coarse face: the region's corner angles (clamped to [10, 135] deg) with sides "
                  "close to the chains' arc lengths, else (or with ellipse) corners spaced by arc length on an ellipse "
                  "of the region's shape, on the unit circle, or the regular k-gon")
          .integer("stretch", &P::stretch, 0, 100,
                   "stretch-minimizing reweighting rounds per chart (Yoshizawa et al. 2004; 0 = the plain map)")
          .integer("balance", &P::balance, 0, 1000,
                   "Gauss-Seidel sweeps evening out the surface areas of the M_H0 quads inside each chart (0 = none)")
          .boolean("diagonals", &P::diagonals,
                   "split each bent finest quad into triangles along the diagonal that lies nearer the input "
                   "(kept in the surface; false = the shorter diagonal)")
          .boolean("snap_chains", &P::snap_chains,
                   "with snap_creases: where an input edge bent by that much ends inside a coarse edge chain, "
                   "the nearest finest vertex on the chain moves onto that input vertex")
          .real("snap_creases", &P::snap_creases, 0.0, 90.0,
                "input edges bent by at least this many degrees pull the nearer endpoint of each finest edge "
                "crossing them onto the crossing (0 = off)")
          .integer("midpoints", &P::midpoints, 0, 64,
                   "each level's chart-interior edges split at half their arc length on the input, measured at this "
                   "many samples (0 = at their chart midpoints: the bilinear grid)")
          .integer("relax", &P::relax, 0, 1000,
                   "Gauss-Seidel sweeps relaxing the finest vertices inside their charts (0 = none)")
          .integer("untangle", &P::untangle, 0, 1000,
                   "sweeps moving the free vertices of folded finest quads towards their neighbours, on the input (0 = none)")
          .real("untangle_reach", &P::untangle_reach, 0.0, 100.0,
                "untangled vertices stay within this many of their shortest incident edge of where they were placed (0 = no bound)")
          .integer("threads", &P::threads, 0, 256, "0 = all cores; does not change results")
          .no_effect();
  return b;
}

NodeSpec make_resample_spec() {
  NodeSpec s;
  s.type = "resample";
  s.version = 13;  // CHANGELOG.md
  s.doc = "Catmull-Clark multiresolution surface over M_H0: regions parameterized over their coarse polygons, "
          "finest level placed on the input, analysis into levels + detail vectors";
  s.inputs = {{"mesh", "TriMesh", "the input surface (its vertex colors and texture coordinates are carried to every level)"},
              {"partition", "Partition", "P_S, the regions of the coarse faces"},
              {"coarse", "PolyMesh", "M_B with its edge chains"},
              {"quads", "QuadMesh", "M_H0 with face_coarse (and creases)"}};
  s.outputs = {{"surface", "MultiresSurface", "levels M_H0..M_H(L-1), details, creases, colors"},
               {"finest", "TriMesh", "the finest level as triangles, each bent quad split along the diagonal nearer the input"}};
  s.params = resample_params().specs();
  s.bound_params = resample_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = resample_params().read(ps);
    // the result stays where resample built it: `finest` points into it (an OpenMesh mesh has
    // no move, so moving the TriMesh out would copy it)
    auto r = std::make_shared<ResampleResult>(resample(in.get<TriMesh>("mesh"), in.get<Partition>("partition"),
                                                       in.get<PolyMesh>("coarse"), in.get<QuadMesh>("quads"), p));
    ctx.log(std::to_string(r->surface.levels.size()) + " levels, finest " +
            std::to_string(r->surface.levels.back().points.size()) + " vertices / " +
            std::to_string(r->surface.levels.back().faces.size()) + " quads");
    auto surface = std::make_shared<MultiresSurface>(std::move(r->surface));
    std::shared_ptr<const TriMesh> finest(r, &r->finest);
    return {{"surface", surface}, {"finest", finest}};
  };
  return s;
}

}  // namespace patina
