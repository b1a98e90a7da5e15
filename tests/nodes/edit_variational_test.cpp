// The variational mode of `edit`: known answers (the discrete biharmonic bump on a flat grid
// against a dense solve of the 13-point stencil, a rigid translation of the whole net), the
// invariants (details in local frames unchanged, nothing outside the ROI's Catmull-Clark support
// moves, creases keep their bend, boundaries stay boundaries) and the refusals.
#include "tests/nodes/resample_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include <Eigen/Dense>

#include "framework/errors.h"
#include "nodes/multires/edit.h"
#include "nodes/multires/edit_session.h"
#include "nodes/multires/edit_variational.h"

namespace patina {
namespace {

// A surface with the given control net and details (zero or seeded random, in local frames).
MultiresSurface surface_from_net(const std::vector<Vec3>& pts, const std::vector<std::array<int, 4>>& quads,
                                 const std::vector<std::array<int, 2>>& creases, int levels, double detail = 0) {
  const auto h = CatmarkHierarchy::from_quads(int(pts.size()), quads, creases, levels);
  MultiresSurface s;
  s.levels.resize(levels);
  s.details.resize(levels);
  s.creases = creases;
  s.levels[0] = {pts, quads};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-detail, detail);
  for (int l = 1; l < levels; ++l) {
    s.details[l].resize(h.num_vertices(l));
    for (auto& d : s.details[l]) d = detail > 0 ? Vec3(u(rng), u(rng), u(rng)) : Vec3(0, 0, 0);
  }
  synthesize(h, s, 0);
  return s;
}

// (n+1) x (n+1) points on the unit-spaced grid in z = 0; vertex (i, j) = i + (n+1) j
MultiresSurface flat_grid(int n, int levels, double detail = 0) {
  std::vector<Vec3> pts;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) pts.emplace_back(i, j, 0);
  std::vector<std::array<int, 4>> quads;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = i + (n + 1) * j;
      quads.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return surface_from_net(pts, quads, {}, levels, detail);
}

MultiresSurface sphere_surface(int levels) {
  auto d = fixtures::cube_sphere(12, 0.08);
  ResampleParams p;
  p.levels = levels;
  return resample(d.mesh, d.partition, d.coarse, d.quads, p).surface;
}

double diagonal(const std::vector<Vec3>& pts) {
  Vec3 lo = pts[0], hi = pts[0];
  for (const auto& p : pts) lo.minimize(p), hi.maximize(p);
  return (hi - lo).norm();
}

EditParams variational(int level, std::vector<int> handles, int rings) {
  EditParams p;
  p.mode = EditMode::Variational;
  p.level = level;
  p.vertices = std::move(handles);
  p.roi_rings = rings;
  return p;
}

TEST(EditVariational, FlatGridHandleGivesTheDiscreteBiharmonicBump) {
  const int n = 16, c = 8, rings = 4;  // the ROI (|i-c|+|j-c| <= 4) and its two fixed rings stay interior
  const MultiresSurface s = flat_grid(n, 2);
  auto id = [&](int i, int j) { return i + (n + 1) * j; };
  EditParams p = variational(0, {id(c, c)}, rings);
  p.displacement = Vec3(0, 0, 1);
  const auto r = edit_surface(s, p);
  // reference: Delta_h^2 d = 0 at every free point (the 13-point stencil 20, -8, 2, 1), d = 1 at
  // the handle, 0 outside the ROI; a dense LU solve
  std::map<std::pair<int, int>, int> index;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      if (std::abs(i - c) + std::abs(j - c) <= rings && !(i == c && j == c)) index[{i, j}] = int(index.size());
  const int m = int(index.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  const std::vector<std::array<int, 3>> stencil = {{0, 0, 20},  {1, 0, -8},  {-1, 0, -8}, {0, 1, -8}, {0, -1, -8},
                                                   {1, 1, 2},   {1, -1, 2},  {-1, 1, 2},  {-1, -1, 2}, {2, 0, 1},
                                                   {-2, 0, 1},  {0, 2, 1},   {0, -2, 1}};
  for (const auto& [ij, row] : index)
    for (const auto& [di, dj, w] : stencil) {
      const std::pair<int, int> q{ij.first + di, ij.second + dj};
      if (q == std::pair<int, int>{c, c}) b[row] -= w;
      else if (auto it = index.find(q); it != index.end()) a(row, it->second) += w;
    }
  const Eigen::VectorXd x = a.fullPivLu().solve(b);
  int checked = 0;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const Vec3 d = r.surface.levels[0].points[id(i, j)] - s.levels[0].points[id(i, j)];
      const auto it = index.find({i, j});
      const double expect = (i == c && j == c) ? 1.0 : it != index.end() ? x[it->second] : 0.0;
      EXPECT_NEAR(d[2], expect, 1e-12) << "at (" << i << ", " << j << ")";
      EXPECT_EQ(d[0], 0.0);
      EXPECT_EQ(d[1], 0.0);
      checked += it != index.end();
    }
  EXPECT_EQ(checked, 40);  // the diamond of radius 4 without its centre
  // the bump is a bump: positive inside, largest at the handle's neighbours
  const double near = x[index[{c + 1, c}]], mid = x[index[{c + 2, c}]], far = x[index[{c + 3, c}]];
  EXPECT_GT(near, mid);
  EXPECT_GT(far, 0.0);
}

