#include "tests/nodes/resample_fixtures.h"

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "nodes/segmentation/cleanup.h"
#include "nodes/domain/extract.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/metrics/mesh_measures.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/multires/parameterize.h"
#include "nodes/multires/resample.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"

namespace patina {
namespace {

using fixtures::cube_sphere;

double diag(const TriMesh& t) {
  Vec3 lo(1e300, 1e300, 1e300), hi = -lo;
  for (auto v : t.mesh.vertices()) lo.minimize(t.mesh.point(v)), hi.maximize(t.mesh.point(v));
  return (hi - lo).norm();
}

TEST(Resample, LayoutPutsCornersAndEdgePointsOnThePolygon) {
  auto d = cube_sphere(8, 0.1);
  auto uv = layout_quads_in_charts(d.coarse, d.quads);
  ASSERT_EQ(uv.size(), 24u);
  // the four M_H0 quads of each coarse quad tile its chart polygon, each with positive area
  std::vector<double> sum(d.coarse.faces.size(), 0.0);
  for (std::size_t f = 0; f < uv.size(); ++f) {
    const auto& c = uv[f];
    double a = 0;
    for (int j = 0; j < 4; ++j) a += c[j][0] * c[(j + 1) % 4][1] - c[j][1] * c[(j + 1) % 4][0];
    EXPECT_GT(0.5 * a, 0.1);
    sum[d.quads.face_coarse[f]] += 0.5 * a;
  }
  for (std::size_t cf = 0; cf < sum.size(); ++cf) {
    const auto q = chart_polygon(d.coarse, int(cf));
    double poly = 0;
    for (std::size_t i = 0; i < q.size(); ++i)
      poly += 0.5 * (q[i][0] * q[(i + 1) % q.size()][1] - q[i][1] * q[(i + 1) % q.size()][0]);
    EXPECT_NEAR(sum[cf], poly, 1e-12);
  }
}

TEST(Resample, CubeSphereL4) {
  auto d = cube_sphere(16, 0.08, /*colors=*/true);
  ResampleParams p;
  p.levels = 4;
  auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
  const auto& s = r.surface;
  ASSERT_EQ(s.levels.size(), 4u);
  EXPECT_EQ(s.levels[0].faces.size(), 24u);
  EXPECT_EQ(s.levels[3].faces.size(), 24u * 64);
  EXPECT_EQ(r.finest.num_faces(), 24u * 64 * 2);
  const double dg = diag(d.mesh);
  // finest control points lie on the input: every one is within rounding of an input triangle
  const double d_in = fixtures::one_sided_distance(r.finest, d.mesh, false);
  EXPECT_LT(d_in, 1e-12 * dg);
  // the sampling of the input by the finest level (input vertices to the finest mesh)
  const double d_out = fixtures::one_sided_distance(d.mesh, r.finest);
  EXPECT_LT(d_out, 0.003 * dg) << d_out;  // input-resolution limited: 16 x 16 cells per cube face
  const double vr = fixtures::volume(r.finest) / fixtures::volume(d.mesh);
  EXPECT_GT(vr, 0.99);
  EXPECT_LT(vr, 1.01);
  // round trip: synthesis from M_H0 and the details gives the finest level back
  MultiresSurface t = s;
  for (std::size_t l = 1; l < t.levels.size(); ++l) t.levels[l].points.assign(t.levels[l].points.size(), Vec3(0, 0, 0));
  synthesize(hierarchy_of(t), t, 0);
  double err = 0;
  for (std::size_t v = 0; v < t.levels[3].points.size(); ++v)
    err = std::max(err, (t.levels[3].points[v] - s.levels[3].points[v]).norm());
  EXPECT_LT(err, 1e-9 * dg);
  // colors are linear in position on the input, so barycentric transfer reproduces them
  ASSERT_EQ(s.level_colors.size(), 4u);
  ASSERT_EQ(s.finest_colors.size(), s.levels[3].points.size());
  double cerr = 0;
  for (std::size_t v = 0; v < s.finest_colors.size(); ++v) {
    const Vec3& q = s.levels[3].points[v];
    cerr = std::max(cerr, (s.finest_colors[v] - Vec3(0.5 + 0.4 * q[0], 0.5 + 0.4 * q[1], 0.5 + 0.4 * q[2])).norm());
  }
  EXPECT_LT(cerr, 1e-9);
  EXPECT_EQ(r.finest.vertex_colors.size(), r.finest.num_vertices());
  EXPECT_EQ(s.level_colors[0].size(), s.levels[0].points.size());
}

// the optional in-chart relaxation moves interior finest vertices along the input (they stay on
// it), never the chart borders, and gives bit-identical results on 1 and 2 threads
// `base` (default: L = 3) without an option, and with `option` = value at 1 and 2 threads
struct OptionRuns {
  ResampleResult plain, one, two;
};
ResampleParams levels3() {
  ResampleParams p;
  p.levels = 3;
  return p;
}
template <class T>
OptionRuns with_option(const fixtures::Domain& d, T ResampleParams::*option, T value, ResampleParams p = levels3()) {
  OptionRuns r{fixtures::resample_domain(d, p), {}, {}};
  p.*option = value;
  p.threads = 1;
  r.one = fixtures::resample_domain(d, p);
  p.threads = 2;
  r.two = fixtures::resample_domain(d, p);
  return r;
}

TEST(Resample, RelaxationStaysOnTheInputAndIsDeterministic) {
  auto d = cube_sphere(16, 0.08);
  const auto [plain, one, two] = with_option(d, &ResampleParams::relax, 5);
  for (std::size_t l = 0; l < one.surface.levels.size(); ++l) {
    ASSERT_EQ(one.surface.levels[l].points.size(), two.surface.levels[l].points.size());
    for (std::size_t v = 0; v < one.surface.levels[l].points.size(); ++v)
      ASSERT_EQ(one.surface.levels[l].points[v], two.surface.levels[l].points[v]) << l << " " << v;
    for (std::size_t v = 0; v < one.surface.details[l].size(); ++v)
      ASSERT_EQ(one.surface.details[l][v], two.surface.details[l][v]) << l << " " << v;
  }
  EXPECT_LT(fixtures::one_sided_distance(one.finest, d.mesh, false), 1e-9 * diag(d.mesh));
  const auto& a = plain.surface.levels.back().points;
  const auto& b = one.surface.levels.back().points;
  int moved = 0;
  for (std::size_t v = 0; v < a.size(); ++v) moved += (a[v] - b[v]).norm() > 1e-9;
  EXPECT_GT(moved, 0);
  // M_B's corners (the first 8 M_H0 vertices' descendants) and every chain point stay put
  auto h = hierarchy_of(one.surface);
  auto c0 = h.vertex_children(0), c1 = h.vertex_children(1);
  for (int v = 0; v < 8; ++v) EXPECT_EQ(a[c1[c0[v]]], b[c1[c0[v]]]);
}

TEST(Resample, FinestPointsOnCoarseEdgesLieOnTheChains) {
  auto d = cube_sphere(10, 0.1);
  ResampleParams p;
  p.levels = 3;
  auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
  // the chains of the cube edges lie on the planes |x| = |y| etc. of the lattice; check
  // instead that the finest corners are exactly the coarse corners' input vertices
  auto h = hierarchy_of(r.surface);
  auto c0 = h.vertex_children(0), c1 = h.vertex_children(1);
  // M_H0's first 8 vertices are the vertex points of M_B's corners (OpenSubdiv's ordering)
  for (int v = 0; v < 8; ++v) {
    const Vec3 q = r.surface.levels[2].points[c1[c0[v]]];
    EXPECT_LT((q - d.coarse.points[v]).norm(), 1e-12) << v;
  }
}

TEST(Resample, OpenBustKeepsItsBoundary) {
  auto d = fixtures::single_region(fixtures::load_with_openmesh(fixtures::data_path("demosthenes_lowres.obj")));
  ResampleParams p;
  p.levels = 5;
  auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
  const auto& fin = r.finest;
  // the finest boundary vertices lie on the input's boundary polyline
  std::vector<std::pair<Vec3, Vec3>> segs;
  for (auto e : d.mesh.mesh.edges())
    if (d.mesh.mesh.is_boundary(e)) {
      auto h = d.mesh.mesh.halfedge_handle(e, 0);
      segs.emplace_back(d.mesh.mesh.point(d.mesh.mesh.from_vertex_handle(h)), d.mesh.mesh.point(d.mesh.mesh.to_vertex_handle(h)));
    }
  int nb = 0;
  for (auto v : fin.mesh.vertices()) {
    if (!fin.mesh.is_boundary(v)) continue;
    ++nb;
    const Vec3 q = fin.mesh.point(v);
    double best = 1e300;
    for (const auto& [a, b] : segs) {
      const double t = std::clamp(OpenMesh::dot(q - a, b - a) / (b - a).sqrnorm(), 0.0, 1.0);
      best = std::min(best, (a + (b - a) * t - q).norm());
    }
    EXPECT_LT(best, 1e-9);
  }
  EXPECT_EQ(nb, 4 * 32);
  EXPECT_LT(fixtures::one_sided_distance(fin, d.mesh, false), 1e-9 * diag(d.mesh));
}

// A curved open disk as one 16-sided region whose corners crowd one end of the boundary (12
// short sides, 4 long ones): the regular 16-gon gives each side 1/16 of the chart, so the
// short sides' end is stretched over most of the chart and the finest quads elsewhere grow;
// spacing the chart corners by arc length removes most of that (docs/resample.md, "Parameterization").
namespace {
// A curved open disk (the square grid squeezed onto the unit disk, z = 0.3 r^2 plus ripples).
TriMesh wavy_disk() {
  const int n = 48;
  std::vector<Vec3> pts;
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      // the square grid squeezed onto the unit disk (a smooth boundary: chord errors along
      // the boundary stay small and the same for both polygons)
      const double u = -1 + 2.0 * i / n, w = -1 + 2.0 * j / n;
      const double x = u * std::sqrt(1 - w * w / 2), y = w * std::sqrt(1 - u * u / 2);
      pts.emplace_back(x, y, 0.3 * (x * x + y * y) + 0.05 * std::sin(8 * x) * std::cos(7 * y));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, e = a + n + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, e});
    }
  return fixtures::from_arrays(pts, tris);
}
}  // namespace

