#include <algorithm>

#include <gtest/gtest.h>

#include <set>

#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "tests/fixtures/meshes.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::fixtures;

namespace {
Partition uniform(const TriMesh& m, std::vector<int> labels) {
  Partition p;
  p.labels = std::move(labels);
  p.num_regions = 0;
  for (int l : p.labels) p.num_regions = std::max(p.num_regions, l + 1);
  p.regions.resize(p.num_regions);
  for (int l : p.labels) ++p.regions[l].faces;
  return p;
}
std::string rep_dump(const CleanupResult& r) { return r.report().data["failures"].dump(); }
std::set<int> flagged(const std::vector<std::string>& fails) {
  std::set<int> s;
  for (const auto& f : fails) s.insert(std::stoi(f.substr(7)));  // "region N..."
  return s;
}
}  // namespace

TEST(Cleanup, FlatQuadrantsPassUnchanged) {
  TriMesh m = flat_grid(8, 8, 8);
  std::vector<int> lab(m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    const Vec3 c = m.mesh.calc_face_centroid(OMesh::FaceHandle(f));
    lab[f] = (c[0] > 4) + 2 * (c[1] > 4);
  }
  CleanupParams no_merge;
  no_merge.merge_back = false;
  CleanupResult r = cleanup(m, uniform(m, lab), nullptr, no_merge);
  EXPECT_EQ(r.partition.num_regions, 4);
  EXPECT_EQ(r.failing, 0);
  EXPECT_EQ(r.rounds, 0);
  EXPECT_EQ(r.partition.labels, lab);
  // merge-back joins two quadrants (the union is a passing rectangle); the whole square would
  // have no corners, so at least two regions stay
  CleanupResult merged = cleanup(m, uniform(m, lab), nullptr);
  EXPECT_EQ(merged.failing, 0);
  EXPECT_GE(merged.partition.num_regions, 2);
  EXPECT_LT(merged.partition.num_regions, 4);
}

namespace {
// faces with two edges on the border to one other region, around an apex inside that region
// (min_bend_deg > 0: only those whose third edge is bent by at least that much)
int teeth(const TriMesh& m, const std::vector<int>& lab, double min_bend_deg = 0) {
  int n = 0;
  for (auto fh : m.mesh.faces()) {
    const int a = lab[fh.idx()];
    int other = -1, borders = 0, same = 0;
    OMesh::HalfedgeHandle own;
    for (auto h : m.mesh.fh_range(fh)) {
      const auto g = m.mesh.opposite_face_handle(h);
      if (!g.is_valid()) { borders = -9; break; }
      if (lab[g.idx()] == a) { ++same, own = h; continue; }
      if (other >= 0 && lab[g.idx()] != other) { borders = -9; break; }
      other = lab[g.idx()], ++borders;
    }
    if (borders != 2 || same != 1) continue;
    if (min_bend_deg > 0) {
      const Vec3 n0 = m.mesh.calc_face_normal(fh), n1 = m.mesh.calc_face_normal(m.mesh.opposite_face_handle(own));
      if (OpenMesh::dot(n0, n1) > std::cos(min_bend_deg * M_PI / 180)) continue;
    }
    const auto apex = m.mesh.to_vertex_handle(m.mesh.next_halfedge_handle(own));
    if (m.mesh.is_boundary(apex)) continue;
    bool inside = true;
    for (auto g : m.mesh.vf_range(apex)) inside = inside && (g == fh || lab[g.idx()] == other);
    n += inside;
  }
  return n;
}
}  // namespace

