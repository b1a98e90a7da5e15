#pragma once
//! Colors of the viewer's views (docs/viewer.md): the categorical region palette with a greedy
//! coloring of the region adjacency graph, and the continuous maps (shape number green to red,
//! error heat map). No VTK here, so the coloring is testable on its own.
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/geometry/types.h"

namespace patina::viewer {

using Rgb = std::array<std::uint8_t, 3>;

//! the 12 categorical colors regions are drawn in
const std::vector<Rgb>& categorical_palette();

//! Region adjacency (regions sharing an input edge), sorted, unique, without self loops.
//! \pre labels.size() == mesh faces, labels in [0, num_regions). \throw InvalidInput otherwise
std::vector<std::vector<int>> region_adjacency(const OMesh& mesh, const std::vector<int>& labels,
                                               int num_regions);

//! One color per region. With at most 12 regions each gets its own palette color; beyond, a
//! greedy coloring (largest degree first, least-used allowed color) keeps neighbours on
//! different palette colors, and regions sharing a palette color get distinct shades so every
//! region still has its own exact RGB (up to 12 x 9 regions).
std::vector<Rgb> region_colors(const std::vector<std::vector<int>>& adjacency);

//! shape number 1 (square) -> green, (1 + max) / 2 -> yellow, >= max -> red; NaN/inf -> red
Rgb shape_color(double shape_number, double max);
//! the control points of the shape-number map over [1, max]: (value, r, g, b in [0, 1])
std::vector<std::array<double, 4>> shape_map(double max);
//! heat map over [0, max]: light gray-blue, yellow, orange, red, dark red (value, r, g, b in [0, 1])
std::vector<std::array<double, 4>> heat_map(double max);
//! unit vector -> RGB ((n + 1) / 2)
Rgb normal_color(const Vec3& n);

}  // namespace patina::viewer