TEST(Resample, ArcLengthChartPolygonBeatsTheRegularOneOnUnevenSides) {
  std::vector<double> fractions;  // 12 sides of 2 % of the boundary, then 4 of 19 %
  for (int k = 0; k < 12; ++k) fractions.push_back(0.02 * k);
  for (int k = 0; k < 4; ++k) fractions.push_back(0.24 + 0.19 * k);
  auto d = fixtures::single_region(wavy_disk(), fractions);
  ASSERT_EQ(d.coarse.faces[0].size(), 16u);
  const TriangleSoup a = soup_from_mesh(d.mesh.mesh);
  HausdorffParams hp;
  hp.samples = 100000;
  double err[2];
  double err_stretch = 0;
  for (int m = 0; m < 3; ++m) {
    ResampleParams p;
    p.levels = 4;
    p.polygon = m == 1 ? ChartPolygon::ArcLength : ChartPolygon::Regular;
    p.stretch = m == 2 ? 3 : 0;  // the plain mean-value map, then the stretch-minimizing one
    p.midpoints = 0;             // the bilinear grid of the chart: what the polygon alone does
    auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
    const auto& fin = r.surface.levels.back();
    const auto hd = hausdorff(a, soup_from_quads(fin.points, fin.faces), hp);
    (m == 2 ? err_stretch : err[m]) = hd.max / hd.diag_a;
  }
  EXPECT_LT(err[1], 0.7 * err[0]);
  // the stretch-minimizing reweighting undoes most of the regular polygon's distortion
  EXPECT_LT(err_stretch, 0.5 * err[0]);
}

