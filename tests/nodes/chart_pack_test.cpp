#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "framework/errors.h"
#include "nodes/paint/chart_pack.h"

using namespace patina;

TEST(ChartPack, HullAndMinimumAreaRectangle) {
  std::vector<Vec2> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}};
  auto hull = convex_hull(pts);
  EXPECT_EQ(hull.size(), 4u);
  // a 4 x 1 rectangle turned by 30 degrees comes back axis-aligned
  const double t = M_PI / 6;
  std::vector<Vec2> rect;
  for (auto q : {Vec2(0, 0), Vec2(4, 0), Vec2(4, 1), Vec2(0, 1)})
    rect.emplace_back(std::cos(t) * q[0] - std::sin(t) * q[1], std::sin(t) * q[0] + std::cos(t) * q[1]);
  double a = min_area_rect_angle(convex_hull(rect));
  double r = std::fmod(std::abs(a + t), M_PI / 2);
  EXPECT_TRUE(r < 1e-9 || std::abs(r - M_PI / 2) < 1e-9) << a;
}

TEST(ChartPack, NoOverlapInsideTheImageWithPadding) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0.1, 3.0), A(0, 2 * M_PI);
  std::vector<std::vector<Vec2>> charts(300);
  double total = 0;
  for (auto& c : charts) {
    double w = U(rng), h = U(rng), th = A(rng);
    total += w * h;
    for (int k = 0; k < 12; ++k) {  // an ellipse-ish blob
      double phi = 2 * M_PI * k / 12;
      Vec2 q(0.5 * w * std::cos(phi), 0.5 * h * std::sin(phi));
      c.emplace_back(std::cos(th) * q[0] - std::sin(th) * q[1] + 10, std::sin(th) * q[0] + std::cos(th) * q[1] - 4);
    }
  }
  ChartPackParams p;
  p.width = 1024;
  p.height = 512;
  p.padding = 3;
  auto r = pack_charts(charts, p);
  ASSERT_EQ(r.placements.size(), charts.size());
  for (std::size_t i = 0; i < charts.size(); ++i) {
    const auto& a = r.placements[i];
    EXPECT_GE(a.x, 0);
    EXPECT_GE(a.y, 0);
    EXPECT_LE(a.x + a.w, p.width);
    EXPECT_LE(a.y + a.h, p.height);
    // the chart's points land inside its rectangle, padding kept
    for (const auto& q : charts[i]) {
      Vec2 px = a.offset + Vec2(std::cos(a.angle) * q[0] - std::sin(a.angle) * q[1],
                                std::sin(a.angle) * q[0] + std::cos(a.angle) * q[1]) * r.texels_per_unit;
      EXPECT_GE(px[0], a.x + p.padding - 1e-9);
      EXPECT_LE(px[0], a.x + a.w - p.padding + 1e-9);
      EXPECT_GE(px[1], a.y + p.padding - 1e-9);
      EXPECT_LE(px[1], a.y + a.h - p.padding + 1e-9);
    }
    for (std::size_t j = 0; j < i; ++j) {
      const auto& b = r.placements[j];
      const bool apart = a.x + a.w <= b.x || b.x + b.w <= a.x || a.y + a.h <= b.y || b.y + b.h <= a.y;
      EXPECT_TRUE(apart) << i << " overlaps " << j;
    }
  }
  // the scale is the largest that fits: 1 % more does not
  ChartPackParams q = p;
  q.texels_per_unit = r.texels_per_unit * 1.01;
  EXPECT_THROW(pack_charts(charts, q), InvalidInput);
  // the ellipses fill pi/4 of their boxes; rectangles should use a good share of the image
  const double used = total * r.texels_per_unit * r.texels_per_unit / (double(p.width) * p.height);
  EXPECT_GT(used, 0.5);
}

TEST(ChartPack, RejectsBadSizes) {
  std::vector<std::vector<Vec2>> charts = {{{0, 0}, {1, 0}, {0, 1}}};
  ChartPackParams p;
  p.width = 8;
  try {
    pack_charts(charts, p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("[16, 16384]"), std::string::npos);
  }
  EXPECT_THROW(pack_charts({}, {}), InvalidInput);
}
