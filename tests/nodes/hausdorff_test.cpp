#include "nodes/metrics/hausdorff.h"

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "tests/fixtures/meshes.h"

using namespace patina;

namespace {

// the fixtures' shapes as soups (vertex and triangle order kept)
TriangleSoup icosphere(int levels, double r = 1.0) { return soup_from_mesh(fixtures::icosphere(levels, r).mesh); }

// fixtures::flat_grid(n, n) at height z, each vertex's z moved by jitter * U(-1, 1)
TriangleSoup grid(int n, double z, double jitter = 0, std::uint64_t seed = 1) {
  TriangleSoup s = soup_from_mesh(fixtures::flat_grid(n, n).mesh);
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : s.points) p[2] = z + jitter * u(g);
  return s;
}

TriangleSoup load(const std::string& name) {
  return soup_from_mesh(fixtures::load_with_openmesh(fixtures::data_path(name)).mesh);
}

double brute_force_distance(const Vec3& p, const TriangleSoup& s) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : s.triangles)
    best = std::min(best, point_triangle_distance(p, s.points[f[0]], s.points[f[1]], s.points[f[2]]));
  return best;
}

double brute_force_max(const SampleSet& samples, const TriangleSoup& to) {
  double m = 0;
  for (const auto& p : samples.points) m = std::max(m, brute_force_distance(p, to));
  return m;
}

}  // namespace

TEST(PointTriangle, VoronoiRegions) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  EXPECT_DOUBLE_EQ(point_triangle_distance({0.2, 0.2, 3}, a, b, c), 3);     // face
  EXPECT_DOUBLE_EQ(point_triangle_distance({-1, -1, 0}, a, b, c), std::sqrt(2.0));  // vertex a
  EXPECT_DOUBLE_EQ(point_triangle_distance({2, 0, 0}, a, b, c), 1);         // vertex b
  EXPECT_DOUBLE_EQ(point_triangle_distance({0, 3, 0}, a, b, c), 2);         // vertex c
  EXPECT_DOUBLE_EQ(point_triangle_distance({0.5, -2, 0}, a, b, c), 2);      // edge ab
  EXPECT_DOUBLE_EQ(point_triangle_distance({-2, 0.5, 0}, a, b, c), 2);      // edge ca
  EXPECT_NEAR(point_triangle_distance({1, 1, 0}, a, b, c), std::sqrt(0.5), 1e-15);  // edge bc
  // degenerate triangle (collinear): distance to the segment
  EXPECT_DOUBLE_EQ(point_triangle_distance({0.5, 1, 0}, a, b, {0.5, 0, 0}), 1);
}

TEST(Sampling, BudgetAndDeterminism) {
  const TriangleSoup s = icosphere(3);
  const SampleSet a = metro_samples(s, 20000, 7);
  EXPECT_EQ(a.points.size(), 20000u);
  EXPECT_EQ(a.vertex_samples, s.points.size());
  EXPECT_GT(a.edge_samples, 0u);
  EXPECT_GE(a.face_samples, a.edge_samples);  // edges get at most half of the rest
  const SampleSet b = metro_samples(s, 20000, 7);
  EXPECT_EQ(a.points, b.points);
  const SampleSet c = metro_samples(s, 20000, 8);
  EXPECT_NE(a.points, c.points);
  // all samples on the (unit) polyhedron: inside the unit ball, not far below it
  for (const auto& p : a.points) {
    EXPECT_LE(p.norm(), 1 + 1e-12);
    EXPECT_GT(p.norm(), 0.95);
  }
  // fewer samples than vertices: all vertices, and still half the budget on edges and faces
  const SampleSet v = metro_samples(s, 100, 7);
  EXPECT_EQ(v.vertex_samples, s.points.size());
  EXPECT_EQ(v.edge_samples + v.face_samples, 50u);
  EXPECT_GT(v.face_samples, 0u);
}

