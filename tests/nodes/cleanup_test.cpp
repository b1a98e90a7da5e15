#include <gtest/gtest.h>

#include <set>

#include "nodes/cleanup.h"
#include "nodes/normal_cvt.h"
#include "nodes/sample_regions.h"
#include "nodes/spatial_cvt.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::test;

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
RegionRules rules_of(const CleanupParams& c) {
  RegionRules r;
  r.normal_tol_deg = c.normal_tol_deg;
  r.plane_tol_rel = c.plane_tol_rel;
  r.boundary_c = c.boundary_c;
  r.convex_tol_deg = c.convex_tol_deg;
  return r;
}
std::set<int> flagged(const std::vector<std::string>& fails) {
  std::set<int> s;
  for (const auto& f : fails) s.insert(std::stoi(f.substr(7)));  // "region N..."
  return s;
}
}  // namespace

TEST(Cleanup, FlatQuadrantsPassUnchanged) {
  TriMesh m = grid_for_test(8);
  std::vector<int> lab(m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    const Vec3 c = m.mesh.calc_face_centroid(OMesh::FaceHandle(f));
    lab[f] = (c[0] > 4) + 2 * (c[1] > 4);
  }
  CleanupResult r = cleanup(m, uniform(m, lab), nullptr);
  EXPECT_EQ(r.partition.num_regions, 4);
  EXPECT_EQ(r.failing, 0);
  EXPECT_EQ(r.rounds, 0);
  EXPECT_EQ(r.partition.labels, lab);
}

TEST(Cleanup, AnnulusAndSinglePolygonRegionsAreSplit) {
  TriMesh m = grid_for_test(9);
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
  TriMesh m = load_mesh_for_test(data_path("bunny_small.obj"));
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
  EXPECT_LT(r.failing, q.num_regions / 20) << "more than 5% still failing";
  const auto rep = r.report().data;
  EXPECT_EQ(rep["failures"].size(), std::size_t(r.failing));
  EXPECT_EQ(rep["table"].size(), std::size_t(q.num_regions));
}

TEST(Cleanup, RejectsBadParameters) {
  TriMesh m = grid_for_test(2);
  Partition p = uniform(m, std::vector<int>(m.num_faces(), 0));
  CleanupParams bad;
  bad.plane_tol_rel = 0;
  try {
    cleanup(m, p, nullptr, bad);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("must be > 0"), std::string::npos) << e.what();
  }
  p.labels[0] = 5;
  EXPECT_THROW(cleanup(m, p, nullptr), InvalidInput);
}