TEST(Cleanup, SmoothBordersMovesTeethAcross) {
  TriMesh m = flat_grid(8, 8, 8);
  std::vector<int> quadrants(m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    const Vec3 c = m.mesh.calc_face_centroid(OMesh::FaceHandle(f));
    quadrants[f] = (c[0] > 4) + 2 * (c[1] > 4);
  }
  // the triangles of region 1 (x > 4, y < 4) that touch the border x = 4 with an edge, and of
  // region 2 touching y = 4: moved across, each one sticks into its old region as a tooth
  std::vector<int> lab = quadrants;
  int moved = 0;
  for (auto fh : m.mesh.faces()) {
    const Vec3 c = m.mesh.calc_face_centroid(fh);
    bool on_x4 = false, on_y4 = false;
    for (auto h : m.mesh.fh_range(fh)) {
      const Vec3 a = m.mesh.point(m.mesh.from_vertex_handle(h)), b = m.mesh.point(m.mesh.to_vertex_handle(h));
      on_x4 = on_x4 || (a[0] == 4 && b[0] == 4);
      on_y4 = on_y4 || (a[1] == 4 && b[1] == 4);
    }
    const int f = fh.idx();
    if (quadrants[f] == 1 && on_x4 && c[1] > 1 && c[1] < 2) lab[f] = 0, ++moved;
    if (quadrants[f] == 2 && on_y4 && c[0] > 1 && c[0] < 2) lab[f] = 0, ++moved;
  }
  ASSERT_GE(moved, 2);
  ASSERT_EQ(teeth(m, lab), moved);
  CleanupParams p;
  p.merge_back = false;
  p.smooth_borders = 5;
  CleanupResult r = cleanup(m, uniform(m, lab), nullptr, p);
  EXPECT_EQ(r.failing, 0) << rep_dump(r);
  EXPECT_EQ(r.partition.labels, quadrants);
  EXPECT_EQ(teeth(m, r.partition.labels), 0);
  // off: the teeth stay (they are too small for R3 to see)
  p.smooth_borders = 0;
  EXPECT_EQ(teeth(m, cleanup(m, uniform(m, lab), nullptr, p).partition.labels), moved);
}

TEST(Cleanup, SmoothBordersKeepsTheInvariantsOnAScan) {
  TriMesh m = load_with_openmesh(data_path("demosthenes_lowres.obj"));
  Partition pn = normal_cvt(m, smoothed_normals_for_test(m), nullptr);
  Partition ps = spatial_cvt(m, sample_regions(m, pn, nullptr), pn, nullptr);
  CleanupParams p0, p1, p2;
  p0.tooth_deg = p1.tooth_deg = p2.tooth_deg = 0;  // the in-round smoothing alone
  p1.smooth_borders = p2.smooth_borders = 5;
  p1.threads = 1;
  p2.threads = 2;
  const CleanupResult r0 = cleanup(m, ps, nullptr, p0), r = cleanup(m, ps, nullptr, p1);
  EXPECT_EQ(r.partition.labels, cleanup(m, ps, nullptr, p2).partition.labels);
  EXPECT_TRUE(check_labels(m, r.partition).empty());
  EXPECT_TRUE(check_connected(m, r.partition, nullptr).empty());
  EXPECT_EQ(r.failing, 0) << rep_dump(r);
  const int before = teeth(m, r0.partition.labels), after = teeth(m, r.partition.labels);
  EXPECT_LT(after, before / 4);
}

TEST(Cleanup, BentTeethMoveAcrossAndEveryRegionStillPasses) {
  TriMesh m = load_with_openmesh(data_path("demosthenes_lowres.obj"));
  Partition pn = normal_cvt(m, smoothed_normals_for_test(m), nullptr);
  Partition ps = spatial_cvt(m, sample_regions(m, pn, nullptr), pn, nullptr);
  CleanupParams off, on1, on2;
  off.tooth_deg = 0;
  on1.threads = 1;
  on2.threads = 2;
  const CleanupResult r0 = cleanup(m, ps, nullptr, off), r = cleanup(m, ps, nullptr, on1);
  EXPECT_EQ(r.partition.labels, cleanup(m, ps, nullptr, on2).partition.labels);
  EXPECT_EQ(r0.teeth, 0);
  EXPECT_GT(r.teeth, 0);
  EXPECT_EQ(r.failing, 0) << rep_dump(r);
  EXPECT_TRUE(check_labels(m, r.partition).empty());
  EXPECT_TRUE(check_connected(m, r.partition, nullptr).empty());
  // the same regions, fewer teeth; the test-side checkers agree that all pass
  EXPECT_EQ(r.partition.num_regions, r0.partition.num_regions);
  const int before = teeth(m, r0.partition.labels, 10), after = teeth(m, r.partition.labels, 10);
  EXPECT_LT(after, before / 2);
  const RegionRules rr = rules_of(on1);
  for (const auto& v : {check_R1(m, r.partition, rr), check_R2(m, r.partition), check_R3(m, r.partition, nullptr, rr)})
    EXPECT_TRUE(v.empty()) << v.front();
}