// A long, thin region (a 20 x 1 strip, bent along its length): on the unit circle its chart is
// round, so the mean-value map squeezes the strip's middle and the finest vertices (even in the
// chart) crowd near the ends; the chart polygon on an ellipse of the region's own aspect
// (ChartPolygon::Ellipse, the default) keeps them even (fandisk's fillet strips).
namespace {
// A 20 x 1 strip bent along its length (z = 0.6 sin(0.9 x)) as one region with 20 corners
// evenly along its boundary.
fixtures::Domain bent_strip() {
  const int nx = 160, ny = 8;
  std::vector<Vec3> pts;
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = 20.0 * i / nx, y = 1.0 * j / ny;
      pts.emplace_back(x, y, 0.6 * std::sin(0.9 * x));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, e = a + nx + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, e});
    }
  std::vector<double> fractions;  // 20 corners evenly along the boundary (sides of 2.1)
  for (int k = 0; k < 20; ++k) fractions.push_back(k / 20.0);
  return fixtures::single_region(fixtures::from_arrays(pts, tris), fractions);
}

// Hausdorff max (over the bbox diagonal, 2 x 10^5 samples) between the strip and the finest
// level resampled with L = 4, no stretch rounds, and this polygon and midpoint count; the
// finest vertices must lie on the input.
double strip_error(const fixtures::Domain& d, ChartPolygon polygon, int midpoints) {
  ResampleParams p;
  p.levels = 4;
  p.stretch = 0;
  p.polygon = polygon;
  p.midpoints = midpoints;
  auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
  EXPECT_LT(fixtures::one_sided_distance(r.finest, d.mesh, false), 1e-9 * diag(d.mesh));
  const auto& fin = r.surface.levels.back();
  HausdorffParams hp;
  hp.samples = 200000;
  const auto hd = hausdorff(soup_from_mesh(d.mesh.mesh), soup_from_quads(fin.points, fin.faces), hp);
  return hd.max / hd.diag_a;
}
}  // namespace

