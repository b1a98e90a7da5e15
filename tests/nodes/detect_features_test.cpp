#include <gtest/gtest.h>

#include <fstream>

#include "nodes/segmentation/detect_features.h"
#include "nodes/io/load_constraints.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::fixtures;

TEST(DetectFeatures, CubeHasTwelveSharpEdgesInThreeLoopsOrCurves) {
  TriMesh m = unit_cube();
  Constraints c = detect_features(m, nullptr);
  EXPECT_EQ(c.edges.size(), 12u);  // the 6 face diagonals are flat
  for (const auto& e : c.edges) {
    EXPECT_LT(e.v0, e.v1);
    EXPECT_EQ(e.tag, Constraints::Tag::Feature);
  }
  std::size_t covered = 0;
  for (const auto& cu : c.curves) covered += cu.size() - 1;
  EXPECT_EQ(covered, 12u);  // every edge in exactly one curve
  ASSERT_EQ(c.curve_points.size(), c.curves.size());
}

TEST(DetectFeatures, GridBoundaryAndThreshold) {
  TriMesh m = flat_grid(4, 4, 4);
  Constraints c = detect_features(m, nullptr);
  EXPECT_EQ(c.edges.size(), 16u);  // flat: only the boundary
  ASSERT_EQ(c.curves.size(), 1u);  // one closed loop
  EXPECT_EQ(c.curves[0].front(), c.curves[0].back());
  DetectFeaturesParams p;
  p.include_boundary = false;
  EXPECT_TRUE(detect_features(m, nullptr, p).edges.empty());
}

TEST(DetectFeatures, FandiskSharpEdgesMatchTestSideDefinition) {
  TriMesh m = load_with_openmesh(data_path("fandisk.obj"));
  Constraints c = detect_features(m, nullptr);
  Constraints ref = sharp_edges_for_test(m, 45);
  ASSERT_EQ(c.edges.size(), ref.edges.size());
  for (std::size_t i = 0; i < c.edges.size(); ++i) {
    EXPECT_EQ(c.edges[i].v0, ref.edges[i].v0);
    EXPECT_EQ(c.edges[i].v1, ref.edges[i].v1);
  }
  EXPECT_GT(c.edges.size(), 300u);
}

TEST(DetectFeatures, ExtraIsMergedAndRejectedWhenNotAnEdge) {
  TriMesh m = flat_grid(4, 4, 4);
  Constraints extra;
  extra.edges.push_back({6, 7, Constraints::Tag::User});
  Constraints c = detect_features(m, &extra);
  EXPECT_EQ(c.edges.size(), 17u);
  extra.edges.push_back({0, 24, Constraints::Tag::User});
  try {
    detect_features(m, &extra);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("(0, 24) is not an edge"), std::string::npos) << e.what();
  }
}

TEST(LoadConstraints, VertexAndPointCurves) {
  TriMesh m = flat_grid(4, 4, 4);  // vertex id = 5 y + x
  Constraints c = parse_constraints(m, R"({"curves": [{"vertices": [0, 2]}, {"points": [[4, 0, 0.1], [4, 4, 0]]}]})", "t.json");
  // 0 -> 2 along y = 0: 2 edges; (4,0) -> (4,4): 4 edges
  EXPECT_EQ(c.edges.size(), 6u);
  for (const auto& e : c.edges) EXPECT_EQ(e.tag, Constraints::Tag::User);
  const std::string path = ::testing::TempDir() + "/curves.json";
  std::ofstream(path) << R"({"curves": [{"vertices": [0, 6, 12], "closed": false}]})";
  EXPECT_EQ(load_constraints(m, path).edges.size(), 2u);  // 0-6 and 6-12 are grid diagonals
}

TEST(LoadConstraints, RejectsBadFiles) {
  TriMesh m = flat_grid(2, 2, 2);
  auto msg = [&](const std::string& text) {
    try {
      parse_constraints(m, text, "c.json");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(msg("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(msg(R"({"curves": [{"vertices": [0, 99]}]})").find("vertex id 99 outside [0, 9)"), std::string::npos);
  EXPECT_NE(msg(R"({"curves": [{"verts": [0, 1]}]})").find("unknown key 'verts'"), std::string::npos);
  EXPECT_THROW(load_constraints(m, "/nonexistent/c.json"), IoError);
}
