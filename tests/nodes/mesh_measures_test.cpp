#include "nodes/metrics/mesh_measures.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "framework/errors.h"

using namespace patina;

namespace {

// unit cube [0,1]^3 as 6 outward quads (counter-clockwise seen from outside)
std::vector<Vec3> cube_points(Vec3 offset = {0, 0, 0}) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.push_back(Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) + offset);
  return p;
}
const std::vector<std::array<int, 4>> kCubeQuads = {
    {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

std::vector<std::array<int, 4>> grid_quads(int n) {
  std::vector<std::array<int, 4>> q;
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) q.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return q;
}

std::set<std::array<int, 3>> canonical(const std::array<std::array<int, 3>, 2>& tt) {
  std::set<std::array<int, 3>> s;
  for (auto t : tt) {
    // rotate so the smallest id comes first (keeps orientation)
    while (t[0] != std::min({t[0], t[1], t[2]})) t = {t[1], t[2], t[0]};
    s.insert(t);
  }
  return s;
}
std::set<std::array<int, 3>> reversed(std::set<std::array<int, 3>> s) {
  std::set<std::array<int, 3>> r;
  for (auto t : s) {
    t = {t[0], t[2], t[1]};
    r.insert(t);
  }
  return r;
}

}  // namespace

TEST(Volume, UnitCubeIsOne) {
  const TriangleSoup s = soup_from_quads(cube_points(), kCubeQuads);
  const VolumeResult v = closed_volume(s);
  ASSERT_TRUE(v.check.closed) << v.check.reason;
  ASSERT_TRUE(v.volume);
  EXPECT_NEAR(*v.volume, 1.0, 1e-15);
  // far from the origin: the bbox-centred formula keeps it exact
  const TriangleSoup far = soup_from_quads(cube_points({1e6, -3e6, 2e6}), kCubeQuads);
  EXPECT_NEAR(*closed_volume(far).volume, 1.0, 1e-9);
  // inside out: negative
  TriangleSoup flipped = s;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(signed_volume(flipped), -1.0, 1e-15);
}

TEST(Volume, ScaledCubeAndDeterminism) {
  std::vector<Vec3> p = cube_points();
  for (auto& x : p) x = Vec3(2 * x[0], 3 * x[1], 0.5 * x[2]);
  const TriangleSoup s = soup_from_quads(p, kCubeQuads);
  EXPECT_NEAR(*closed_volume(s).volume, 3.0, 1e-15);
}

TEST(Volume, OpenAndBrokenMeshesAreNotClosed) {
  TriangleSoup s = soup_from_quads(cube_points(), kCubeQuads);
  TriangleSoup open = s;
  open.triangles.pop_back();
  VolumeResult v = closed_volume(open);
  EXPECT_FALSE(v.volume);
  EXPECT_EQ(v.check.boundary_edges, 3u);
  EXPECT_EQ(v.check.reason, "not closed: 3 boundary edges");

  TriangleSoup mis = s;
  std::swap(mis.triangles[0][1], mis.triangles[0][2]);
  v = closed_volume(mis);
  EXPECT_FALSE(v.volume);
  EXPECT_EQ(v.check.misoriented_edges, 3u);
  EXPECT_NE(v.check.reason.find("inconsistently oriented"), std::string::npos);

  TriangleSoup nm = s;
  nm.triangles.push_back(s.triangles[0]);
  nm.triangles.push_back({s.triangles[0][0], s.triangles[0][2], s.triangles[0][1]});
  v = closed_volume(nm);
  EXPECT_FALSE(v.volume);
  EXPECT_EQ(v.check.nonmanifold_edges, 3u);

  EXPECT_FALSE(closed_volume(TriangleSoup{}).volume);
  EXPECT_EQ(closed_volume(TriangleSoup{}).check.reason, "not closed: no faces");
}

TEST(Volume, RejectsBadIds) {
  TriangleSoup s = soup_from_quads(cube_points(), kCubeQuads);
  s.triangles[4][1] = 8;
  try {
    closed_volume(s);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 4 refers to vertex 8 but there are only 8"),
              std::string::npos)
        << e.what();
  }
}

