#include <gtest/gtest.h>

#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/sample_regions.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::fixtures;

namespace {
struct Bunny {
  TriMesh mesh = load_with_openmesh(data_path("bunny_small.obj"));
  Partition pn = normal_cvt(mesh, smoothed_normals_for_test(mesh), nullptr);
};
const Bunny& bunny() {
  static Bunny b;
  return b;
}
}  // namespace

TEST(SampleRegions, SeedsLieInTheirRegionAndFollowAlgorithm2) {
  const auto& b = bunny();
  SampleRegionsInfo info;
  Generators g = sample_regions(b.mesh, b.pn, nullptr, {}, &info);
  std::vector<int> per(b.pn.num_regions, 0);
  for (const auto& s : g.seeds) {
    ASSERT_GE(s.face, 0);
    EXPECT_EQ(b.pn.labels[s.face], s.region);
    ++per[s.region];
  }
  for (int r = 0; r < b.pn.num_regions; ++r) {
    EXPECT_GE(per[r], 1);
    EXPECT_EQ(per[r], info.kept[r]);
    EXPECT_LE(per[r], std::max(1, b.pn.regions[r].faces / 4));
    const auto& d = info.distances[r];
    for (std::size_t i = 2; i < d.size(); ++i) EXPECT_LE(d[i], d[i - 1] + 1e-12);  // farthest-first
    // N_0 sits at the largest drop
    if (d.size() > 2) {
      double best = -1;
      int at = 0;
      for (std::size_t i = 1; i < d.size(); ++i)
        if (d[i - 1] - d[i] > best) best = d[i - 1] - d[i], at = int(i);
      EXPECT_EQ(info.kept[r], at);
    }
  }
}

TEST(SampleRegions, DeterministicFromSeedAndThreads) {
  const auto& b = bunny();
  SampleRegionsParams p1, p2, p3;
  p1.threads = 1;
  p2.threads = 2;
  p3.seed = 77;
  Generators a = sample_regions(b.mesh, b.pn, nullptr, p1), c = sample_regions(b.mesh, b.pn, nullptr, p2);
  ASSERT_EQ(a.seeds.size(), c.seeds.size());
  for (std::size_t i = 0; i < a.seeds.size(); ++i) {
    EXPECT_EQ(a.seeds[i].face, c.seeds[i].face);
    EXPECT_EQ(a.seeds[i].point, c.seeds[i].point);
  }
  Generators d = sample_regions(b.mesh, b.pn, nullptr, p3);
  bool differs = d.seeds.size() != a.seeds.size();
  for (std::size_t i = 0; !differs && i < a.seeds.size(); ++i) differs = !(a.seeds[i].point == d.seeds[i].point);
  EXPECT_TRUE(differs);
}

TEST(SampleRegions, RejectsMismatchedPartition) {
  const auto& b = bunny();
  Partition bad = b.pn;
  bad.labels.pop_back();
  try {
    sample_regions(b.mesh, bad, nullptr);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("connect a partition of the same mesh"), std::string::npos) << e.what();
  }
}