TEST(EditVariational, WholeNetRoiTranslatesRigidly) {
  const MultiresSurface s = sphere_surface(3);
  const int n = int(s.levels[0].points.size());
  EditParams p = variational(0, {3, 7, 20}, 0);
  for (int v = 0; v < n; ++v) p.roi.push_back(v);
  const Vec3 t(0.31, -0.12, 0.07);
  p.displacement = t;
  const auto r = edit_surface(s, p);
  for (std::size_t l = 0; l < s.levels.size(); ++l) {
    const double diag = diagonal(s.levels[l].points);
    double worst = 0;
    for (std::size_t v = 0; v < s.levels[l].points.size(); ++v)
      worst = std::max(worst, (r.surface.levels[l].points[v] - s.levels[l].points[v] - t).norm());
    EXPECT_LT(worst, 1e-12 * diag) << "level " << l;
  }
}

TEST(EditVariational, DetailsInLocalFramesAreUnchanged) {
  const MultiresSurface s = flat_grid(12, 4, 0.05);
  {  // an edit of level 0: every detail vector stays as it was
    EditParams p = variational(0, {6 + 13 * 6, 7 + 13 * 6}, 3);
    p.displacement = Vec3(0.2, 0.1, 0.8);
    p.rotate_deg = 25;
    p.rotate_axis = Vec3(1, 1, 0);
    p.scale = 1.3;
    const auto r = edit_surface(s, p);
    EXPECT_EQ(r.surface.details, s.details);
    EXPECT_NE(r.surface.levels.back().points, s.levels.back().points);
  }
  {  // an edit of level 1: the finer details stay, level 1's change at the ROI only and the
     // hierarchy stays consistent (synthesis from level 0 reproduces it)
    const auto h = hierarchy_of(s);
    EditParams p = variational(1, {300}, 4);
    p.normal_offset = 0.3;
    const auto r = edit_surface(s, p);
    for (std::size_t l = 2; l < s.details.size(); ++l) EXPECT_EQ(r.surface.details[l], s.details[l]) << "level " << l;
    const VariationalRegion region(s.levels[1], 1, {300}, RoiSpec{4, {}, {}});
    std::set<int> roi(region.roi().begin(), region.roi().end());
    int changed = 0;
    for (std::size_t v = 0; v < s.details[1].size(); ++v) {
      const bool c = r.surface.details[1][v] != s.details[1][v];
      changed += c;
      if (!roi.count(int(v))) {
        EXPECT_FALSE(c) << "level-1 detail of " << v << " outside the ROI";
      }
    }
    EXPECT_GT(changed, 0);
    MultiresSurface t = r.surface;
    synthesize(h, t, 0);
    for (std::size_t l = 0; l < t.levels.size(); ++l)
      for (std::size_t v = 0; v < t.levels[l].points.size(); ++v)
        ASSERT_LT((t.levels[l].points[v] - r.surface.levels[l].points[v]).norm(), 1e-12) << "level " << l;
  }
}