TEST(SplitQuad, ValidThenShorterDiagonalIndependentOfStartAndOrientation) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  int nonconvex = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (auto& x : p) x += Vec3(u(g), u(g), u(g));
    std::array<int, 4> q = {0, 1, 2, 3};
    const auto ref = canonical(split_quad(q, p));
    auto nrm = [&](int a, int b, int c) { return OpenMesh::cross(p[b] - p[a], p[c] - p[a]); };
    const bool ok02 = OpenMesh::dot(nrm(0, 1, 2), nrm(0, 2, 3)) > 0;
    const bool ok13 = OpenMesh::dot(nrm(0, 1, 3), nrm(1, 2, 3)) > 0;
    nonconvex += ok02 != ok13;
    // the diagonal whose triangles face the same way, else the shorter one
    const bool d02 = ok02 != ok13 ? ok02 : (p[0] - p[2]).sqrnorm() < (p[1] - p[3]).sqrnorm();
    for (const auto& t : ref) {
      const bool has02 = std::count(t.begin(), t.end(), 0) && std::count(t.begin(), t.end(), 2);
      const bool has13 = std::count(t.begin(), t.end(), 1) && std::count(t.begin(), t.end(), 3);
      EXPECT_TRUE(d02 ? has02 : has13);
    }
    for (int r = 0; r < 4; ++r) {
      const std::array<int, 4> rot = {q[r], q[(r + 1) % 4], q[(r + 2) % 4], q[(r + 3) % 4]};
      EXPECT_EQ(canonical(split_quad(rot, p)), ref);
      const std::array<int, 4> rev = {rot[0], rot[3], rot[2], rot[1]};
      EXPECT_EQ(canonical(split_quad(rev, p)), reversed(ref));
    }
  }
  EXPECT_GT(nonconvex, 0);  // the random quads include non-convex ones
  // a dart (reflex corner 3): the shorter diagonal 0-2 runs outside it, so 1-3 is taken
  const std::vector<Vec3> dart = {{-1, 0, 0}, {0, 3, 0}, {1, 0, 0}, {0, 0.5, 0}};
  for (const auto& t : split_quad({0, 3, 2, 1}, dart)) {
    EXPECT_TRUE(std::count(t.begin(), t.end(), 1) && std::count(t.begin(), t.end(), 3));
    EXPECT_GT(OpenMesh::cross(dart[t[1]] - dart[t[0]], dart[t[2]] - dart[t[0]])[2], 0);  // both kept counter-clockwise
  }
  // exact tie (a square): the diagonal through the smallest vertex id
  const std::vector<Vec3> sq = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}};
  for (const std::array<int, 4>& q : {std::array<int, 4>{1, 2, 3, 0}, {2, 3, 0, 1}, {3, 2, 1, 0}}) {
    for (const auto& t : split_quad(q, sq)) EXPECT_TRUE(std::count(t.begin(), t.end(), 0));
  }
  EXPECT_THROW(split_quad({0, 1, 2, 7}, sq), InvalidInput);
}

TEST(Bbox, MetroDiagonal) {
  TriangleSoup a = soup_from_quads(cube_points(), kCubeQuads);
  TriangleSoup b = soup_from_quads(cube_points({1, 0, 0}), kCubeQuads);  // union 2 x 1 x 1
  EXPECT_NEAR(referenced_bbox(a).diagonal(), std::sqrt(3.0), 1e-15);
  const double D = std::sqrt(6.0), g = 0.02 * D;
  EXPECT_NEAR(metro_diagonal(a, b),
              std::sqrt((2 + 2 * g) * (2 + 2 * g) + 2 * (1 + 2 * g) * (1 + 2 * g)), 1e-14);
  // unreferenced points do not count
  a.points.push_back({100, 100, 100});
  EXPECT_NEAR(referenced_bbox(a).diagonal(), std::sqrt(3.0), 1e-15);
}

TEST(Histogram, ShapeNumberBins) {
  const std::vector<double> v = {1.0,  0.9999999, 1.05, 1.1, 1.2, 1.3, 1.49, 1.5,
                                 1.99, 2.5,       3.0,  7.0, std::numeric_limits<double>::infinity(),
                                 std::nan("")};
  const Histogram h = shape_number_histogram(v);
  EXPECT_EQ(h.bins, (std::vector<std::string>{"[1,1.1)", "[1.1,1.25)", "[1.25,1.5)", "[1.5,2)",
                                              "[2,3)", "[3,inf]"}));
  EXPECT_EQ(h.counts, (std::vector<long long>{3, 2, 2, 2, 1, 4}));
  EXPECT_EQ(std::accumulate(h.counts.begin(), h.counts.end(), 0LL), (long long)v.size());
  const auto j = h.to_json();
  EXPECT_EQ(j["bins"].size(), j["counts"].size());
  const auto st = shape_number_stats({1.0, 2.0, 3.0, std::numeric_limits<double>::infinity()});
  EXPECT_DOUBLE_EQ(st["mean"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(st["median"].get<double>(), 2.5);
  EXPECT_TRUE(st["max"].is_null());
  EXPECT_EQ(st["degenerate"].get<int>(), 1);
}

TEST(Histogram, ValenceOfGridAndCube) {
  const int n = 5;
  const auto q = grid_quads(n);
  const std::size_t nv = (n + 1) * (n + 1);
  const ValenceHistogram h = valence_histogram(nv, q);
  EXPECT_EQ(h.valences, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(h.counts, (std::vector<long long>{4, 4 * (n - 1), (n - 1) * (n - 1)}));
  EXPECT_EQ(h.boundary, (std::vector<long long>{4, 4 * (n - 1), 0}));
  EXPECT_EQ(h.interior, (std::vector<long long>{0, 0, (n - 1) * (n - 1)}));
  EXPECT_EQ(std::accumulate(h.counts.begin(), h.counts.end(), 0LL), (long long)nv);

  const ValenceHistogram c = valence_histogram(8, kCubeQuads);
  EXPECT_EQ(c.valences, (std::vector<int>{3}));
  EXPECT_EQ(c.counts, (std::vector<long long>{8}));
  EXPECT_EQ(c.interior, (std::vector<long long>{8}));

  // an unused vertex is counted with valence 0: counts still sum to #V
  const ValenceHistogram u = valence_histogram(9, kCubeQuads);
  EXPECT_EQ(u.valences.front(), 0);
  EXPECT_EQ(std::accumulate(u.counts.begin(), u.counts.end(), 0LL), 9);
  const auto j = u.to_json();
  EXPECT_EQ(j["bins"][0], "0");
  EXPECT_THROW(valence_histogram(7, kCubeQuads), InvalidInput);
}