TEST(Cleanup, AnnulusAndSinglePolygonRegionsAreSplit) {
  TriMesh m = flat_grid(9, 9, 9);
  std::vector<int> lab(m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    const Vec3 c = m.mesh.calc_face_centroid(OMesh::FaceHandle(f));
    lab[f] = (c[0] > 3 && c[0] < 6 && c[1] > 3 && c[1] < 6) ? 1 : 0;  // ring around a square
  }
  auto before = check_regions(m, uniform(m, lab), nullptr);
  EXPECT_FALSE(before[0].r2);  // annulus: 2 boundary loops
  EXPECT_FALSE(before[1].r3);  // the inner square touches only the ring: no corners
  CleanupResult r = cleanup(m, uniform(m, lab), nullptr);
  EXPECT_EQ(r.failing, 0) << r.report().data.dump();
  EXPECT_GT(r.partition.num_regions, 2);
  const RegionRules rr = rules_of({});
  EXPECT_TRUE(check_R1(m, r.partition, rr).empty());
  EXPECT_TRUE(check_R2(m, r.partition).empty());
  EXPECT_TRUE(check_R3(m, r.partition, nullptr, rr).empty());
  EXPECT_TRUE(check_connected(m, r.partition, nullptr).empty());
}

TEST(Cleanup, BunnySmallNeverPassesSilently) {
  TriMesh m = load_with_openmesh(data_path("bunny_small.obj"));
  Partition pn = normal_cvt(m, smoothed_normals_for_test(m), nullptr);
  Partition ps = spatial_cvt(m, sample_regions(m, pn, nullptr), pn, nullptr);
  CleanupParams p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  CleanupResult r = cleanup(m, ps, nullptr, p1);
  EXPECT_EQ(r.partition.labels, cleanup(m, ps, nullptr, p2).partition.labels);
  const auto& q = r.partition;
  EXPECT_TRUE(check_labels(m, q).empty());
  EXPECT_TRUE(check_connected(m, q, nullptr).empty());
  std::set<int> reported;
  for (int i = 0; i < q.num_regions; ++i)
    if (!r.status[i].ok()) reported.insert(i);
  const RegionRules rr = rules_of(p1);
  std::set<int> test_side;
  for (const auto& v : {check_R1(m, q, rr), check_R2(m, q), check_R3(m, q, nullptr, rr)})
    for (int i : flagged(v)) test_side.insert(i);
  for (int i : test_side) EXPECT_TRUE(reported.count(i)) << "region " << i << " fails the test-side check but cleanup passed it";
  EXPECT_EQ(int(reported.size()), r.failing);
  EXPECT_EQ(r.failing, 0) << rep_dump(r);
  const auto rep = r.report().data;
  EXPECT_EQ(rep["failures"].size(), std::size_t(r.failing));
  EXPECT_EQ(rep["table"].size(), std::size_t(q.num_regions));
}

TEST(Cleanup, MergeBackJoinsOverSplitRegions) {
  // a flat 12 x 12 grid cut into 36 blocks of 2 x 2 squares: every block passes, unions do too
  TriMesh m = flat_grid(12, 12, 12);
  std::vector<int> lab(m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    const Vec3 c = m.mesh.calc_face_centroid(OMesh::FaceHandle(f));
    lab[f] = int(c[0] / 2) + 6 * int(c[1] / 2);
  }
  CleanupParams off;
  off.merge_back = false;
  CleanupResult kept = cleanup(m, uniform(m, lab), nullptr, off);
  EXPECT_EQ(kept.partition.num_regions, 36);
  EXPECT_EQ(kept.merges, 0);
  CleanupResult r = cleanup(m, uniform(m, lab), nullptr);
  EXPECT_EQ(r.failing, 0) << rep_dump(r);
  EXPECT_GT(r.merges, 0);
  EXPECT_LT(r.partition.num_regions, 36);
  EXPECT_EQ(r.partition.num_regions + r.merges, 36);
  const RegionRules rr = rules_of({});
  EXPECT_TRUE(check_R1(m, r.partition, rr).empty());
  EXPECT_TRUE(check_R2(m, r.partition).empty());
  EXPECT_TRUE(check_R3(m, r.partition, nullptr, rr).empty());
  EXPECT_TRUE(check_connected(m, r.partition, nullptr).empty());
  // different parents are never merged while they pass
  Partition two = uniform(m, lab);
  for (int l = 0; l < two.num_regions; ++l) two.regions[l].parent = l;
  EXPECT_EQ(cleanup(m, two, nullptr).partition.num_regions, 36);
  CleanupParams across;
  across.merge_across_parents = true;
  const CleanupResult x = cleanup(m, two, nullptr, across);
  EXPECT_LT(x.partition.num_regions, 36);
  EXPECT_EQ(x.failing, 0);
}