// Finest vertices inside the Catmull-Clark support of the level-0 ROI: those of the finest faces
// descending from the level-0 faces that share a vertex with a face around an ROI point.
std::vector<char> finest_support(const MultiresSurface& s, const std::vector<int>& roi) {
  const auto& q0 = s.levels[0].faces;
  std::vector<char> in_roi(s.levels[0].points.size(), 0), ring1_vert(s.levels[0].points.size(), 0);
  for (int v : roi) in_roi[v] = 1;
  for (const auto& q : q0)
    if (in_roi[q[0]] || in_roi[q[1]] || in_roi[q[2]] || in_roi[q[3]])
      for (int v : q) ring1_vert[v] = 1;
  std::vector<char> ring2(q0.size(), 0);
  for (std::size_t f = 0; f < q0.size(); ++f)
    for (int v : q0[f]) ring2[f] |= ring1_vert[v];
  const auto h = hierarchy_of(s);
  const int last = h.num_levels() - 1;
  const auto anc = h.face_ancestors(last);
  const auto fine = h.quads(last);
  std::vector<char> inside(s.levels[last].points.size(), 0);
  for (std::size_t f = 0; f < fine.size(); ++f)
    if (ring2[anc[f]])
      for (int v : fine[f]) inside[v] = 1;
  return inside;
}

void expect_only_support_moves(const MultiresSurface& s, const EditParams& p) {
  const auto r = edit_surface(s, p);
  const VariationalRegion region(s.levels[0], 0, p.vertices, RoiSpec{p.roi_rings, p.roi, p.fixed});
  ASSERT_LT(region.roi().size(), s.levels[0].points.size());
  const auto inside = finest_support(s, region.roi());
  const auto& a = s.levels.back().points;
  const auto& b = r.surface.levels.back().points;
  int moved = 0, moved_outside = 0, outside = 0;
  for (std::size_t v = 0; v < a.size(); ++v) {
    const bool m = a[v] != b[v];
    moved += m;
    outside += !inside[v];
    moved_outside += m && !inside[v];
  }
  EXPECT_GT(moved, 100);
  EXPECT_GT(outside, int(a.size()) / 4);
  EXPECT_EQ(moved_outside, 0);
}

TEST(EditVariational, NothingOutsideTheRoiSupportMovesOnTheBunny) {
  const auto& d = fixtures::shape_domain("bunny_small.obj");
  ResampleParams rp;
  rp.levels = 3;
  const MultiresSurface s = fixtures::resample_domain(d, rp).surface;
  EditParams p = variational(0, {0, 1}, 2);
  p.normal_offset = 0.02 * diagonal(s.levels[0].points);
  p.rotate_deg = 10;
  expect_only_support_moves(s, p);
}

TEST(EditVariational, NothingOutsideTheRoiSupportMovesOnTheOpenBust) {
  const auto& d = fixtures::shape_domain("demosthenes_lowres.obj", 45);
  ResampleParams rp;
  rp.levels = 3;
  const MultiresSurface s = fixtures::resample_domain(d, rp).surface;
  EditParams p = variational(0, {5}, 3);
  p.displacement = Vec3(0, 0, 0.03 * diagonal(s.levels[0].points));
  p.fixed = {};
  expect_only_support_moves(s, p);
}

// bend angle (degrees) across each finest crease edge between its two quads, keyed by edge
std::map<std::array<int, 2>, double> crease_bends(const MultiresSurface& s, const CatmarkHierarchy& h) {
  const int last = h.num_levels() - 1;
  const auto& pts = s.levels[last].points;
  std::map<std::array<int, 2>, std::vector<Vec3>> normals;
  for (const auto& c : h.creases(last)) normals[c];
  for (const auto& q : h.quads(last)) {
    const Vec3 fn = OpenMesh::cross(pts[q[2]] - pts[q[0]], pts[q[3]] - pts[q[1]]).normalized();
    for (int i = 0; i < 4; ++i) {
      std::array<int, 2> e{std::min(q[i], q[(i + 1) % 4]), std::max(q[i], q[(i + 1) % 4])};
      if (auto it = normals.find(e); it != normals.end()) it->second.push_back(fn);
    }
  }
  std::map<std::array<int, 2>, double> out;
  for (const auto& [e, n] : normals)
    if (n.size() == 2) out[e] = std::acos(std::clamp(double(OpenMesh::dot(n[0], n[1])), -1.0, 1.0)) * 180 / M_PI;
  return out;
}

