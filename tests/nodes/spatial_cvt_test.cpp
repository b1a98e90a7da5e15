#include <gtest/gtest.h>

#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::fixtures;

TEST(SpatialCvt, BunnySmallRefinesPN) {
  TriMesh m = load_with_openmesh(data_path("bunny_small.obj"));
  Partition pn = normal_cvt(m, smoothed_normals_for_test(m), nullptr);
  Generators g = sample_regions(m, pn, nullptr);
  SpatialCvtParams p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  Partition ps = spatial_cvt(m, g, pn, nullptr, p1);
  EXPECT_EQ(ps.labels, spatial_cvt(m, g, pn, nullptr, p2).labels);
  EXPECT_TRUE(check_labels(m, ps).empty());
  EXPECT_TRUE(check_connected(m, ps, nullptr).empty());
  EXPECT_GE(ps.num_regions, pn.num_regions);
  // refinement: each P_S region inside its parent P_N region, unless merged across
  int outside = 0;
  for (int f = 0; f < int(m.num_faces()); ++f) outside += ps.regions[ps.labels[f]].parent != pn.labels[f];
  EXPECT_LT(outside, int(m.num_faces()) / 100);
}

TEST(SpatialCvt, GridWithTwoSeedsSplitsInHalves) {
  TriMesh m = flat_grid(10, 10, 10);
  Partition pn;
  pn.labels.assign(m.num_faces(), 0);
  pn.num_regions = 1;
  pn.regions.resize(1);
  Generators g;
  g.seeds.push_back({0, 0, Vec3(2, 5, 0)});
  g.seeds.push_back({0, 0, Vec3(8, 5, 0)});
  Partition ps = spatial_cvt(m, g, pn, nullptr);
  ASSERT_EQ(ps.num_regions, 2);
  EXPECT_EQ(ps.regions[0].faces, 100);
  EXPECT_NEAR(ps.regions[0].area, 50, 1e-9);
}

TEST(SpatialCvt, RejectsGeneratorsOfAnotherPartition) {
  TriMesh m = flat_grid(2, 2, 2);
  Partition pn;
  pn.labels.assign(m.num_faces(), 0);
  pn.num_regions = 1;
  Generators g;
  g.seeds.push_back({0, 3, Vec3(0, 0, 0)});
  try {
    spatial_cvt(m, g, pn, nullptr);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("generator 0 names region 3"), std::string::npos) << e.what();
  }
}