TEST(Sampling, FaceSamplesAreAreaUniform) {
  // two triangles of area 1 and 3: 1/4 of the face samples on the first
  TriangleSoup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {10, 0, 0}, {13, 0, 0}, {10, 2, 0}};
  s.triangles = {{0, 1, 2}, {3, 4, 5}};
  const SampleSet a = metro_samples(s, 100006, 3);
  std::size_t first = 0;
  for (std::size_t i = a.vertex_samples + a.edge_samples; i < a.points.size(); ++i)
    first += a.points[i][0] < 5 ? 1 : 0;
  EXPECT_NEAR(double(first) / double(a.face_samples), 0.25, 1e-3);  // stratified: tight
}

TEST(Hausdorff, ScaledSphereKnownAnswer) {
  // P = icosphere inscribed in the sphere of radius r, B = 1.01 P (same triangulation, scaled
  // about the centre). Backward (samples on B): dist(s x, P) <= |s x - x| = 0.01 |x| <= 0.01 r,
  // with equality at the scaled vertices (the radial direction lies in P's normal cone at a
  // vertex because every point of P has |w| <= r), and vertices are always sampled. Forward
  // (samples on P): distance to the face planes of sP, at most 0.01 max_f h_f < 0.01 r. So the
  // Hausdorff distance of the discrete meshes is exactly 0.01 r.
  const double r = 2.5;
  const TriangleSoup a = icosphere(4, r);
  TriangleSoup b = a;
  for (auto& p : b.points) p *= 1.01;
  HausdorffParams hp;
  hp.samples = 50000;
  const HausdorffResult h = hausdorff(a, b, hp);
  EXPECT_NEAR(h.max, 0.01 * r, 0.005 * 0.01 * r);  // the acceptance bound: 0.5 %
  EXPECT_NEAR(h.max, 0.01 * r, 1e-12 * r);         // in fact exact
  EXPECT_NEAR(h.backward.max, 0.01 * r, 1e-12 * r);
  EXPECT_LE(h.forward.max, 0.01 * r);
  EXPECT_GT(h.forward.max, 0.0099 * r);  // the fine sphere's faces are close to the sphere
  EXPECT_GT(h.diag_a, 0.85 * 2 * r * std::sqrt(3.0));
  EXPECT_LE(h.diag_a, 2 * r * std::sqrt(3.0) * (1 + 1e-12));
  EXPECT_GT(h.diag_metro, h.diag_a);
  ASSERT_EQ(h.b_vertex_error.size(), b.points.size());
  for (double e : h.b_vertex_error) EXPECT_NEAR(e, 0.01 * r, 1e-12 * r);
}

TEST(Hausdorff, OffsetPlaneGivesOffset) {
  const double d = 0.0375;
  const TriangleSoup a = grid(20, 0.0), b = grid(13, d);  // different triangulations
  HausdorffParams hp;
  hp.samples = 20000;
  const HausdorffResult h = hausdorff(a, b, hp);
  for (const DistanceStats* s : {&h.forward, &h.backward}) {
    EXPECT_NEAR(s->max, d, 1e-14);
    EXPECT_NEAR(s->mean, d, 1e-14);
    EXPECT_NEAR(s->rms, d, 1e-14);
  }
  EXPECT_NEAR(h.max, d, 1e-14);
  EXPECT_NEAR(h.diag_a, std::sqrt(2.0), 1e-15);
  // Metro's box: union [0,1]^2 x [0,d], grown by 2 % of its diagonal on every side
  const double D = std::sqrt(2 + d * d), g = 0.02 * D;
  EXPECT_NEAR(h.diag_metro, std::sqrt(2 * (1 + 2 * g) * (1 + 2 * g) + (d + 2 * g) * (d + 2 * g)),
              1e-14);
}

