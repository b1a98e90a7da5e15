#include "tests/nodes/resample_fixtures.h"

#include <cmath>

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "nodes/multires/parameterize.h"

namespace patina {
namespace {

using fixtures::cube_sphere;

double signed_area(const RegionChart& ch, const std::array<int, 3>& t) {
  const Vec2 a = ch.uv[t[0]], b = ch.uv[t[1]], c = ch.uv[t[2]];
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

void expect_bijective(const RegionChart& ch) {
  double total = 0;
  for (const auto& t : ch.tris) {
    const double a = signed_area(ch, t);
    EXPECT_GT(a, 0) << "flipped triangle in chart " << ch.coarse_face;
    total += a;
  }
  // the triangles tile the chart polygon (shoelace area of its corners)
  ASSERT_EQ(int(ch.corners.size()), ch.sides);
  double poly = 0;
  for (int i = 0; i < ch.sides; ++i) {
    const Vec2 a = ch.corners[i], b = ch.corners[(i + 1) % ch.sides];
    poly += 0.5 * (a[0] * b[1] - a[1] * b[0]);
  }
  EXPECT_GT(poly, 0);
  EXPECT_NEAR(total, poly, 1e-9);
}

TEST(Parameterize, PolygonCorners) {
  EXPECT_NEAR(polygon_corner(4, 0)[0], 1, 1e-15);
  EXPECT_NEAR(polygon_corner(4, 1)[1], 1, 1e-15);
  EXPECT_NEAR((polygon_corner(6, 6) - polygon_corner(6, 0)).norm(), 0, 1e-15);
}

TEST(Parameterize, ChartPolygonSpacesCornersByArcLength) {
  // a coarse quad with sides of lengths 1, 3, 1, 3 (straight corner distances, no chains)
  PolyMesh c;
  c.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 3, 0), Vec3(0, 3, 0)};
  c.faces = {{0, 1, 2, 3}};
  c.face_edges = {{-1, -1, -1, -1}};
  const auto q = chart_polygon(c, 0);
  ASSERT_EQ(q.size(), 4u);
  auto angle = [](const Vec2& a) { return std::atan2(a[1], a[0]); };
  EXPECT_NEAR(angle(q[0]), 0.0, 1e-12);
  EXPECT_NEAR(angle(q[1]), 2 * M_PI * 1.0 / 8.0, 1e-12);  // share 1/8 of the perimeter
  EXPECT_NEAR(angle(q[2]), 2 * M_PI * 4.0 / 8.0, 1e-12);
  EXPECT_NEAR(angle(q[3]), 2 * M_PI * 5.0 / 8.0 - 2 * M_PI, 1e-12);
  // equal sides: the regular polygon
  c.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const auto r = chart_polygon(c, 0);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR((r[i] - polygon_corner(4, i)).norm(), 0, 1e-12);
  // a very long side is capped at 0.4 of the circle, a very short one raised to 0.25 / k
  c.points = {Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(100, 1e-6, 0), Vec3(0, 1e-6, 0)};
  const auto s = chart_polygon(c, 0);
  for (int i = 0; i < 4; ++i) {
    double share = (angle(s[(i + 1) % 4]) - angle(s[i])) / (2 * M_PI);
    if (share < 0) share += 1;
    EXPECT_LE(share, 0.4 + 1e-12);
    EXPECT_GE(share, 0.25 / 4 - 1e-12);
  }
}

// ChartPolygon::Angles: the polygon has the region's corner angles (measured between its
// chains) and, where that closes, the chains' lengths.
TEST(Parameterize, AnglePolygonKeepsTheRegionsCornerAngles) {
  auto face = [](const std::vector<Vec3>& corners) {
    PolyMesh c;
    const int k = int(corners.size());
    c.points = corners;
    c.faces.assign(1, {});
    c.face_edges.assign(1, {});
    c.face_edge_forward.assign(1, {});
    for (int i = 0; i < k; ++i) {
      c.faces[0].push_back(i);
      c.face_edges[0].push_back(i);
      c.face_edge_forward[0].push_back(1);
      PolyMesh::Edge e;
      e.v0 = i, e.v1 = (i + 1) % k;
      for (int t = 0; t <= 4; ++t) e.chain_points.push_back(corners[i] + (corners[(i + 1) % k] - corners[i]) * (t / 4.0));
      c.edges.push_back(e);
    }
    return c;
  };
  auto interior = [](const std::vector<Vec2>& q, int i) {
    const int k = int(q.size());
    const Vec2 a = q[(i + 1) % k] - q[i], b = q[(i + k - 1) % k] - q[i];
    return std::atan2(a[0] * b[1] - a[1] * b[0], OpenMesh::dot(a, b)) * 180 / M_PI;
  };
  // a 4 x 1 rectangle (tilted in 3D): a rectangle of aspect 4, inside the unit circle
  const Vec3 ex(0.6, 0, 0.8), ey(0, 1, 0);
  const auto r = chart_polygon(face({Vec3(0, 0, 0), ex * 4, ex * 4 + ey, ey}), 0, ChartPolygon::Angles);
  ASSERT_EQ(r.size(), 4u);
  double rmax = 0;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(interior(r, i), 90, 1e-9);
    rmax = std::max(rmax, r[i].norm());
  }
  EXPECT_NEAR((r[1] - r[0]).norm() / (r[2] - r[1]).norm(), 4, 1e-9);
  EXPECT_NEAR(rmax, 1, 1e-12);
  // a 90-30-60 triangle keeps its angles and shape
  const auto t = chart_polygon(face({Vec3(0, 0, 0), Vec3(std::sqrt(3.0), 0, 0), Vec3(0, 1, 0)}), 0, ChartPolygon::Angles);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(interior(t, 0), 90, 1e-9);
  EXPECT_NEAR(interior(t, 1), 30, 1e-9);
  EXPECT_NEAR(interior(t, 2), 60, 1e-9);
  // an L-shaped hexagon: its reflex 270 degree corner is clamped to 135 degrees and the others
  // share the rest, so the polygon is convex and counter-clockwise
  const auto l = chart_polygon(face({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(1, 1, 0), Vec3(1, 2, 0), Vec3(0, 2, 0)}), 0,
                               ChartPolygon::Angles);
  ASSERT_EQ(l.size(), 6u);
  double sum = 0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(interior(l, i), 0);
    EXPECT_LE(interior(l, i), 135 + 1e-9);
    sum += interior(l, i);
  }
  EXPECT_NEAR(sum, 720, 1e-9);
  EXPECT_NEAR(interior(l, 3), 135, 1e-9);
  // more than 8 sides cannot keep every angle <= 135 degrees: the ellipse polygon
  std::vector<Vec3> round;
  for (int i = 0; i < 12; ++i) round.emplace_back(std::cos(2 * M_PI * i / 12), std::sin(2 * M_PI * i / 12), 0);
  const auto e = chart_polygon(face(round), 0, ChartPolygon::Angles), f = chart_polygon(face(round), 0, ChartPolygon::Ellipse);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(e[i], f[i]);
}

