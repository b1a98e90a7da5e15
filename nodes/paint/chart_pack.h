#pragma once
//! Packing flattened charts into one image (report section 3.3): each chart is turned to its
//! minimum-area bounding rectangle (rotating calipers over its convex hull), the rectangles
//! (plus `padding` texels on every side) are placed by a bottom-left skyline packer that may
//! turn a rectangle by 90 degrees, largest first. All charts share one scale (texels per model
//! unit): given, or the largest for which everything fits (bisection). No two rectangles
//! overlap, so no two charts do.
//! \throw InvalidInput when a given scale does not fit, or sizes are out of range.
#include <vector>

#include "nodes/geometry/types.h"

namespace patina {

struct ChartPackParams {
  int width = 2048;              //!< image width, texels, [16, 16384]
  int height = 2048;             //!< image height, texels, [16, 16384]
  int padding = 4;               //!< free texels around each chart, [0, 64]
  double texels_per_unit = 0;    //!< common scale; 0 = the largest that fits
};

//! Where one chart goes: pixel position (x right, y up, origin bottom-left) of a chart point
//! q is  offset + scale * R * q,  R a rotation by `angle` (radians).
struct ChartPlacement {
  double angle = 0;
  Vec2 offset{0, 0};
  int x = 0, y = 0, w = 0, h = 0;  //!< its rectangle in texels, padding included
};

struct ChartPackResult {
  double texels_per_unit = 0;
  std::vector<ChartPlacement> placements;  //!< one per chart, input order
  int used_height = 0;                     //!< texels of height the skyline reached
};

//! charts: per chart the points of its layout (model units; any order, repeats allowed).
ChartPackResult pack_charts(const std::vector<std::vector<Vec2>>& charts, const ChartPackParams& p = {});

//! Convex hull (counter-clockwise, no repeated point) and the rotation angle that makes its
//! bounding rectangle smallest; exposed for tests.
std::vector<Vec2> convex_hull(std::vector<Vec2> points);
double min_area_rect_angle(const std::vector<Vec2>& hull);

}  // namespace patina