TEST(Hausdorff, MaxEqualsBruteForce) {
  // bumpy grid against a differently triangulated bumpy grid, and a coarse sphere against a
  // jittered finer one: every sample's distance checked against all triangles
  struct Case {
    TriangleSoup a, b;
  };
  std::vector<Case> cases;
  cases.push_back({grid(12, 0.0, 0.05, 1), grid(9, 0.02, 0.05, 2)});
  TriangleSoup s2 = icosphere(2, 1.0);
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (auto& p : s2.points) p += Vec3(u(g), u(g), u(g));
  cases.push_back({icosphere(1, 1.05), s2});
  for (const auto& c : cases) {
    HausdorffParams hp;
    hp.samples = 4000;
    const HausdorffResult h = hausdorff(c.a, c.b, hp);
    const SampleSet sa = metro_samples(c.a, 4000, hp.seed, 0);
    const SampleSet sb = metro_samples(c.b, 4000, hp.seed, 1);
    const double fa = brute_force_max(sa, c.b), fb = brute_force_max(sb, c.a);
    EXPECT_NEAR(h.forward.max, fa, 1e-12 * fa);
    EXPECT_NEAR(h.backward.max, fb, 1e-12 * fb);
    EXPECT_NEAR(h.max, std::max(fa, fb), 1e-12 * std::max(fa, fb));
    // per-sample, not just the max
    ClosestPointIndex idx(c.b);
    const auto d = idx.distances(sa.points);
    for (std::size_t i = 0; i < sa.points.size(); ++i) {
      const double bf = brute_force_distance(sa.points[i], c.b);
      ASSERT_NEAR(d[i], bf, 1e-12 * std::max(bf, 1e-300)) << "sample " << i;
    }
  }
}

TEST(Hausdorff, BunnyAgainstPerturbedBunnyBruteForce) {
  const TriangleSoup a = load("bunny_small.obj");
  TriangleSoup b = a;
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double amp = 0.002 * referenced_bbox(a).diagonal();
  for (auto& p : b.points) p += Vec3(u(g), u(g), u(g)) * amp;
  HausdorffParams hp;
  hp.samples = 3000;
  const HausdorffResult h = hausdorff(a, b, hp);
  const double fa = brute_force_max(metro_samples(a, 3000, hp.seed, 0), b);
  const double fb = brute_force_max(metro_samples(b, 3000, hp.seed, 1), a);
  EXPECT_NEAR(h.forward.max, fa, 1e-12 * fa);
  EXPECT_NEAR(h.backward.max, fb, 1e-12 * fb);
  EXPECT_GT(h.max, 0);
  EXPECT_LT(h.max, std::sqrt(3.0) * amp);
}

TEST(Hausdorff, SameNumbersWithOneAndTwoThreads) {
  const TriangleSoup a = load("bunny_small.obj");
  TriangleSoup b = a;
  for (auto& p : b.points) p = p * 1.003 + Vec3(0.01, 0, 0);
  HausdorffParams hp;
  hp.samples = 60000;
  hp.threads = 1;
  const HausdorffResult h1 = hausdorff(a, b, hp);
  hp.threads = 2;
  const HausdorffResult h2 = hausdorff(a, b, hp);
  EXPECT_EQ(h1.max, h2.max);
  EXPECT_EQ(h1.mean, h2.mean);
  EXPECT_EQ(h1.rms, h2.rms);
  EXPECT_EQ(h1.forward.mean, h2.forward.mean);
  EXPECT_EQ(h1.backward.rms, h2.backward.rms);
  EXPECT_EQ(h1.b_vertex_error, h2.b_vertex_error);
  hp.seed = 2;  // a different seed moves the face samples
  const HausdorffResult h3 = hausdorff(a, b, hp);
  EXPECT_NE(h1.forward.mean, h3.forward.mean);
}

