#include "nodes/paint/chart_pack.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "framework/errors.h"

namespace patina {

namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

Vec2 rotate(const Vec2& q, double c, double s) { return Vec2(c * q[0] - s * q[1], s * q[0] + c * q[1]); }

struct Box {
  double w = 0, h = 0;  //!< model units, after rotation by angle
  double angle = 0;
  Vec2 lo{0, 0};        //!< min corner after rotation
};

// Bottom-left skyline packer (Jylanki, "A thousand ways to pack the bin", 2010).
class Skyline {
 public:
  Skyline(int width, int height) : width_(width), height_(height) { nodes_.push_back({0, 0, width}); }
  // finds the lowest position for a w x h rectangle; returns false if none
  bool place(int w, int h, bool allow_turn, int& out_x, int& out_y, bool& turned) {
    int best_top = std::numeric_limits<int>::max(), best_x = 0, best_y = 0, best_node = -1;
    bool best_turn = false;
    for (int turn = 0; turn < (allow_turn && w != h ? 2 : 1); ++turn) {
      const int rw = turn ? h : w, rh = turn ? w : h;
      for (int i = 0; i < int(nodes_.size()); ++i) {
        int y;
        if (!fits(i, rw, rh, y)) continue;
        if (y + rh < best_top || (y + rh == best_top && nodes_[i].x < best_x)) {
          best_top = y + rh, best_x = nodes_[i].x, best_y = y, best_node = i, best_turn = turn;
        }
      }
    }
    if (best_node < 0) return false;
    const int rw = best_turn ? h : w, rh = best_turn ? w : h;
    insert(best_node, best_x, best_y + rh, rw);
    out_x = best_x, out_y = best_y, turned = best_turn;
    max_top_ = std::max(max_top_, best_top);
    return true;
  }
  int top() const { return max_top_; }

 private:
  struct Node {
    int x, y, w;
  };
  bool fits(int i, int w, int h, int& y) const {
    int x = nodes_[i].x;
    if (x + w > width_) return false;
    int left = w;
    y = nodes_[i].y;
    while (left > 0) {
      if (i >= int(nodes_.size())) return false;
      y = std::max(y, nodes_[i].y);
      if (y + h > height_) return false;
      left -= nodes_[i].w;
      ++i;
    }
    return true;
  }
  void insert(int i, int x, int y, int w) {
    nodes_.insert(nodes_.begin() + i, Node{x, y, w});
    for (std::size_t j = i + 1; j < nodes_.size();) {
      Node& prev = nodes_[j - 1];
      if (nodes_[j].x < prev.x + prev.w) {
        int shrink = prev.x + prev.w - nodes_[j].x;
        nodes_[j].x += shrink;
        nodes_[j].w -= shrink;
        if (nodes_[j].w <= 0) {
          nodes_.erase(nodes_.begin() + j);
          continue;
        }
        break;
      }
      break;
    }
    for (std::size_t j = 0; j + 1 < nodes_.size();) {  // merge equal heights
      if (nodes_[j].y == nodes_[j + 1].y) {
        nodes_[j].w += nodes_[j + 1].w;
        nodes_.erase(nodes_.begin() + j + 1);
      } else {
        ++j;
      }
    }
  }
  int width_, height_, max_top_ = 0;
  std::vector<Node> nodes_;
};

int texels(double extent, double scale, int padding) {
  return int(std::ceil(extent * scale)) + 2 * padding + 1;
}

// Packs at `scale`; false if it does not fit.
bool try_pack(const std::vector<Box>& boxes, const std::vector<int>& order, double scale,
              const ChartPackParams& p, ChartPackResult& out) {
  Skyline sky(p.width, p.height);
  out.placements.assign(boxes.size(), {});
  for (int i : order) {
    const Box& b = boxes[i];
    const int w = texels(b.w, scale, p.padding), h = texels(b.h, scale, p.padding);
    int x, y;
    bool turned;
    if (!sky.place(w, h, true, x, y, turned)) return false;
    ChartPlacement& pl = out.placements[i];
    pl.x = x, pl.y = y;
    pl.w = turned ? h : w, pl.h = turned ? w : h;
    // chart point q -> rotate by b.angle -> minus lo -> (turn by 90 deg) -> scale -> + corner
    double angle = b.angle;
    Vec2 lo = b.lo;
    double bw = b.w;
    const double margin = p.padding + 0.5;
    if (turned) {
      // extra +90 deg: (x, y) -> (-y, x); the rotated box spans [-(lo.y+h), -lo.y] x [lo.x, lo.x+w]
      angle += M_PI / 2;
      lo = Vec2(-(b.lo[1] + b.h), b.lo[0]);
      bw = b.h;
    }
    (void)bw;
    pl.angle = angle;
    pl.offset = Vec2(x + margin, y + margin) - lo * scale;
  }
  out.texels_per_unit = scale;
  out.used_height = sky.top();
  return true;
}

}  // namespace