TEST(Cleanup, PlaneToleranceInMeanEdgesMatchesTheChecker) {
  // a 4 x 4 grid whose middle vertex is raised by 0.8: half the height range (0.4) is above
  // 5 % of the box diagonal but below half a mean edge length
  TriMesh m = flat_grid(4, 4, 4);
  m.mesh.set_point(OMesh::VertexHandle(2 * 5 + 2), Vec3(2, 2, 0.8));
  m.mesh.update_face_normals();
  const Partition one = uniform(m, std::vector<int>(m.num_faces(), 0));
  for (double edges : {0.0, 0.5}) {
    CleanupParams p;
    p.plane_tol_edges = edges;
    const bool node = check_regions(m, one, nullptr, p)[0].r1;
    const bool test_side = check_R1(m, one, rules_of(p)).empty();
    EXPECT_EQ(node, edges > 0) << edges;
    EXPECT_EQ(test_side, node) << edges;
  }
}

TEST(Cleanup, RejectsBadParameters) {
  TriMesh m = flat_grid(2, 2, 2);
  Partition p = uniform(m, std::vector<int>(m.num_faces(), 0));
  auto rejected = [&](const CleanupParams& bad, const std::string& names) {
    try {
      cleanup(m, p, nullptr, bad);
      ADD_FAILURE() << "accepted, expected an error naming " << names;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  CleanupParams bad;
  bad.plane_tol_rel = 0;
  rejected(bad, "plane_tol_rel must be in [1e-06, 1], got 0");
  CleanupParams nan;
  nan.boundary_c = std::nan("");
  rejected(nan, "boundary_c must be a finite number");
  CleanupParams neg;
  neg.convex_tol_edges = -1;
  rejected(neg, "convex_tol_edges");
  CleanupParams big;
  big.max_quad_area_ratio = -2;
  rejected(big, "max_quad_area_ratio");
  CleanupParams tooth;
  tooth.tooth_deg = 200;
  rejected(tooth, "tooth_deg");
  tooth.tooth_deg = 10;
  tooth.smooth_borders = -1;
  rejected(tooth, "smooth_borders");
  p.labels[0] = 5;
  EXPECT_THROW(cleanup(m, p, nullptr), InvalidInput);
}

// R4: no region of the result has more area per M_H0 quad than max_quad_area_ratio x the
// median over the input regions; without the rule the same partition has such regions.
TEST(Cleanup, SizeRuleBoundsTheAreaPerM_H0Quad) {
  TriMesh m = load_with_openmesh(data_path("bunny_small.obj"));
  Partition pn = normal_cvt(m, smoothed_normals_for_test(m), nullptr);
  Partition ps = spatial_cvt(m, sample_regions(m, pn, nullptr), pn, nullptr);
  auto quads_of = [](int k) { return k % 2 == 0 ? 2 * (k - 2) : 2 * k - 3; };
  CleanupParams off;
  off.max_quad_area_ratio = 0;
  std::vector<double> in;
  for (const auto& s : check_regions(m, ps, nullptr, off))
    if (s.corners >= 3) in.push_back(s.area / quads_of(s.corners));
  ASSERT_FALSE(in.empty());
  std::nth_element(in.begin(), in.begin() + in.size() / 2, in.end());
  const double median = in[in.size() / 2];
  auto largest = [&](const CleanupResult& r) {
    double a = 0;
    for (const auto& s : r.status)
      if (s.corners >= 3) a = std::max(a, s.area / quads_of(s.corners));
    return a;
  };
  CleanupParams on;
  on.max_quad_area_ratio = 1.5;
  const CleanupResult without = cleanup(m, ps, nullptr, off), with = cleanup(m, ps, nullptr, on);
  EXPECT_GT(largest(without), 1.5 * median);
  EXPECT_EQ(with.failing, 0) << rep_dump(with);
  EXPECT_LE(largest(with), 1.5 * median * (1 + 1e-12));
  EXPECT_GT(with.partition.num_regions, without.partition.num_regions);
  for (const auto& s : with.status) EXPECT_TRUE(s.r4) << s.reason;
}

// A triangle enclosed by constraint edges with two corners (two of its three neighbours are
// one region) cannot be merged or split; R3 judges it on the polygon extract builds, with a
// third corner inserted on its longer chain. The test-side checker implements that rule on
// its own: without the constraints the same triangle fails with "only 2 corners".
TEST(CleanupRules, EnclosedTwoCornerTriangleIsJudgedOnExtractsPolygon) {
  const patina::TriMesh m = patina::fixtures::flat_grid(4, 4);
  // square (1,1) is faces 10 and 11; face 10 = (1,1),(2,1),(2,2) per the fixture's diagonal
  const auto vid = [](int i, int j) { return j * 5 + i; };
  std::set<int> tv;
  for (auto v : m.mesh.fv_range(OMesh::FaceHandle(10))) tv.insert(v.idx());
  ASSERT_EQ(tv, (std::set<int>{vid(1, 1), vid(2, 1), vid(2, 2)}));
  patina::Partition p;
  p.labels.assign(m.mesh.n_faces(), 1);  // A: everything else
  p.labels[10] = 0;                      // T
  p.labels[11] = 2;                      // B: across T's diagonal
  p.num_regions = 3;
  patina::Constraints c;
  for (auto [a, b] : {std::pair{vid(1, 1), vid(2, 1)}, std::pair{vid(2, 1), vid(2, 2)}, std::pair{vid(1, 1), vid(2, 2)}})
    c.edges.push_back({std::min(a, b), std::max(a, b), patina::Constraints::Tag::User});
  std::sort(c.edges.begin(), c.edges.end(),
            [](const auto& x, const auto& y) { return std::pair{x.v0, x.v1} < std::pair{y.v0, y.v1}; });
  patina::fixtures::RegionRules rules;
  auto mentions_t = [](const std::vector<std::string>& fails) {
    for (const auto& f : fails)
      if (f.rfind("region 0:", 0) == 0) return true;
    return false;
  };
  const auto without = patina::fixtures::check_R3(m, p, nullptr, rules);
  ASSERT_TRUE(mentions_t(without)) << "T has two corners and free edges: it must fail";
  bool two_corners = false;
  for (const auto& f : without) two_corners |= f == "region 0: R3 only 2 corners";
  EXPECT_TRUE(two_corners);
  const auto with = patina::fixtures::check_R3(m, p, &c, rules);
  EXPECT_FALSE(mentions_t(with)) << (with.empty() ? "" : with.front());
}

// With no split rounds, the annulus and the square inside it reach the last resort unchanged:
// both are dissolved into single faces and regrown into regions that pass, and the rest of the
// partition (two regions that pass) is left as it is.
TEST(Cleanup, LastResortDissolvesAndRegrowsWhatTheRoundsLeftFailing) {
  TriMesh m = flat_grid(12, 12, 12);
  std::vector<int> lab(m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    const Vec3 c = m.mesh.calc_face_centroid(OMesh::FaceHandle(f));
    if (c[0] > 8) lab[f] = c[1] > 6 ? 2 : 3;  // two rectangles that pass
    else lab[f] = (c[0] > 3 && c[0] < 5 && c[1] > 5 && c[1] < 7) ? 1 : 0;  // a square in a ring
  }
  auto before = check_regions(m, uniform(m, lab), nullptr);
  ASSERT_FALSE(before[0].r2);
  ASSERT_FALSE(before[1].r3);
  ASSERT_TRUE(before[2].ok() && before[3].ok());
  CleanupParams p;
  p.max_rounds = 0;
  p.max_quad_area_ratio = 0;
  CleanupResult r = cleanup(m, uniform(m, lab), nullptr, p);
  EXPECT_EQ(r.failing, 0) << rep_dump(r);
  EXPECT_GT(r.dissolved, 0);
  EXPECT_GE(r.dissolve_passes, 1);
  const RegionRules rr = rules_of(p);
  for (const auto& v : {check_R1(m, r.partition, rr), check_R2(m, r.partition),
                        check_R3(m, r.partition, nullptr, rr), check_connected(m, r.partition, nullptr)})
    EXPECT_TRUE(v.empty()) << v.size() << " failures, first: " << v.front();
  // the passing rectangles keep their faces together
  for (int keep : {2, 3}) {
    std::set<int> labels;
    for (int f = 0; f < int(m.num_faces()); ++f)
      if (lab[f] == keep) labels.insert(r.partition.labels[f]);
    EXPECT_EQ(labels.size(), 1u) << "rectangle " << keep;
  }
  EXPECT_EQ(r.report().data["dissolved"].get<int>(), r.dissolved);
}