TEST(EditVariational, CreasesKeepTheirBendThroughAnEdit) {
  const double feature_deg = 20;
  const auto& d = fixtures::shape_domain("fandisk.obj", feature_deg);
  ResampleParams rp;
  rp.levels = 3;
  const MultiresSurface s = fixtures::resample_domain(d, rp).surface;
  ASSERT_FALSE(s.creases.empty());
  const auto h = hierarchy_of(s);
  // a handle inside a crease curve (two crease edges), moved along its normal by a tenth of its
  // mean control edge: the finest quads beside fandisk's creases are slivers (1/25 of a control
  // edge wide), which a drag as long as a control edge can fold over the crease
  std::map<int, int> crease_valence;
  for (const auto& c : s.creases) ++crease_valence[c[0]], ++crease_valence[c[1]];
  int handle = -1;
  for (const auto& [v, k] : crease_valence)
    if (k == 2) {
      handle = v;
      break;
    }
  ASSERT_GE(handle, 0);
  double edge = 0;
  int edges = 0;
  for (const auto& q : s.levels[0].faces)
    for (int i = 0; i < 4; ++i)
      if (q[i] == handle) {
        edge += (s.levels[0].points[q[(i + 1) % 4]] - s.levels[0].points[handle]).norm();
        ++edges;
      }
  EditParams p = variational(0, {handle}, 3);
  p.normal_offset = 0.1 * edge / edges;
  const auto r = edit_surface(s, p);
  const auto before = crease_bends(s, h), after = crease_bends(r.surface, h);
  int sharp_moved = 0;
  for (const auto& [e, bend] : before) {
    const bool moved = r.surface.levels.back().points[e[0]] != s.levels.back().points[e[0]];
    if (bend < feature_deg || !moved) continue;
    ++sharp_moved;
    EXPECT_GE(after.at(e), feature_deg) << "crease edge " << e[0] << "-" << e[1] << " bent " << bend << " deg before";
  }
  EXPECT_GT(sharp_moved, 10);
}

TEST(EditVariational, BoundaryPointsStayOnTheBoundary) {
  const auto& d = fixtures::shape_domain("demosthenes_lowres.obj", 45);
  ResampleParams rp;
  rp.levels = 2;
  const MultiresSurface s = fixtures::resample_domain(d, rp).surface;
  // a handle on the open boundary of M_H0 (a vertex of an edge with one quad)
  std::map<std::array<int, 2>, int> count;
  for (const auto& q : s.levels[0].faces)
    for (int i = 0; i < 4; ++i) ++count[{std::min(q[i], q[(i + 1) % 4]), std::max(q[i], q[(i + 1) % 4])}];
  int handle = -1;
  for (const auto& [e, k] : count)
    if (k == 1) {
      handle = e[0];
      break;
    }
  ASSERT_GE(handle, 0);
  EditParams p = variational(0, {handle}, 3);
  p.displacement = Vec3(0.02, 0.03, -0.02) * diagonal(s.levels[0].points);
  const auto r = edit_surface(s, p);
  ASSERT_EQ(r.before.num_vertices(), r.after.num_vertices());
  int boundary = 0, boundary_moved = 0;
  for (auto v : r.before.mesh.vertices()) {
    const auto w = r.after.mesh.vertex_handle(v.idx());
    EXPECT_EQ(r.before.mesh.is_boundary(v), r.after.mesh.is_boundary(w)) << "finest vertex " << v.idx();
    if (r.before.mesh.is_boundary(v)) {
      ++boundary;
      boundary_moved += r.before.mesh.point(v) != r.after.mesh.point(w);
    }
  }
  EXPECT_GT(boundary, 0);
  EXPECT_GT(boundary_moved, 0);  // the edit reached the boundary, which moved along with it
}

