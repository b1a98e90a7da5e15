#pragma once
//! The multiresolution Catmull-Clark surface of the shape path (report section 3.4):
//! control meshes M_H0 .. M_H(L-1), each the Catmull-Clark refinement of the one above
//! plus detail vectors stored in local frames. The resample issue owns everything beyond
//! the fields below; other modules (metrics, viewer) read only these.
#include <array>
#include <vector>

#include "nodes/types.h"

namespace patina {

struct MultiresSurface : TypedValue<MultiresSurface> {
  static constexpr const char* kTypeName = "MultiresSurface";
  struct Level {
    std::vector<Vec3> points;               //!< control points of this level
    std::vector<std::array<int, 4>> faces;  //!< quads, counter-clockwise seen from outside
  };
  std::vector<Level> levels;  //!< levels[0] = M_H0, levels.back() = finest (lies on the input)
  //! details[l] for l >= 1: per vertex of level l, the detail vector in the local frame
  //! (tangent u, tangent v, normal) of the refined level l-1; details[0] is empty
  std::vector<std::vector<Vec3>> details;
  std::vector<std::array<int, 2>> creases;  //!< level-0 sharp edges (vertex id pairs)
  std::vector<Vec3> finest_colors;          //!< empty or per finest-level vertex
};

}  // namespace patina