TEST(Parameterize, CubeSphereChartsAreBijectiveAndSeamless) {
  auto d = cube_sphere(12, 0.1);
  for (auto w : {ParamWeights::MeanValue, ParamWeights::Harmonic}) {
    ParameterizeParams p;
    p.weights = w;
    auto charts = parameterize(d.mesh, d.partition, d.coarse, p);
    ASSERT_EQ(charts.size(), 6u);
    std::size_t faces = 0;
    for (const auto& ch : charts) {
      expect_bijective(ch);
      faces += ch.faces.size();
      EXPECT_EQ(ch.sides, 4);
    }
    EXPECT_EQ(faces, d.mesh.num_faces());
  }
  // seamless: the two charts of every coarse edge see the same chain, reversed, with
  // complementary arc-length parameters
  auto charts = parameterize(d.mesh, d.partition, d.coarse);
  for (int e = 0; e < int(d.coarse.edges.size()); ++e) {
    std::vector<std::pair<int, int>> uses;
    for (int f = 0; f < 6; ++f)
      for (int s = 0; s < 4; ++s)
        if (d.coarse.face_edges[f][s] == e) uses.emplace_back(f, s);
    ASSERT_EQ(uses.size(), 2u);
    const auto& c0 = charts[uses[0].first].side_chain[uses[0].second];
    const auto& c1 = charts[uses[1].first].side_chain[uses[1].second];
    const auto& t0 = charts[uses[0].first].side_t[uses[0].second];
    const auto& t1 = charts[uses[1].first].side_t[uses[1].second];
    ASSERT_EQ(c0.size(), c1.size());
    for (std::size_t i = 0; i < c0.size(); ++i) {
      EXPECT_EQ(c0[i], c1[c1.size() - 1 - i]);
      EXPECT_NEAR(t0[i], 1.0 - t1[c1.size() - 1 - i], 1e-14);
    }
    // the same parameter gives the same surface point from both sides
    for (double t : {0.1, 0.37, 0.5, 0.93}) {
      const Vec3 p0 = chain_point(charts[uses[0].first], uses[0].second, t).position(d.mesh);
      const Vec3 p1 = chain_point(charts[uses[1].first], uses[1].second, 1.0 - t).position(d.mesh);
      EXPECT_LT((p0 - p1).norm(), 1e-12);
    }
  }
}

