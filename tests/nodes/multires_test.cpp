#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "framework/errors.h"
#include "nodes/multires/analysis.h"

namespace patina {
namespace {

struct Cube {
  std::vector<Vec3> points{{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                           {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  std::vector<std::array<int, 4>> faces{{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
};

double bbox_diag(const std::vector<Vec3>& p) {
  Vec3 lo = p[0], hi = p[0];
  for (const auto& q : p) lo.minimize(q), hi.maximize(q);
  return (hi - lo).norm();
}

// the finest level of a subdivided cube projected to a noisy sphere
std::vector<Vec3> noisy_sphere_finest(const CatmarkHierarchy& h, const Cube& c, double noise) {
  std::vector<Vec3> p = c.points;
  for (int l = 0; l + 1 < h.num_levels(); ++l) p = h.subdivide(l, p);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, noise);
  for (auto& q : p) q = q.normalized() * (1.0 + n(rng));
  return p;
}

double max_dist(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

TEST(Multires, CubeLevelCounts) {
  Cube c;
  auto h = CatmarkHierarchy::from_quads(8, c.faces, {}, 4);
  EXPECT_EQ(h.num_levels(), 4);
  EXPECT_EQ(h.num_faces(1), 24);
  EXPECT_EQ(h.num_faces(3), 6 * 64);
  EXPECT_EQ(h.num_vertices(1), 26);  // 8 + 12 + 6
  EXPECT_EQ(h.num_vertices(3), 6 * 64 + 2);  // closed genus 0: V = F + 2
  auto anc = h.face_ancestors(3);
  for (int f = 0; f < 6; ++f) EXPECT_EQ(std::count(anc.begin(), anc.end(), f), 64);
  // subdivide equals the refinement matrix
  auto r = h.refinement_matrix(0);
  auto s = h.subdivide(0, c.points);
  Eigen::MatrixXd p0(8, 3);
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k) p0(i, k) = c.points[i][k];
  Eigen::MatrixXd p1 = r * p0;
  for (int i = 0; i < r.rows(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p1(i, k), s[i][k], 1e-14);
  // known answer: the vertex point of a cube corner (valence 3) is (Q + 2R + (n-3)V)/n
  // = corner * 5/9 for the unit cube centered at the origin
  const int child = h.vertex_children(0)[6];
  EXPECT_NEAR(s[child][0], 5.0 / 9.0, 1e-14);
}

TEST(Multires, RoundTripExactOnNoisySphere) {
  Cube c;
  for (auto method : {AnalysisMethod::LeastSquares, AnalysisMethod::Restriction}) {
    auto h = CatmarkHierarchy::from_quads(8, c.faces, {}, 5);
    auto finest = noisy_sphere_finest(h, c, 0.01);
    MultiresSurface s = analyze(h, finest, c.faces, {}, method);
    ASSERT_EQ(s.levels.size(), 5u);
    const double diag = bbox_diag(finest);
    EXPECT_LT(max_dist(s.levels.back().points, finest), 1e-9 * diag);
    MultiresSurface t = s;
    for (std::size_t l = 1; l < t.levels.size(); ++l)
      std::fill(t.levels[l].points.begin(), t.levels[l].points.end(), Vec3(0, 0, 0));
    synthesize(h, t, 0);
    EXPECT_LT(max_dist(t.levels.back().points, finest), 1e-9 * diag) << int(method);
    // details are small: the detail of a smooth sphere's finest level is noise-sized
    double dmax = 0;
    for (const auto& d : s.details.back()) dmax = std::max(dmax, d.norm());
    EXPECT_LT(dmax, 0.2);
    EXPECT_TRUE(s.details[0].empty());
  }
}

TEST(Multires, LeastSquaresCoarseLevelApproximatesBetterThanRestriction) {
  Cube c;
  auto h = CatmarkHierarchy::from_quads(8, c.faces, {}, 4);
  auto finest = noisy_sphere_finest(h, c, 0.0);
  auto ls = analyze(h, finest, c.faces, {}, AnalysisMethod::LeastSquares);
  auto re = analyze(h, finest, c.faces, {}, AnalysisMethod::Restriction);
  auto norm2 = [](const MultiresSurface& s) {
    double e = 0;
    for (const auto& d : s.details.back()) e += d.sqrnorm();
    return e;
  };
  EXPECT_LT(norm2(ls), norm2(re));
}

TEST(Multires, CreasesStaySharpAndAreRefined) {
  Cube c;
  // all 12 cube edges sharp: the limit is the cube itself, edges stay straight
  std::vector<std::array<int, 2>> cr;
  for (const auto& f : c.faces)
    for (int i = 0; i < 4; ++i) cr.push_back({std::min(f[i], f[(i + 1) % 4]), std::max(f[i], f[(i + 1) % 4])});
  std::sort(cr.begin(), cr.end());
  cr.erase(std::unique(cr.begin(), cr.end()), cr.end());
  auto h = CatmarkHierarchy::from_quads(8, c.faces, cr, 3);
  EXPECT_EQ(h.creases(0).size(), 12u);
  EXPECT_EQ(h.creases(2).size(), 12u * 4);
  std::vector<Vec3> p = c.points;
  for (int l = 0; l < 2; ++l) p = h.subdivide(l, p);
  // every vertex stays on the cube surface (a face plane |x_i| = 1 for some i)
  for (const auto& q : p) {
    const double m = std::max({std::fabs(q[0]), std::fabs(q[1]), std::fabs(q[2])});
    EXPECT_NEAR(m, 1.0, 1e-12);
  }
  // corners stay put
  const auto ch0 = h.vertex_children(0);
  const auto ch1 = h.vertex_children(1);
  for (int v = 0; v < 8; ++v) EXPECT_LT((p[ch1[ch0[v]]] - c.points[v]).norm(), 1e-14);
}

TEST(Multires, OpenBoundaryFollowsBoundaryRules) {
  // a 2x2 grid of quads: the boundary corners are kept by the edge-and-corner rule
  std::vector<Vec3> pts;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) pts.emplace_back(i, j, 0.1 * i * j);
  std::vector<std::array<int, 4>> f{{0, 1, 4, 3}, {1, 2, 5, 4}, {3, 4, 7, 6}, {4, 5, 8, 7}};
  auto h = CatmarkHierarchy::from_quads(9, f, {}, 3);
  auto p1 = h.subdivide(0, pts);
  const auto ch = h.vertex_children(0);
  EXPECT_LT((p1[ch[0]] - pts[0]).norm(), 1e-14);
  EXPECT_LT((p1[ch[8]] - pts[8]).norm(), 1e-14);
  // boundary vertex 1 follows the cubic B-spline rule of the boundary curve
  EXPECT_LT((p1[ch[1]] - (pts[0] + pts[1] * 6 + pts[2]) / 8).norm(), 1e-14);
  auto p2 = h.subdivide(1, p1);
  auto s = analyze(h, p2, f, {});
  EXPECT_LT(max_dist(s.levels.back().points, p2), 1e-12);
}

TEST(Multires, FramesAreOrthonormal) {
  Cube c;
  auto h = CatmarkHierarchy::from_quads(8, c.faces, {}, 3);
  auto fr = h.frames(0, c.points);
  ASSERT_EQ(int(fr.size()), h.num_vertices(1));
  for (const auto& f : fr) {
    EXPECT_NEAR(f.u.norm(), 1, 1e-12);
    EXPECT_NEAR(f.v.norm(), 1, 1e-12);
    EXPECT_NEAR(f.n.norm(), 1, 1e-12);
    EXPECT_NEAR(OpenMesh::dot(f.u, f.n), 0, 1e-12);
    EXPECT_NEAR(OpenMesh::dot(f.v, f.n), 0, 1e-12);
  }
  // normals point outwards on the cube
  auto p1 = h.subdivide(0, c.points);
  for (std::size_t w = 0; w < fr.size(); ++w) EXPECT_GT(OpenMesh::dot(fr[w].n, p1[w]), 0);
  // degenerate points (all equal) fall back to the world frame instead of NaN
  auto fd = h.frames(0, std::vector<Vec3>(8, Vec3(1, 1, 1)));
  for (const auto& f : fd) EXPECT_TRUE(std::isfinite(f.u[0]) && std::isfinite(f.n[2]));
}

TEST(Multires, RejectsBadInput) {
  Cube c;
  try {
    auto bad = c.faces;
    bad[2][1] = 42;
    CatmarkHierarchy::from_quads(8, bad, {}, 3);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vertex id 42"), std::string::npos) << e.what();
  }
  try {
    CatmarkHierarchy::from_quads(8, c.faces, {{0, 6}}, 3);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not an edge"), std::string::npos) << e.what();
  }
  auto h = CatmarkHierarchy::from_quads(8, c.faces, {}, 3);
  EXPECT_THROW(analyze(h, std::vector<Vec3>(5), c.faces, {}), InvalidInput);
  EXPECT_THROW(CatmarkHierarchy::from_quads(8, c.faces, {}, 0), InvalidInput);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(MultiresFiles, PmrRoundTripAndRejection) {
  Cube c;
  std::vector<std::array<int, 2>> cr{{0, 1}, {1, 2}};
  auto h = CatmarkHierarchy::from_quads(8, c.faces, cr, 3);
  MultiresSurface s = analyze(h, noisy_sphere_finest(h, c, 0.01), c.faces, cr);
  s.level_colors = {std::vector<Vec3>(8, Vec3(0.1, 0.2, 0.3)), {}, {}};
  s.finest_split.assign(s.levels.back().faces.size(), 0);
  for (std::size_t f = 0; f < s.finest_split.size(); f += 3) s.finest_split[f] = 1;
  const auto dir = std::filesystem::temp_directory_path() / ("patina_multires_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string pmr = (dir / "s.pmr").string();
  write_pmr(s, pmr);
  MultiresSurface t = read_pmr(pmr);
  ASSERT_EQ(t.levels.size(), s.levels.size());
  for (std::size_t l = 0; l < s.levels.size(); ++l) {
    EXPECT_EQ(t.levels[l].points, s.levels[l].points);
    EXPECT_EQ(t.levels[l].faces, s.levels[l].faces);
    EXPECT_EQ(t.details[l], s.details[l]);
  }
  EXPECT_EQ(t.creases, s.creases);
  EXPECT_EQ(t.level_colors, s.level_colors);
  EXPECT_EQ(t.finest_split, s.finest_split);
  // the finest triangles follow finest_split: quad 0 along q1-q3, quad 1 along q0-q2
  const auto tri = level_triangles(t, 2, t.levels[2].points);
  const auto& q0 = t.levels[2].faces[0];
  const auto& q1 = t.levels[2].faces[1];
  EXPECT_EQ(tri[0], (std::array<int, 3>{q0[0], q0[1], q0[3]}));
  EXPECT_EQ(tri[1], (std::array<int, 3>{q0[1], q0[2], q0[3]}));
  EXPECT_EQ(tri[2], (std::array<int, 3>{q1[0], q1[1], q1[2]}));
  EXPECT_EQ(tri[3], (std::array<int, 3>{q1[0], q1[2], q1[3]}));
  // a diagonal other than 0 or 1 is damage
  {
    MultiresSurface bad = s;
    bad.finest_split[5] = 7;
    write_pmr(bad, pmr);
    try {
      read_pmr(pmr);
      FAIL();
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("finest quad 5 has diagonal 7"), std::string::npos) << e.what();
    }
    write_pmr(s, pmr);
  }
  // damaged files are rejected with the file name
  std::string bytes = slurp(pmr);
  { std::ofstream(pmr, std::ios::binary) << bytes.substr(0, bytes.size() / 2); }
  try {
    read_pmr(pmr);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("s.pmr"), std::string::npos) << e.what();
  }
  { std::ofstream(pmr, std::ios::binary) << "ply\nnot a pmr"; }
  try {
    read_pmr(pmr);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad magic"), std::string::npos) << e.what();
  }
  // OBJ with crease tags: 2 level-0 creases -> 8 at level 2
  const std::string obj = (dir / "l2.obj").string();
  write_level_obj(s, 2, obj);
  const std::string text = slurp(obj);
  std::size_t tags = 0, at = 0;
  while ((at = text.find("\nt crease 2/1/0 ", at)) != std::string::npos) ++tags, ++at;
  EXPECT_EQ(tags, 8u);
  std::size_t faces = 0;
  at = 0;
  while ((at = text.find("\nf ", at)) != std::string::npos) ++faces, ++at;
  EXPECT_EQ(faces, s.levels[2].faces.size());
  // PLY of the finest level and of the limit surface
  write_finest_ply(s, (dir / "f.ply").string(), false);
  write_finest_ply(s, (dir / "lim.ply").string(), true);
  EXPECT_NE(slurp((dir / "lim.ply").string()).find("element face " + std::to_string(2 * s.levels[2].faces.size())),
            std::string::npos);
  EXPECT_NE(slurp((dir / "f.ply").string()), slurp((dir / "lim.ply").string()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace patina
