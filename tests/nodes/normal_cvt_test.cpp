#include <gtest/gtest.h>

#include <set>

#include "nodes/segmentation/normal_cvt.h"
#include "nodes/geometry/partition_util.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::fixtures;

TEST(NormalCvt, CubeDirectionsAreUnitAndDistinct) {
  auto d = cube_directions26();
  ASSERT_EQ(d.size(), 26u);
  std::set<std::tuple<int, int, int>> seen;
  for (auto& v : d) {
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    seen.insert({int(std::lround(v[0] * 10)), int(std::lround(v[1] * 10)), int(std::lround(v[2] * 10))});
  }
  EXPECT_EQ(seen.size(), 26u);
}

TEST(NormalCvt, CubeGivesSixRegions) {
  TriMesh m = unit_cube();
  FaceField n;
  for (int f = 0; f < 12; ++f) n.values.push_back(m.mesh.normal(OMesh::FaceHandle(f)));
  NormalCvtParams p;
  p.min_region_faces = 1;
  p.min_region_fraction = 0;
  Partition pn = normal_cvt(m, n, nullptr, p);
  EXPECT_EQ(pn.num_regions, 6);
  EXPECT_TRUE(check_labels(m, pn).empty());
  EXPECT_TRUE(check_connected(m, pn, nullptr).empty());
  for (const auto& r : pn.regions) {
    EXPECT_EQ(r.faces, 2);
    EXPECT_NEAR(r.area, 1.0, 1e-12);
    EXPECT_NEAR(std::abs(r.normal[0]) + std::abs(r.normal[1]) + std::abs(r.normal[2]), 1.0, 1e-12);
  }
}

TEST(NormalCvt, BunnySmallInvariantsAndThreads) {
  TriMesh m = load_with_openmesh(data_path("bunny_small.obj"));
  FaceField n = smoothed_normals_for_test(m);
  NormalCvtParams p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  Partition a = normal_cvt(m, n, nullptr, p1), b = normal_cvt(m, n, nullptr, p2);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_TRUE(check_labels(m, a).empty());
  EXPECT_TRUE(check_connected(m, a, nullptr).empty());
  EXPECT_GE(a.num_regions, 10);
  EXPECT_LE(a.num_regions, 200);
  const int min_faces = std::max(p1.min_region_faces, int(p1.min_region_fraction * m.num_faces()));
  for (const auto& r : a.regions) EXPECT_GE(r.faces, min_faces);
}

TEST(NormalCvt, ConstraintsAreClipBoundaries) {
  TriMesh m = flat_grid(8, 8, 8);
  FaceField n;
  n.values.assign(m.num_faces(), Vec3(0, 0, 1));
  Constraints c;  // the line x = 4 across the grid
  for (int j = 0; j < 8; ++j) c.edges.push_back({j * 9 + 4, (j + 1) * 9 + 4, Constraints::Tag::User});
  NormalCvtParams p;
  p.min_region_faces = 1;
  p.min_region_fraction = 0;
  Partition pn = normal_cvt(m, n, &c, p);
  EXPECT_EQ(pn.num_regions, 2);
  EXPECT_TRUE(check_no_constraint_crossing(m, pn, &c).empty());
  EXPECT_TRUE(check_connected(m, pn, &c).empty());
}

TEST(NormalCvt, DanglingConstraintIsNotCrossed) {
  TriMesh m = flat_grid(8, 8, 8);
  FaceField n;
  n.values.assign(m.num_faces(), Vec3(0, 0, 1));
  Constraints c;  // x = 4 from y = 0 to y = 5: the faces connect around its end
  for (int j = 0; j < 5; ++j) c.edges.push_back({j * 9 + 4, (j + 1) * 9 + 4, Constraints::Tag::User});
  NormalCvtParams p;
  p.min_region_faces = 1;
  p.min_region_fraction = 0;
  Partition pn = normal_cvt(m, n, &c, p);
  EXPECT_GE(pn.num_regions, 2);
  EXPECT_TRUE(check_no_constraint_crossing(m, pn, &c).empty());
  EXPECT_TRUE(check_connected(m, pn, &c).empty());
}

TEST(NormalCvt, RejectsBadInput) {
  TriMesh m = unit_cube();
  FaceField n;
  n.values.assign(5, Vec3(0, 0, 1));
  try {
    normal_cvt(m, n, nullptr);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("5 values for 12 faces"), std::string::npos) << e.what();
  }
  n.values.assign(12, Vec3(0, 0, 1));
  n.values[3] = Vec3(NAN, 0, 0);
  EXPECT_THROW(normal_cvt(m, n, nullptr), InvalidInput);
  n.values[3] = Vec3(0, 0, 1);
  Constraints c;
  c.edges.push_back({0, 7, Constraints::Tag::User});  // a diagonal through the cube
  try {
    normal_cvt(m, n, &c);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not an edge of the mesh"), std::string::npos) << e.what();
  }
}