TEST(Parameterize, LocatorFindsTheTriangleOfEveryVertex) {
  auto d = cube_sphere(10, 0.05);
  auto charts = parameterize(d.mesh, d.partition, d.coarse);
  for (const auto& ch : charts) {
    ChartLocator loc(ch);
    // triangle centroids map back to their triangle's centroid
    for (std::size_t t = 0; t < ch.tris.size(); t += 7) {
      const Vec2 u = (ch.uv[ch.tris[t][0]] + ch.uv[ch.tris[t][1]] + ch.uv[ch.tris[t][2]]) / 3.0;
      const SurfacePoint sp = loc.locate(d.mesh, u);
      Vec3 c(0, 0, 0);
      for (auto v : d.mesh.mesh.fv_range(OMesh::FaceHandle(ch.faces[t]))) c += d.mesh.mesh.point(v) / 3.0;
      EXPECT_LT((sp.position(d.mesh) - c).norm(), 1e-12);
    }
  }
}

TEST(Parameterize, OpenBustAsOneRegion) {
  auto d = fixtures::single_region(fixtures::load_with_openmesh(fixtures::data_path("demosthenes_lowres.obj")));
  auto charts = parameterize(d.mesh, d.partition, d.coarse);
  ASSERT_EQ(charts.size(), 1u);
  expect_bijective(charts[0]);
  EXPECT_EQ(charts[0].vertices.size(), d.mesh.num_vertices());
}

TEST(Parameterize, RejectsRegionsThatAreNotDisks) {
  auto d = cube_sphere(6, 0.0);
  // relabel one face of region 0 as region 1: region 0 gets a hole-like notch off its chains
  auto p = d.partition;
  int moved = -1;
  double best = 1e300;
  for (int f = 0; f < int(p.labels.size()); ++f)
    if (p.labels[f] == 0) {
      // the face of region 0 nearest its middle
      Vec3 c(0, 0, 0);
      for (auto v : d.mesh.mesh.fv_range(OMesh::FaceHandle(f))) c += d.mesh.mesh.point(v) / 3.0;
      if (c[1] * c[1] + c[2] * c[2] < best) best = c[1] * c[1] + c[2] * c[2], moved = f;
    }
  p.labels[moved] = 1;
  ASSERT_GE(moved, 0);
  try {
    parameterize_region(d.mesh, p, d.coarse, 0);
    FAIL() << "accepted a region with a hole";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("coarse face 0 (region 0)"), std::string::npos) << e.what();
  }
  auto bad = d.partition;
  bad.labels.pop_back();
  EXPECT_THROW(parameterize(d.mesh, bad, d.coarse), InvalidInput);
  auto c = d.coarse;
  c.faces[2] = {c.faces[2][0], c.faces[2][1]};
  c.face_edges[2].resize(2);
  try {
    parameterize_region(d.mesh, d.partition, c, 2);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("2 corners"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace patina