TEST(Resample, EllipseChartPolygonFollowsALongStrip) {
  auto d = bent_strip();
  const auto ellipse = chart_polygon(d.coarse, 0, ChartPolygon::Ellipse);
  ASSERT_EQ(ellipse.size(), 20u);
  // convex, counter-clockwise, and elongated
  Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int i = 0; i < 20; ++i) {
    const Vec2 a = ellipse[i], b = ellipse[(i + 1) % 20], c = ellipse[(i + 2) % 20];
    EXPECT_GT((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]), 0);
    lo.minimize(a), hi.maximize(a);
  }
  EXPECT_GT((hi[0] - lo[0]) / (hi[1] - lo[1]), 5.0);
  // the bilinear grid of the chart (midpoints 0): what the polygon alone does
  const double err[2] = {strip_error(d, ChartPolygon::ArcLength, 0), strip_error(d, ChartPolygon::Ellipse, 0)};
  EXPECT_LT(err[1], 0.5 * err[0]);
}

// Surface midpoints (`midpoints`, docs/resample.md): each level's chart-interior edges split at
// half their arc length on the input instead of at their chart midpoint. On the strip above
// with the unit-circle polygon, whose chart squeezes the strip's middle, they undo most of the
// distortion: the error falls to less than a third, and to within 15 % of the ellipse
// polygon's with midpoints; the finest vertices stay on the input.
TEST(Resample, SurfaceMidpointsUndoADistortedChart) {
  auto d = bent_strip();
  const double err[3] = {strip_error(d, ChartPolygon::ArcLength, 0), strip_error(d, ChartPolygon::ArcLength, 8),
                         strip_error(d, ChartPolygon::Ellipse, 8)};
  EXPECT_LT(err[1], 0.33 * err[0]);
  EXPECT_LT(err[1], 1.15 * err[2]);
}

// A round region with 16 corners: quadrangulate's greedy split is a ladder of thin quads
// spanning the disk, whose finest edges run its width in 16 steps; the fan around a centre
// vertex (laid out by the Tutte embedding in the chart) halves the longest finest edge and
// lowers the Hausdorff max (docs/domain.md, "Fans"); the ring around an inner fan (the default
// for such a deep face, "Rings") shortens the longest finest edge again.
TEST(Resample, FanAndRingSplitsOfARoundManySidedFaceShortenTheFinestEdges) {
  std::vector<double> fractions;
  for (int k = 0; k < 16; ++k) fractions.push_back(k / 16.0);
  auto d = fixtures::single_region(wavy_disk(), fractions);
  QuadrangulateParams greedy, fan;
  greedy.fan_sides = 0;
  greedy.ring_depth = 0;
  fan.ring_depth = 0;
  const TriangleSoup a = soup_from_mesh(d.mesh.mesh);
  HausdorffParams hp;
  hp.samples = 100000;
  double err[3], longest[3];
  for (int m = 0; m < 3; ++m) {
    d.quads = quadrangulate(d.coarse, m == 0 ? greedy : m == 1 ? fan : QuadrangulateParams{});
    ResampleParams p;
    p.levels = 4;
    auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
    EXPECT_LT(fixtures::one_sided_distance(r.finest, d.mesh, false), 1e-9 * diag(d.mesh));
    const auto& fin = r.surface.levels.back();
    longest[m] = 0;
    for (const auto& f : fin.faces)
      for (int j = 0; j < 4; ++j) longest[m] = std::max(longest[m], (fin.points[f[j]] - fin.points[f[(j + 1) % 4]]).norm());
    const auto hd = hausdorff(a, soup_from_quads(fin.points, fin.faces), hp);
    err[m] = hd.max / hd.diag_a;
  }
  EXPECT_LT(longest[1], 0.7 * longest[0]);
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(longest[2], longest[1]);
  EXPECT_LT(err[2], err[1]);
}

// Known answer for the finest diagonals: an input ridge along the long diagonals of a
// parallelogram grid (an input crease under any feature angle, z = -0.2 |distance to the ridge
// line|, the input triangulated along it). Quads over the grid cells, corners on the input:
// split_quads takes every cell's shorter diagonal, which cuts across the ridge in the cells on
// it; choose_diagonals flips exactly those n cells (the others are planar) and the triangles
// then lie on the input.
TEST(Resample, FinestDiagonalsFollowAnUnmarkedRidge) {
  const int n = 10;
  const Vec3 u(0.2, 0, 0), v(0.06, 0.2, 0);  // cell diagonals u + v (long), v - u (short)
  const Vec3 dir = (u + v).normalized();
  std::vector<Vec3> pts;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      Vec3 p = u * i + v * j;
      const Vec3 off = p - dir * OpenMesh::dot(p, dir);
      p[2] = -0.2 * off.norm();
      pts.push_back(p);
    }
  std::vector<std::array<int, 3>> tris;
  std::vector<std::array<int, 4>> quads;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, e = a + n + 1;
      tris.push_back({a, b, c});  // along the long diagonal a-c, which the ridge follows
      tris.push_back({a, c, e});
      quads.push_back({a, b, c, e});
    }
  const TriangleSoup input{pts, tris};
  const ClosestPointIndex cpi(input);
  const auto plain = split_quads(quads, pts);
  for (std::size_t f = 0; f < quads.size(); ++f) ASSERT_EQ(plain[2 * f][2], quads[f][3]) << "not the short diagonal";
  const auto split = choose_diagonals(quads, pts, std::vector<int>(pts.size(), -1), cpi, 1e-9);
  ASSERT_EQ(split.size(), quads.size());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) EXPECT_EQ(int(split[j * n + i]), i == j ? 0 : 1) << i << " " << j;
  // with them the quads' triangles lie on the input; with the shorter diagonals they cut the ridge
  auto worst = [&](bool chosen) {
    double m = 0;
    for (std::size_t f = 0; f < quads.size(); ++f) {
      const auto& q = quads[f];
      const bool d02 = chosen ? split[f] == 0 : plain[2 * f][2] == q[2];
      const Vec3 mid = d02 ? (pts[q[0]] + pts[q[2]]) * 0.5 : (pts[q[1]] + pts[q[3]]) * 0.5;
      m = std::max(m, cpi.distance(mid));
    }
    return m;
  };
  EXPECT_LT(worst(true), 1e-12);
  EXPECT_GT(worst(false), 0.005);
  // a bend below the tolerance keeps split_quads' choice
  const auto kept = choose_diagonals(quads, pts, std::vector<int>(pts.size(), -1), cpi, 1.0);
  for (std::size_t f = 0; f < quads.size(); ++f) EXPECT_EQ(int(kept[f]), 1) << f;
}