std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vec2> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {  // Andrew's monotone chain
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

double min_area_rect_angle(const std::vector<Vec2>& hull) {
  if (hull.size() < 3) {
    if (hull.size() == 2) {
      Vec2 e = hull[1] - hull[0];
      return -std::atan2(e[1], e[0]);
    }
    return 0;
  }
  double best_area = std::numeric_limits<double>::max(), best = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    Vec2 e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.sqrnorm() == 0) continue;
    const double angle = -std::atan2(e[1], e[0]);  // turns edge e onto the x axis
    const double c = std::cos(angle), s = std::sin(angle);
    Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& q : hull) {
      Vec2 r = rotate(q, c, s);
      lo.minimize(r), hi.maximize(r);
    }
    const double area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    if (area < best_area - 1e-12 * area) best_area = area, best = angle;
  }
  return best;
}

ChartPackResult pack_charts(const std::vector<std::vector<Vec2>>& charts, const ChartPackParams& p) {
  if (p.width < 16 || p.width > 16384 || p.height < 16 || p.height > 16384)
    throw InvalidInput("atlas: image size must be in [16, 16384] texels, got " + std::to_string(p.width) +
                       "x" + std::to_string(p.height));
  if (p.padding < 0 || p.padding > 64)
    throw InvalidInput("atlas: padding must be in [0, 64] texels, got " + std::to_string(p.padding));
  if (charts.empty()) throw InvalidInput("atlas: nothing to pack (no charts)");
  std::vector<Box> boxes(charts.size());
  double total_area = 0;
  for (std::size_t i = 0; i < charts.size(); ++i) {
    if (charts[i].empty()) throw InvalidInput("atlas: chart " + std::to_string(i) + " has no points");
    auto hull = convex_hull(charts[i]);
    Box& b = boxes[i];
    b.angle = min_area_rect_angle(hull);
    const double c = std::cos(b.angle), s = std::sin(b.angle);
    Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& q : hull) {
      Vec2 r = rotate(q, c, s);
      lo.minimize(r), hi.maximize(r);
    }
    // lay the long side horizontally: shelves of wide boxes pack better
    if (hi[1] - lo[1] > hi[0] - lo[0]) {
      b.angle += M_PI / 2;
      Vec2 lo2(-hi[1], lo[0]), hi2(-lo[1], hi[0]);
      lo = lo2, hi = hi2;
    }
    b.lo = lo;
    b.w = hi[0] - lo[0];
    b.h = hi[1] - lo[1];
    total_area += b.w * b.h;
  }
  std::vector<int> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return boxes[a].h > boxes[b].h || (boxes[a].h == boxes[b].h && boxes[a].w > boxes[b].w);
  });
  ChartPackResult result;
  if (p.texels_per_unit > 0) {
    if (!try_pack(boxes, order, p.texels_per_unit, p, result))
      throw InvalidInput("atlas: " + std::to_string(charts.size()) + " charts do not fit into " +
                         std::to_string(p.width) + "x" + std::to_string(p.height) + " at texels_per_unit " +
                         std::to_string(p.texels_per_unit) + "; lower texels_per_unit or raise the image size");
    return result;
  }
  // bisection on the scale: hi from the area bound, lo shrunk until it fits
  double hi = std::sqrt(double(p.width) * p.height / std::max(total_area, 1e-300));
  double lo = hi / 2;
  ChartPackResult candidate;
  int guard = 0;
  while (!try_pack(boxes, order, lo, p, candidate)) {
    hi = lo;
    lo /= 2;
    if (++guard > 60)
      throw InvalidInput("atlas: " + std::to_string(charts.size()) + " charts do not fit into " +
                         std::to_string(p.width) + "x" + std::to_string(p.height) +
                         " even at a vanishing scale (padding alone is too large); lower padding or raise the image size");
  }
  result = candidate;
  for (int it = 0; it < 14 && hi > lo * 1.002; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (try_pack(boxes, order, mid, p, candidate)) {
      lo = mid;
      result = candidate;
    } else {
      hi = mid;
    }
  }
  return result;
}

}  // namespace patina