// The error field is two-sided: a spike of the input that the output misses shows on the
// output vertices around it (the output's own vertices all lie on the input far from it),
// and the field's maximum is the Hausdorff distance.
TEST(Hausdorff, ErrorFieldShowsWhatTheOutputMisses) {
  TriangleSoup a = grid(20, 0.0);
  const int spike = 10 * 21 + 10;  // the centre vertex, at (0.5, 0.5)
  a.points[spike][2] = 0.2;
  const TriangleSoup b = grid(8, 0.0);  // flat; its vertices lie on a except near the spike
  HausdorffParams hp;
  hp.samples = 20000;
  const HausdorffResult h = hausdorff(a, b, hp);
  EXPECT_NEAR(h.max, 0.2, 1e-12);  // the tip of the spike, a vertex sample of a
  ASSERT_EQ(h.b_vertex_error.size(), b.points.size());
  const double field_max = *std::max_element(h.b_vertex_error.begin(), h.b_vertex_error.end());
  EXPECT_EQ(field_max, h.max);
  // the vertices of b's triangle under the spike carry it; a corner far away does not
  ClosestPointIndex ib(b);
  int t = -1;
  ib.distance(Vec3(0.5, 0.5, 0.2), &t);
  ASSERT_GE(t, 0);
  for (int v : b.triangles[t]) EXPECT_GT(h.b_vertex_error[v], 0.1) << "vertex " << v;
  EXPECT_LT(h.b_vertex_error[0], 1e-12);
}

TEST(Hausdorff, RejectsBadInput) {
  TriangleSoup empty;
  const TriangleSoup s = grid(2, 0);
  try {
    hausdorff(empty, s);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("input has no faces"), std::string::npos) << e.what();
  }
  TriangleSoup bad = s;
  bad.triangles[1][2] = 99;
  try {
    hausdorff(s, bad);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("refers to vertex 99"), std::string::npos) << e.what();
  }
  HausdorffParams hp;
  hp.samples = 0;
  EXPECT_THROW(hausdorff(s, s, hp), InvalidInput);
  TriangleSoup nan = s;
  nan.points[0][1] = std::nan("");
  EXPECT_THROW(hausdorff(s, nan), InvalidInput);
}

// ---------------------------------------------------------------------------------------
// certified bounds

