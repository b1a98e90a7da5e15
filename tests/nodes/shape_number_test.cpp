#include <cmath>
#include <limits>
#include <utility>

#include "framework/errors.h"

#include <gtest/gtest.h>

#include "nodes/geometry/domain.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/metrics/shape_number.h"

using namespace patina;

TEST(ShapeNumber, KnownAnswers) {
  EXPECT_NEAR(quad_shape_number({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), 1.0, 1e-12);
  EXPECT_NEAR(quad_shape_number({0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}), 1.25, 1e-12);
  const double s = std::sin(M_PI / 3), c = std::cos(M_PI / 3);
  EXPECT_NEAR(quad_shape_number({0, 0, 0}, {1, 0, 0}, {1 + c, s, 0}, {c, s, 0}), 1.0 / s, 1e-12);
  // scale, rotation and starting corner do not matter
  EXPECT_NEAR(quad_shape_number({0, 0, 5}, {0, 0, 3}, {0, 4, 3}, {0, 4, 5}), 1.25, 1e-12);
  EXPECT_NEAR(quad_shape_number({2, 1, 0}, {0, 1, 0}, {0, 0, 0}, {2, 0, 0}), 1.25, 1e-12);
}

TEST(ShapeNumber, SquareIsTheMinimum) {
  // any distortion of the square raises the number
  const double sq = quad_shape_number({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  EXPECT_GT(quad_shape_number({0, 0, 0}, {1, 0, 0}, {1.1, 1, 0}, {0, 1, 0}), sq);
  EXPECT_GT(quad_shape_number({0, 0, 0}, {1, 0, 0}, {1, 1, 0.3}, {0, 1, 0}), sq);
}

TEST(ShapeNumber, DegenerateAndConcaveAreInfinite) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(quad_shape_number({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}), inf);  // collinear corner
  EXPECT_EQ(quad_shape_number({0, 0, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}), inf);  // repeated point
  EXPECT_EQ(quad_shape_number({0, 0, 0}, {2, 0, 0}, {0.5, 0.5, 0}, {0, 2, 0}), inf);  // reflex corner
}

TEST(SplitPolygon, HexagonTwoQuadsHeptagonTwoQuadsOneTriangle) {
  for (int n = 3; n <= 12; ++n) {
    std::vector<Vec3> pts;
    for (int i = 0; i < n; ++i) pts.push_back(Vec3(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0));
    const auto parts = split_polygon(pts);
    int quads = 0, tris = 0;
    std::vector<int> used(n, 0);
    for (const auto& p : parts) {
      (p.size() == 4 ? quads : tris) += 1;
      EXPECT_TRUE(p.size() == 3 || p.size() == 4);
      for (int v : p) {
        ASSERT_GE(v, 0);
        ASSERT_LT(v, n);  // no Steiner points
        used[v]++;
      }
    }
    EXPECT_EQ(quads, n / 2 - 1) << n;
    EXPECT_EQ(tris, n % 2) << n;
    for (int v = 0; v < n; ++v) EXPECT_GE(used[v], 1);
  }
}

TEST(SplitPolygon, GreedyPicksTheSquarestQuad) {
  // a 2 x 1 rectangle with corners at its quarter points: hexagon whose best cut is
  // one of the two unit squares
  std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {0, 1, 0}};
  const auto parts = split_polygon(pts);
  ASSERT_EQ(parts.size(), 2u);
  for (const auto& p : parts)
    EXPECT_NEAR(quad_shape_number(pts[p[0]], pts[p[1]], pts[p[2]], pts[p[3]]), 1.0, 1e-12);
}

static std::pair<int, int> mm(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

TEST(SplitPolygon, AvoidedAndForbiddenDiagonals) {
  std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {0, 1, 0}};
  // the two squares cut along 1-4; avoiding that diagonal forces a 0-3 or 2-5 cut (worse shape)
  std::vector<std::pair<int, int>> cuts;
  auto parts = split_polygon(
      pts, [](int i, int j) { return mm(i, j) == mm(1, 4) ? 1 : 0; },
      [&](int i, int j) { cuts.push_back(mm(i, j)); });
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_NE(cuts[0], mm(1, 4));
  // avoided is still taken when it is all that is left; forbidden never
  cuts.clear();
  split_polygon(pts, [](int i, int j) { return mm(i, j) == mm(1, 4) ? 1 : -1; },
                [&](int i, int j) { cuts.push_back(mm(i, j)); });
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_EQ(cuts[0], mm(1, 4));
  EXPECT_THROW(split_polygon(pts, [](int, int) { return -1; }), InvalidInput);
}

TEST(SplitPolygon, RejectsDegenerateInput) {
  try {
    split_polygon({{0, 0, 0}, {1, 0, 0}});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("2 corners"), std::string::npos) << e.what();
  }
}