// On a scan through the shape path the diagonal choice flips some finest quads, and the same
// ones on 1 and 2 threads.
TEST(Resample, FinestDiagonalsOnAScanAreThreadIndependent) {
  const auto& d = fixtures::shape_domain("bunny_small.obj");
  ResampleParams p;
  p.levels = 3;
  p.threads = 1;
  const auto one = fixtures::resample_domain(d, p);
  p.threads = 2;
  const auto two = fixtures::resample_domain(d, p);
  const auto& fin = one.surface.levels.back();
  ASSERT_EQ(one.surface.finest_split.size(), fin.faces.size());
  EXPECT_EQ(one.surface.finest_split, two.surface.finest_split);
  const auto plain = split_quads(fin.faces, fin.points);
  int flipped = 0;
  for (std::size_t f = 0; f < fin.faces.size(); ++f)
    flipped += (one.surface.finest_split[f] == 0) != (plain[2 * f][0] == fin.faces[f][0] && plain[2 * f][2] == fin.faces[f][2]);
  EXPECT_GT(flipped, 0);
}

// A ridge of 32 degrees across an open disk (z = -0.2 |x - y|) ends at two input vertices on
// the disk's boundary, inside its boundary chains. The finest boundary is spread along the
// chains by arc length, so it cuts the ridge's ends off; `snap_chains` moves the nearest finest
// chain vertex onto each, and the finest level then passes through both.
TEST(Resample, ChainVerticesWhereARidgeEndsGetAFinestVertex) {
  const int n = 24;
  std::vector<Vec3> pts;
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {  // the square grid squeezed onto the unit disk, as wavy_disk
      const double u = -1 + 2.0 * i / n, w = -1 + 2.0 * j / n;
      const double x = u * std::sqrt(1 - w * w / 2), y = w * std::sqrt(1 - u * u / 2);
      pts.emplace_back(x, y, -0.2 * std::fabs(x - y));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, e = a + n + 1;
      tris.push_back({a, b, c});  // a-c runs along x = y: the ridge
      tris.push_back({a, c, e});
    }
  auto d = fixtures::single_region(fixtures::from_arrays(pts, tris), {0.1, 0.35, 0.6, 0.85});
  const std::array<int, 2> ends{0, (n + 1) * (n + 1) - 1};  // the ridge's ends, (-1, -1) and (1, 1) squeezed
  double gap[2];
  for (int on = 0; on < 2; ++on) {
    ResampleParams p;
    p.levels = 4;
    p.snap_chains = on == 1;
    const auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
    EXPECT_LT(fixtures::one_sided_distance(r.finest, d.mesh, false), 1e-9 * diag(d.mesh));
    const auto& fin = r.surface.levels.back();
    const TriangleSoup out{fin.points, level_triangles(r.surface, int(r.surface.levels.size()) - 1, fin.points)};
    const ClosestPointIndex cpi(out);
    gap[on] = 0;
    for (int k : ends) gap[on] = std::max(gap[on], cpi.distance(d.mesh.point(k)));
  }
  EXPECT_GT(gap[0], 1e-4);
  EXPECT_LT(gap[1], 1e-12);
}