namespace {

// the bracket [lower, upper] holds `exact` and is at most `rel` of it wide
void expect_bracket(double lower, double upper, double exact, double rel, const char* what) {
  EXPECT_LE(lower, exact * (1 + 1e-12)) << what;
  EXPECT_GE(upper, exact * (1 - 1e-12)) << what;
  EXPECT_LE(upper - lower, rel * exact) << what << ": [" << lower << ", " << upper << "]";
}

// a grid of [x0, x1] x [0, 1] at height z
TriangleSoup strip(double x0, double x1, int nx, int ny, double z) {
  TriangleSoup s = grid(1, 0);
  s.points.clear();
  s.triangles.clear();
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) s.points.push_back({x0 + (x1 - x0) * i / nx, double(j) / ny, z});
  auto id = [nx](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

TriangleSoup concat(const TriangleSoup& a, const TriangleSoup& b) {
  TriangleSoup s = a;
  const int off = int(a.points.size());
  s.points.insert(s.points.end(), b.points.begin(), b.points.end());
  for (auto t : b.triangles) s.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  return s;
}

}  // namespace

TEST(CertifiedHausdorff, ScaledSphereIsBracketed) {
  // The construction of ScaledSphereKnownAnswer: P and 1.01 P with the same triangulation,
  // two-sided distance exactly 0.01 r (reached at the scaled vertices, backward).
  const double r = 2.5;
  const TriangleSoup a = icosphere(3, r);
  TriangleSoup b = a;
  for (auto& p : b.points) p *= 1.01;
  HausdorffParams hp;
  hp.samples = 5000;
  const HausdorffResult h = hausdorff(a, b, hp);
  ASSERT_TRUE(h.certified);
  expect_bracket(h.max_lower, h.max_upper, 0.01 * r, 0.01, "two-sided");
  expect_bracket(h.backward_bound.lower, h.backward_bound.upper, 0.01 * r, 0.01, "backward");
  // forward: sup over P of d(., 1.01 P) < 0.01 r, and its bound may not exceed the two-sided one
  EXPECT_LE(h.forward_bound.lower, h.forward_bound.upper);
  EXPECT_LE(h.forward_bound.upper, h.max_upper);
  EXPECT_TRUE(h.forward_bound.converged && h.backward_bound.converged);
}

TEST(CertifiedHausdorff, BumpedPlaneIsBracketed) {
  // A: the flat unit square (13 x 13 grid); B: an 8 x 8 grid with one interior vertex raised
  // by h. The apex is h from the plane of A and projects inside it; every other point of B is
  // closer (B lies between z = 0 and z = h), and every point of A is within h of B (the point
  // under it at most h below B's tent): the distance is exactly h, reached at the apex.
  const double hgt = 0.07;
  const TriangleSoup a = grid(13, 0.0);
  TriangleSoup b = grid(8, 0.0);
  b.points[4 * 9 + 3][2] = hgt;  // vertex (3/8, 4/8)
  HausdorffParams hp;
  hp.samples = 2000;
  const HausdorffResult h = hausdorff(a, b, hp);
  expect_bracket(h.max_lower, h.max_upper, hgt, 0.01, "two-sided");
  expect_bracket(h.backward_bound.lower, h.backward_bound.upper, hgt, 0.01, "backward");
  EXPECT_LE(h.forward_bound.upper, hgt * 1.01);
  EXPECT_NEAR(h.backward_bound.lower_at[0], 3.0 / 8, 1e-12);
  EXPECT_NEAR(h.backward_bound.lower_at[1], 4.0 / 8, 1e-12);
}

TEST(CertifiedHausdorff, SpikeOfTheInputIsBracketed) {
  // A spike of the input (height 0.3 over a 20 x 20 grid) that the flat output misses: the
  // forward distance is exactly the spike's height, at its tip.
  TriangleSoup a = grid(20, 0.0);
  a.points[10 * 21 + 7][2] = 0.3;
  const TriangleSoup b = grid(6, 0.0);
  HausdorffParams hp;
  hp.samples = 3000;
  const HausdorffResult h = hausdorff(a, b, hp);
  expect_bracket(h.forward_bound.lower, h.forward_bound.upper, 0.3, 0.01, "forward");
  expect_bracket(h.max_lower, h.max_upper, 0.3, 0.01, "two-sided");
  EXPECT_LE(h.backward_bound.upper, h.max_upper);
}

TEST(CertifiedHausdorff, MaximumBetweenTheSamplesIsFound) {
  // B = the unit square with the strip 0.4 < x < 0.6 cut out; A = the whole square on a 7 x 7
  // grid (no vertex on x = 0.5). The forward distance is 0.1, reached on the line x = 0.5,
  // which no vertex sample touches: the lower bound has to come from the refinement.
  const TriangleSoup a = grid(7, 0.0);
  const TriangleSoup b = concat(strip(0.0, 0.4, 4, 5, 0.0), strip(0.6, 1.0, 4, 5, 0.0));
  HausdorffParams hp;
  hp.samples = 100;
  const HausdorffResult h = hausdorff(a, b, hp);
  EXPECT_LT(h.forward.max, 0.099);  // the samples miss it
  expect_bracket(h.forward_bound.lower, h.forward_bound.upper, 0.1, 0.01, "forward");
  EXPECT_NEAR(h.forward_bound.lower_at[0], 0.5, 0.002);
  // B lies in A's plane, inside it: its direction is 0, proven only below the two-sided bound
  EXPECT_LT(h.backward_bound.lower, 1e-14);
  EXPECT_LE(h.backward_bound.upper, h.max_upper);
}

TEST(CertifiedHausdorff, UpperBoundsEveryBruteForceDistance) {
  // jittered meshes with different triangulations; dense random points on each side, their
  // exact distance by brute force over all triangles of the other side
  struct Case {
    TriangleSoup a, b;
  };
  std::vector<Case> cases;
  cases.push_back({grid(9, 0.0, 0.04, 3), grid(6, 0.01, 0.04, 4)});
  TriangleSoup s2 = icosphere(2, 1.0);
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (auto& p : s2.points) p += Vec3(u(g), u(g), u(g));
  cases.push_back({icosphere(1, 1.03), s2});
  for (const auto& c : cases) {
    HausdorffParams hp;
    hp.samples = 500;
    const HausdorffResult h = hausdorff(c.a, c.b, hp);
    ASSERT_TRUE(h.certified);
    const std::pair<const TriangleSoup*, const TriangleSoup*> dirs[2] = {{&c.a, &c.b}, {&c.b, &c.a}};
    const DirectedBound* bounds[2] = {&h.forward_bound, &h.backward_bound};
    EXPECT_LE(h.max_upper - h.max_lower, 0.01 * h.max_lower);
    for (int k = 0; k < 2; ++k) {
      const DirectedBound& bd = *bounds[k];
      EXPECT_LE(bd.lower, bd.upper);
      EXPECT_LE(bd.upper, h.max_upper);
      EXPECT_LE(bd.upper - bd.lower, 0.01 * bd.lower);  // per direction (the default)
      // the lower bound is a real distance at a point of the source
      EXPECT_NEAR(brute_force_distance(bd.lower_at, *dirs[k].second), bd.lower, 1e-9);
      EXPECT_LT(brute_force_distance(bd.lower_at, *dirs[k].first), 1e-12);
      std::mt19937_64 rg(100 + k);
      const TriangleSoup& s = *dirs[k].first;
      double worst = 0;
      for (int i = 0; i < 20000; ++i) {
        const auto& f = s.triangles[rg() % s.triangles.size()];
        const double r1 = std::sqrt(double(rg() >> 11) * 0x1.0p-53), r2 = double(rg() >> 11) * 0x1.0p-53;
        const Vec3 p = s.points[f[0]] * (1 - r1) + s.points[f[1]] * (r1 * (1 - r2)) + s.points[f[2]] * (r1 * r2);
        worst = std::max(worst, brute_force_distance(p, *dirs[k].second));
      }
      EXPECT_LE(worst, bd.upper) << "direction " << k;
      EXPECT_GE(worst, 0.9 * bd.lower) << "direction " << k;  // the points get close to it
    }
  }
}

TEST(CertifiedHausdorff, SameBoundsWithOneAndTwoThreads) {
  const TriangleSoup a = load("bunny_small.obj");
  TriangleSoup b = a;
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double amp = 0.003 * referenced_bbox(a).diagonal();
  for (auto& p : b.points) p += Vec3(u(g), u(g), u(g)) * amp;
  HausdorffParams hp;
  hp.samples = 20000;
  hp.threads = 1;
  const HausdorffResult h1 = hausdorff(a, b, hp);
  hp.threads = 2;
  const HausdorffResult h2 = hausdorff(a, b, hp);
  for (auto [x, y] : {std::pair{&h1.forward_bound, &h2.forward_bound}, {&h1.backward_bound, &h2.backward_bound}}) {
    EXPECT_EQ(x->lower, y->lower);
    EXPECT_EQ(x->upper, y->upper);
    EXPECT_EQ(x->lower_at, y->lower_at);
    EXPECT_EQ(x->upper_triangle, y->upper_triangle);
    EXPECT_EQ(x->splits, y->splits);
    EXPECT_EQ(x->cuts, y->cuts);
    EXPECT_EQ(x->queries, y->queries);
  }
  EXPECT_LE(h1.max_lower, h1.max_upper);
  EXPECT_GE(h1.max_lower, h1.max);  // the samples' maximum is where the lower bound starts
}

TEST(CertifiedHausdorff, PerDirectionBracketsEachDirection) {
  // jittered grids with different triangulations: both directions are > 0 and differ
  const TriangleSoup a = grid(9, 0.0, 0.04, 3), b = grid(6, 0.01, 0.04, 4);
  HausdorffParams hp;
  hp.samples = 500;
  hp.per_direction = true;
  const HausdorffResult h = hausdorff(a, b, hp);
  for (const DirectedBound* d : {&h.forward_bound, &h.backward_bound}) {
    EXPECT_GT(d->lower, 0.0);
    EXPECT_LE(d->lower, d->upper);
    EXPECT_LE(d->upper - d->lower, 0.01 * d->lower);
  }
  hp.per_direction = false;  // two-sided only: the brackets still overlap (both within 1 %)
  const HausdorffResult g = hausdorff(a, b, hp);
  EXPECT_LE(std::max(h.max_lower, g.max_lower), std::min(h.max_upper, g.max_upper));
}
