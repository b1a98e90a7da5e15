#include "viewer/palette.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "framework/errors.h"

namespace patina::viewer {

const std::vector<Rgb>& categorical_palette() {
  // Tableau 10 with its gray swapped for cyan, plus olive and deep blue: medium saturation,
  // so shading stays readable and no color reads as the neutral background.
  static const std::vector<Rgb> palette = {
      {78, 121, 167}, {242, 142, 43}, {225, 87, 89},  {118, 183, 178},
      {89, 161, 79},  {237, 201, 72}, {176, 122, 161}, {255, 157, 167},
      {156, 117, 95}, {23, 190, 207}, {188, 189, 34}, {52, 78, 160}};
  return palette;
}

std::vector<std::vector<int>> region_adjacency(const OMesh& mesh, const std::vector<int>& labels,
                                               int num_regions) {
  if (labels.size() != mesh.n_faces()) {
    throw InvalidInput("viewer: partition has " + std::to_string(labels.size()) +
                       " face labels but the mesh has " + std::to_string(mesh.n_faces()) +
                       " faces; pass the mesh the partition was computed on");
  }
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (labels[f] < 0 || labels[f] >= num_regions) {
      throw InvalidInput("viewer: face " + std::to_string(f) + " has region label " +
                         std::to_string(labels[f]) + ", outside [0, " +
                         std::to_string(num_regions) + ")");
    }
  }
  std::vector<std::vector<int>> adj(num_regions);
  for (auto eh : mesh.edges()) {
    auto h0 = mesh.halfedge_handle(eh, 0), h1 = mesh.halfedge_handle(eh, 1);
    auto f0 = mesh.face_handle(h0), f1 = mesh.face_handle(h1);
    if (!f0.is_valid() || !f1.is_valid()) continue;
    int a = labels[f0.idx()], b = labels[f1.idx()];
    if (a == b) continue;
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  for (auto& n : adj) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return adj;
}

namespace {

Rgb shade(const Rgb& c, int variant) {
  // variant 0 is the palette color; odd variants darken, even ones lighten, in growing steps
  if (variant <= 0) return c;
  static const double darken[] = {0.78, 0.6, 0.45, 0.33};
  static const double lighten[] = {0.3, 0.5, 0.65, 0.78};
  int step = (variant - 1) / 2 % 4;
  Rgb out;
  for (int k = 0; k < 3; ++k) {
    double v = variant % 2 == 1 ? c[k] * darken[step] : c[k] + (255 - c[k]) * lighten[step];
    out[k] = static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
  }
  return out;
}

}  // namespace

std::vector<Rgb> region_colors(const std::vector<std::vector<int>>& adjacency) {
  const auto& palette = categorical_palette();
  const int n = static_cast<int>(adjacency.size());
  const int m = static_cast<int>(palette.size());
  std::vector<Rgb> colors(n);
  if (n <= m) {
    for (int r = 0; r < n; ++r) colors[r] = palette[r];
    return colors;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return adjacency[a].size() > adjacency[b].size();
  });
  std::vector<int> color_of(n, -1), uses(m, 0);
  for (int r : order) {
    std::vector<int> conflicts(m, 0);
    for (int nb : adjacency[r]) {
      if (color_of[nb] >= 0) ++conflicts[color_of[nb]];
    }
    int best = 0;
    for (int c = 1; c < m; ++c) {
      if (std::tie(conflicts[c], uses[c]) < std::tie(conflicts[best], uses[best])) best = c;
    }
    color_of[r] = best;
    colors[r] = shade(palette[best], uses[best] % 9);
    ++uses[best];
  }
  return colors;
}

std::vector<std::array<double, 4>> shape_map(double max) {
  max = std::max(max, 1.0 + 1e-6);
  return {{1.0, 0.10, 0.66, 0.20}, {0.5 * (1.0 + max), 0.96, 0.84, 0.15}, {max, 0.84, 0.12, 0.10}};
}

std::vector<std::array<double, 4>> heat_map(double max) {
  // starts light so the shape stays readable where the error is small
  max = std::max(max, 1e-300);
  return {{0.0, 0.88, 0.90, 0.95},        {0.25 * max, 0.99, 0.87, 0.42},
          {0.5 * max, 0.98, 0.58, 0.18},  {0.75 * max, 0.86, 0.22, 0.12},
          {max, 0.50, 0.02, 0.15}};
}

namespace {
Rgb interpolate(const std::vector<std::array<double, 4>>& map, double v) {
  auto to_rgb = [](const std::array<double, 4>& p) {
    return Rgb{static_cast<std::uint8_t>(std::lround(p[1] * 255)),
               static_cast<std::uint8_t>(std::lround(p[2] * 255)),
               static_cast<std::uint8_t>(std::lround(p[3] * 255))};
  };
  if (!(v > map.front()[0])) return to_rgb(map.front());
  for (std::size_t i = 1; i < map.size(); ++i) {
    if (v <= map[i][0]) {
      double t = (v - map[i - 1][0]) / (map[i][0] - map[i - 1][0]);
      std::array<double, 4> p{};
      for (int k = 1; k < 4; ++k) p[k] = (1 - t) * map[i - 1][k] + t * map[i][k];
      return to_rgb(p);
    }
  }
  return to_rgb(map.back());
}
}  // namespace

Rgb shape_color(double shape_number, double max) {
  if (std::isnan(shape_number)) shape_number = max;
  return interpolate(shape_map(max), shape_number);
}

Rgb normal_color(const Vec3& n) {
  Rgb c;
  for (int k = 0; k < 3; ++k) {
    double v = std::isfinite(n[k]) ? 0.5 * (std::clamp(n[k], -1.0, 1.0) + 1.0) : 0.5;
    c[k] = static_cast<std::uint8_t>(std::lround(v * 255));
  }
  return c;
}

}  // namespace patina::viewer