// Texture coordinates of the input ride along to every level: with UVs that are a linear
// function of the position (u, v) = (x + 2, 3 y), the barycentric UV at each finest vertex's
// input location is exactly that function of the finest vertex itself, on seams and corners too.
TEST(Resample, TextureCoordinatesAreCarriedToEveryLevel) {
  const int n = 20;
  std::vector<Vec3> pts;
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
      pts.emplace_back(x, y, 0.2 * std::sin(2 * x) * std::cos(3 * y));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, e = a + n + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, e});
    }
  auto d = fixtures::single_region(fixtures::from_arrays(pts, tris), {0.0, 0.2, 0.45, 0.7, 0.85});
  auto uv_of = [](const Vec3& p) { return Vec2(p[0] + 2, 3 * p[1]); };
  for (int f = 0; f < int(d.mesh.num_faces()); ++f)
    for (int v : d.mesh.face_vertices(f)) d.mesh.corner_uvs.push_back(uv_of(d.mesh.point(v)));
  ResampleParams p;
  p.levels = 3;
  auto r = resample(d.mesh, d.partition, d.coarse, d.quads, p);
  const auto& s = r.surface;
  ASSERT_EQ(s.level_uvs.size(), s.levels.size());
  const auto& fin = s.levels.back().points;
  ASSERT_EQ(s.level_uvs.back().size(), fin.size());
  for (std::size_t v = 0; v < fin.size(); ++v)
    EXPECT_LT((s.level_uvs.back()[v] - uv_of(fin[v])).norm(), 1e-12) << v;
  const auto h = hierarchy_of(s);
  for (int l = 0; l + 1 < int(s.levels.size()); ++l) {
    const auto child = h.vertex_children(l);
    ASSERT_EQ(s.level_uvs[l].size(), s.levels[l].points.size());
    for (std::size_t v = 0; v < child.size(); ++v) EXPECT_EQ(s.level_uvs[l][v], s.level_uvs[l + 1][child[v]]);
  }
  // the finest triangle mesh carries them per corner
  ASSERT_EQ(r.finest.corner_uvs.size(), 3 * r.finest.num_faces());
  for (int f = 0; f < int(r.finest.num_faces()); ++f) {
    const auto fv = r.finest.face_vertices(f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.finest.corner_uvs[3 * f + k], s.level_uvs.back()[fv[k]]);
  }
  // and the hierarchy file keeps them
  const std::string path = ::testing::TempDir() + "/uvs.pmr";
  write_pmr(s, path);
  const MultiresSurface back = read_pmr(path);
  ASSERT_EQ(back.level_uvs.size(), s.level_uvs.size());
  for (std::size_t l = 0; l < s.level_uvs.size(); ++l) EXPECT_EQ(back.level_uvs[l], s.level_uvs[l]);
}

// the whole shape path on a real scan: segmentation, M_B, M_H0 (other modules), resample
TEST(Resample, SmallBunnyThroughThePipeline) {
  const auto& d = fixtures::shape_domain("bunny_small.obj");
  const TriMesh& mesh = d.mesh;
  const Partition& part = d.partition;
  const PolyMesh& coarse = d.coarse;
  const QuadMesh& quads = d.quads;
  ResampleParams p;
  p.levels = 4;
  auto r = fixtures::resample_domain(d, p);
  const auto& fin = r.surface.levels.back();
  EXPECT_EQ(fin.faces.size(), quads.faces.size() * 64);
  const TriangleSoup a = soup_from_mesh(mesh.mesh);
  const TriangleSoup b = soup_from_quads(fin.points, fin.faces);
  HausdorffParams hp;
  hp.samples = 100000;
  const auto hd = hausdorff(a, b, hp);
  const double vr = signed_volume(b) / signed_volume(a);
  // finest control points lie on the input
  EXPECT_LT(fixtures::one_sided_distance(r.finest, mesh, false), 1e-9 * hd.diag_a);
  EXPECT_LT(hd.max / hd.diag_a, 0.01);
  EXPECT_GT(vr, 0.99);
  EXPECT_LT(vr, 1.01);
  // the finest TriMesh keeps every triangle (two per quad, also around valence-2 vertices)
  EXPECT_EQ(r.finest.num_faces(), 2 * fin.faces.size());
  // every chart is an embedding with no degenerate triangle: the interior edges joining two
  // vertices of one polygon side (ears of a jagged region boundary) are split
  const auto charts = parameterize(mesh, part, coarse);
  int split = 0;
  double total = 0, total3 = 0;
  ParameterizeParams sp;
  sp.stretch_iterations = 3;
  const auto charts3 = parameterize(mesh, part, coarse, sp);
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const auto& ch = charts[c];
    split += ch.split_edges;
    for (const auto& t : ch.tris) {
      const Vec2 a0 = ch.uv[t[0]], a1 = ch.uv[t[1]], a2 = ch.uv[t[2]];
      EXPECT_GT((a1[0] - a0[0]) * (a2[1] - a0[1]) - (a1[1] - a0[1]) * (a2[0] - a0[0]), 1e-14)
          << "degenerate or flipped triangle in the chart of coarse face " << c;
    }
    // stretch rounds never raise a chart's L2 stretch
    EXPECT_LE(charts3[c].stretch, ch.stretch * (1 + 1e-12)) << "coarse face " << c;
    total += ch.stretch;
    total3 += charts3[c].stretch;
  }
  EXPECT_GT(split, 0);
  EXPECT_LT(total3, 0.98 * total);
}