TEST(EditVariational, RefusesAHandleOnAFixedPointAndOtherBadInput) {
  const MultiresSurface s = flat_grid(8, 2);
  auto message = [&](const EditParams& p) -> std::string {
    try {
      edit_surface(s, p);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "(no error)";
  };
  EditParams p = variational(0, {40}, 2);
  p.fixed = {40};
  EXPECT_NE(message(p).find("handle 40 of level 0 is a fixed point"), std::string::npos) << message(p);
  p = variational(0, {40}, 2);
  p.roi = {39, 41};
  EXPECT_NE(message(p).find("handle 40 of level 0 is outside the ROI"), std::string::npos) << message(p);
  p = variational(0, {}, 2);
  EXPECT_NE(message(p).find("needs handles"), std::string::npos) << message(p);
  p = variational(0, {500}, 2);
  EXPECT_NE(message(p).find("handle id 500"), std::string::npos) << message(p);
  p = variational(0, {40}, 2);
  p.use_sphere = true;
  p.radius = 1;
  EXPECT_NE(message(p).find("mode: falloff"), std::string::npos) << message(p);
  p = {};
  p.vertices = {40};
  p.rotate_deg = 30;
  EXPECT_NE(message(p).find("apply to mode: variational"), std::string::npos) << message(p);
  p = variational(0, {40}, 2);
  p.rotate_deg = 30;
  p.rotate_axis = Vec3(0, 0, 0);
  EXPECT_NE(message(p).find("rotate_axis must be a non-zero vector"), std::string::npos) << message(p);
}

TEST(EditSession, IncrementalDragsEqualTheEditNodeAndUndoRedoAreExact) {
  const MultiresSurface s = flat_grid(12, 3, 0.05);
  EditSession session(s);
  session.select(0, {84, 85}, RoiSpec{3, {}, {}});
  EditTransform t;
  t.translate = Vec3(0.1, 0, 0.5);
  t.rotate_deg = 20;
  t.rotate_axis = Vec3(0, 1, 0);
  for (double f : {0.2, 0.7, 0.4}) {  // intermediate positions of one drag
    EditTransform x = t;
    x.translate = t.translate * f;
    session.drag(x);
  }
  session.drag(t);
  session.release();
  const auto steps = session.step_params();
  ASSERT_EQ(steps.size(), 1u);
  const auto r1 = edit_surface(s, steps[0]);
  for (std::size_t l = 0; l < s.levels.size(); ++l)
    EXPECT_EQ(session.surface().levels[l].points, r1.surface.levels[l].points) << "level " << l;
  EXPECT_EQ(session.surface().details, r1.surface.details);
  // a second step on the edited surface, then undo / redo
  EditTransform t2;
  t2.normal_offset = -0.3;
  t2.scale = 0.8;
  session.drag(t2);
  session.release();
  const auto r2 = edit_surface(r1.surface, session.step_params()[1]);
  EXPECT_EQ(session.surface().levels.back().points, r2.surface.levels.back().points);
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.surface().levels.back().points, r1.surface.levels.back().points);
  ASSERT_TRUE(session.undo());
  EXPECT_EQ(session.surface().levels.back().points, s.levels.back().points);
  EXPECT_FALSE(session.undo());
  ASSERT_TRUE(session.redo());
  ASSERT_TRUE(session.redo());
  EXPECT_FALSE(session.redo());
  EXPECT_EQ(session.surface().levels.back().points, r2.surface.levels.back().points);
  EXPECT_EQ(session.step_params().size(), 2u);
  // the recomputed finest points are the ROI's support: everything else is untouched
  session.select(0, {30}, RoiSpec{1, {}, {}});
  const MultiresSurface before = session.surface();
  EditTransform t3;
  t3.translate = Vec3(0, 0, 1);
  const auto& changed = session.drag(t3);
  std::vector<char> in(before.levels.back().points.size(), 0);
  for (int v : changed) in[v] = 1;
  for (std::size_t v = 0; v < in.size(); ++v)
    if (!in[v]) {
      ASSERT_EQ(session.surface().levels.back().points[v], before.levels.back().points[v]) << v;
    }
}

TEST(EditVariational, NodeParametersReachTheKernel) {
  EditNodeParams np;
  np.mode = EditMode::Variational;
  np.vertex_ids = {4};
  np.roi_ids = {3, 4, 5};
  np.fixed_ids = {6};
  np.rotate_axis_xyz = {1, 0, 0};
  const EditParams p = edit_params_from(np);
  EXPECT_EQ(p.roi, (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(p.fixed, (std::vector<int>{6}));
  EXPECT_EQ(p.rotate_axis, Vec3(1, 0, 0));
  np.roi_ids = {1.5};
  EXPECT_THROW(edit_params_from(np), InvalidInput);
}

}  // namespace
}  // namespace patina
