#pragma once
//! Baking appearance into an atlas (report section 3.3): every texel whose center lies in a
//! chart triangle gets the input's color at that surface point (texture sampled bilinearly
//! through the input's UVs, or interpolated vertex colors); texels next to a chart get the
//! color of the nearest point of the nearest neighboring triangle (so bilinear lookups at
//! chart borders see surface colors), and the rest of the gutter is dilated so filtering
//! and mip-mapping do not bleed background into charts.
#include <cmath>
#include <vector>

#include "nodes/io/image_io.h"
#include "nodes/paint/atlas_types.h"

namespace patina {

//! Calls fn(x, y, b0, b1, b2) for every texel (x, y) (y down) whose center lies in the
//! triangle with pixel-space corners a, b, c (any orientation). Edges follow a top-left rule,
//! so texels of triangles sharing an edge are visited exactly once.
template <class Fn>
void rasterize_triangle(Vec2 a, Vec2 b, Vec2 c, int width, int height, Fn&& fn) {
  double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  if (area == 0 || !std::isfinite(area)) return;
  if (area < 0) std::swap(b, c), area = -area;
  const int x0 = std::max(0, int(std::floor(std::min({a[0], b[0], c[0]}) - 0.5)));
  const int x1 = std::min(width - 1, int(std::ceil(std::max({a[0], b[0], c[0]}) - 0.5)));
  const int y0 = std::max(0, int(std::floor(std::min({a[1], b[1], c[1]}) - 0.5)));
  const int y1 = std::min(height - 1, int(std::ceil(std::max({a[1], b[1], c[1]}) - 0.5)));
  auto edge = [](const Vec2& p, const Vec2& q, double x, double y) {
    return (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0]);
  };
  // top-left rule for a positively oriented triangle in (x right, y down) coordinates
  auto owns_zero = [](const Vec2& p, const Vec2& q) {
    const double dx = q[0] - p[0], dy = q[1] - p[1];
    return dy < 0 || (dy == 0 && dx > 0);
  };
  const bool t0 = owns_zero(b, c), t1 = owns_zero(c, a), t2 = owns_zero(a, b);
  for (int y = y0; y <= y1; ++y) {
    const double py = y + 0.5;
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5;
      const double w0 = edge(b, c, px, py), w1 = edge(c, a, px, py), w2 = edge(a, b, px, py);
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      if ((w0 == 0 && !t0) || (w1 == 0 && !t1) || (w2 == 0 && !t2)) continue;
      fn(x, y, w0 / area, w1 / area, w2 / area);
    }
  }
}

//! Per texel (row-major, y down) the face whose triangle covers its center, or -1.
std::vector<int> texel_faces(const Atlas& atlas);

struct BakeParams {
  AtlasSource source = AtlasSource::Auto;  //!< auto: texture if any, else vertex colors, else grey
  UvWrap wrap = UvWrap::Clamp;             //!< input UVs outside [0, 1]
  int dilate = -1;                         //!< gutter passes; -1 = the atlas' padding + 2
};

//! Fills atlas.image (already sized) from `mesh` (the atlas' own mesh: same faces).
//! \throw InvalidInput if the source asked for is missing or the mesh does not match.
void bake_atlas(const TriMesh& mesh, Atlas& atlas, const BakeParams& p = {});

//! Grows covered texels (covered[i] != 0) into the uncovered ones, `passes` rings.
void dilate_image(Image& image, std::vector<char> covered, int passes);

}  // namespace patina