// edges whose two triangles' normals differ by more than 120 degrees
int fold_edges(const TriMesh& t) {
  int n = 0;
  for (auto e : t.mesh.edges()) {
    const auto h0 = t.mesh.halfedge_handle(e, 0), h1 = t.mesh.halfedge_handle(e, 1);
    const auto f0 = t.mesh.face_handle(h0), f1 = t.mesh.face_handle(h1);
    if (!f0.is_valid() || !f1.is_valid()) continue;
    const Vec3 n0 = t.mesh.calc_face_normal(f0), n1 = t.mesh.calc_face_normal(f1);
    if (OpenMesh::dot(n0, n1) < -0.5) ++n;
  }
  return n;
}

// balance: the M_H0 vertices inside the charts move so the M_H0 quads get more even areas on
// the surface; the finest points stay on the input and the result does not depend on threads.
TEST(Resample, BalanceEvensOutTheM_H0QuadAreas) {
  const auto& d = fixtures::shape_domain("bunny_small.obj");
  auto spread = [&](const MultiresSurface& s) {  // largest / median surface area of an M_H0 quad
    const auto& fin = s.levels.back();
    const std::size_t per = fin.faces.size() / d.quads.faces.size();  // children are contiguous
    std::vector<double> area(d.quads.faces.size(), 0.0);
    for (std::size_t f = 0; f < fin.faces.size(); ++f) {
      const auto& q = fin.faces[f];
      area[f / per] += 0.5 * OpenMesh::cross(fin.points[q[2]] - fin.points[q[0]], fin.points[q[3]] - fin.points[q[1]]).norm();
    }
    const double mx = *std::max_element(area.begin(), area.end());
    std::nth_element(area.begin(), area.begin() + area.size() / 2, area.end());
    return mx / area[area.size() / 2];
  };
  const auto [plain, one, two] = with_option(d, &ResampleParams::balance, 20);
  EXPECT_EQ(one.surface.levels.back().points, two.surface.levels.back().points);
  const double before = spread(plain.surface), after = spread(one.surface);
  EXPECT_LT(after, 0.8 * before);
  EXPECT_LT(fixtures::one_sided_distance(one.finest, d.mesh, false), 1e-9 * d.mesh.bbox_diagonal());
}

namespace {
// finest vertices lying on an input edge bent by at least min_deg (within 1e-9 of the diagonal,
// away from its end points)
int vertices_on_bent_edges(const TriMesh& mesh, const std::vector<Vec3>& pts, double min_deg) {
  const double diag = mesh.bbox_diagonal(), tol = 1e-9 * diag, cell = 0.01 * diag;
  std::map<std::array<long, 3>, std::vector<int>> grid;
  auto cell_of = [&](const Vec3& p) {
    return std::array<long, 3>{long(std::floor(p[0] / cell)), long(std::floor(p[1] / cell)), long(std::floor(p[2] / cell))};
  };
  for (int i = 0; i < int(pts.size()); ++i) grid[cell_of(pts[i])].push_back(i);
  std::vector<char> on(pts.size(), 0);
  for (auto eh : mesh.mesh.edges()) {
    if (mesh.mesh.is_boundary(eh)) continue;
    const auto h = mesh.mesh.halfedge_handle(eh, 0);
    const Vec3 n0 = mesh.mesh.calc_face_normal(mesh.mesh.face_handle(h));
    const Vec3 n1 = mesh.mesh.calc_face_normal(mesh.mesh.face_handle(mesh.mesh.opposite_halfedge_handle(h)));
    if (OpenMesh::dot(n0, n1) > std::cos(min_deg * M_PI / 180)) continue;
    const Vec3 a = mesh.mesh.point(mesh.mesh.from_vertex_handle(h)), b = mesh.mesh.point(mesh.mesh.to_vertex_handle(h));
    const auto c0 = cell_of(a), c1 = cell_of(b);
    for (long x = std::min(c0[0], c1[0]) - 1; x <= std::max(c0[0], c1[0]) + 1; ++x)
      for (long y = std::min(c0[1], c1[1]) - 1; y <= std::max(c0[1], c1[1]) + 1; ++y)
        for (long z = std::min(c0[2], c1[2]) - 1; z <= std::max(c0[2], c1[2]) + 1; ++z) {
          const auto it = grid.find({x, y, z});
          if (it == grid.end()) continue;
          for (int i : it->second) {
            const double t = OpenMesh::dot(pts[i] - a, b - a) / (b - a).sqrnorm();
            if (t > 1e-6 && t < 1 - 1e-6 && (pts[i] - (a + (b - a) * t)).norm() < tol) on[i] = 1;
          }
        }
  }
  return int(std::count(on.begin(), on.end(), 1));
}
}  // namespace

TEST(Resample, SnapCreasesPutsFinestVerticesOnBentInputEdges) {
  const auto& d = fixtures::shape_domain("bunny_small.obj");
  const TriMesh& mesh = d.mesh;
  ResampleParams p;
  p.levels = 4;
  p.snap_creases = 0;
  const auto [r0, r1, r2] = with_option(d, &ResampleParams::snap_creases, 10.0, p);
  const auto& f0 = r0.surface.levels.back();
  const auto& f1 = r1.surface.levels.back();
  ASSERT_EQ(f1.points.size(), r2.surface.levels.back().points.size());
  for (std::size_t v = 0; v < f1.points.size(); ++v) ASSERT_EQ(f1.points[v], r2.surface.levels.back().points[v]);
  const int on0 = vertices_on_bent_edges(mesh, f0.points, 10), on1 = vertices_on_bent_edges(mesh, f1.points, 10);
  EXPECT_GT(on1, on0 + int(f1.points.size()) / 20);
  // still on the input; folded quads are left alone and no move folds one, though a moved
  // vertex may sharpen a dihedral between two finest triangles beyond 120 degrees: at most one
  // such edge more per thousand vertices; the error falls
  EXPECT_LT(fixtures::one_sided_distance(r1.finest, mesh, false), 1e-9 * mesh.bbox_diagonal());
  const int folds0 = fold_edges(r0.finest), folds1 = fold_edges(r1.finest);
  EXPECT_LE(folds1, folds0 + int(f1.points.size()) / 1000);
  const TriangleSoup a = soup_from_mesh(mesh.mesh);
  HausdorffParams hp;
  hp.samples = 100000;
  const auto h0 = hausdorff(a, soup_from_quads(f0.points, f0.faces), hp);
  const auto h1 = hausdorff(a, soup_from_quads(f1.points, f1.faces), hp);
  EXPECT_LT(h1.mean, 0.9 * h0.mean);
  EXPECT_LT(h1.forward.max, h0.forward.max);
}

TEST(Resample, UntangleRemovesFoldsOnTheSmallBunny) {
  const auto& d = fixtures::shape_domain("bunny_small.obj");
  const TriMesh& mesh = d.mesh;
  ResampleParams p;
  p.levels = 4;
  p.untangle = 0;
  p.snap_creases = 0;  // untangling alone (SnapCreases... checks the snapping after it)
  const auto [r0, r1, r2] = with_option(d, &ResampleParams::untangle, ResampleParams{}.untangle, p);
  const int f0 = fold_edges(r0.finest), f1 = fold_edges(r1.finest);
  EXPECT_EQ(fold_edges(mesh), 0);
  EXPECT_GT(f0, 0);
  EXPECT_LE(f1, f0 / 2);
  // still on the input, same result for 1 and 2 threads
  const TriangleSoup a = soup_from_mesh(mesh.mesh);
  const auto& fin = r1.surface.levels.back();
  EXPECT_LT(fixtures::one_sided_distance(r1.finest, mesh, false), 1e-9 * referenced_bbox(a).diagonal());
  ASSERT_EQ(fin.points.size(), r2.surface.levels.back().points.size());
  for (std::size_t v = 0; v < fin.points.size(); ++v) ASSERT_EQ(fin.points[v], r2.surface.levels.back().points[v]);
  // the symmetric Hausdorff max does not rise
  HausdorffParams hp;
  hp.samples = 100000;
  const auto h0 = hausdorff(a, soup_from_quads(r0.surface.levels.back().points, r0.surface.levels.back().faces), hp);
  const auto h1 = hausdorff(a, soup_from_quads(fin.points, fin.faces), hp);
  EXPECT_LE(h1.max, h0.max * (1 + 1e-9));
}

TEST(Resample, RejectsBadInput) {
  auto d = cube_sphere(6, 0.0);
  ResampleParams p;
  p.levels = 0;
  try {
    resample(d.mesh, d.partition, d.coarse, d.quads, p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("levels must be in [1, 8], got 0"), std::string::npos);
  }
  auto q = d.quads;
  q.face_coarse[3] = 99;
  try {
    resample(d.mesh, d.partition, d.coarse, q, {});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("coarse face 99"), std::string::npos) << e.what();
  }
  q = d.quads;
  std::swap(q.face_coarse[0], q.face_coarse[23]);  // breaks the patches of two coarse faces
  EXPECT_THROW(resample(d.mesh, d.partition, d.coarse, q, {}), InvalidInput);
}

}  // namespace
}  // namespace patina
