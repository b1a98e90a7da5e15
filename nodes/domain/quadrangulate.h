#pragma once
//! quadrangulate: M_B -> M_H0 (report section 3.4, "Resampling and multiresolution analysis",
//! first paragraph; section 4 on shape numbers). Each coarse face with 2k sides is split into
//! k-1 quads, one with 2k+1 sides into k-1 quads and a triangle, without Steiner points,
//! greedily: of the quads made of four consecutive corners of the remaining polygon, the one
//! of lowest shape number is cut off, and so on. A face with at least `fan_sides` corners
//! becomes instead a fan of quads (centre, 2i, 2i+1, 2i+2) around one new vertex at the mean of
//! its corners when that makes shorter edges (sum over the parts of area x the square of the
//! part's longest edge or diagonal); a greedy split of a round many-sided face is a ladder of
//! long thin quads. A face of 10 or more corners at least `ring_depth` mean sides deep (2 area /
//! perimeter) gets first a ring of quads along its border, between its corners and an inner
//! polygon of about 12 new vertices, and the inner polygon is split as a fan or greedily
//! (docs/domain.md, "Rings"). One Catmull-Clark step (OpenSubdiv Far,
//! boundary VTX_BOUNDARY_EDGE_ONLY, sharp coarse edges as infinitely sharp creases) then
//! gives the all-quad M_H0, with per-quad shape numbers, per-vertex valences, the coarse face
//! of each quad and the location of each vertex on M_B (for resampling; docs/domain.md).
//! \pre a valid PolyMesh (extract's output; see check_polymesh).
//! \throw InvalidInput when it is not, or when a face cannot be split without repeating an edge.
#include <functional>
#include <vector>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/domain.h"

namespace patina {

//! Defaults of `QuadrangulateParams`; names, bounds and docs are its ParamBinding
//! (quadrangulate_params() below).
struct QuadrangulateParams {
  bool creases = true;   // sharp (constraint) coarse edges become infinitely sharp creases
  int fan_sides = 6;     // faces with at least this many corners may become a fan around a centre vertex (0 = never)
  double ring_depth = 2;  // a face of 10+ corners at least this deep (2 area / perimeter, in mean side lengths) gets a ring of quads along its border (0 = never)
  int max_valence = 9;   // a cut that would raise a vertex above this valence is taken only when no other is left
};

QuadMesh quadrangulate(const PolyMesh& coarse, const QuadrangulateParams& params = {});

//! The parameters of `quadrangulate`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<QuadrangulateParams>& quadrangulate_params();
//! Node `quadrangulate`: coarse: PolyMesh -> quads: QuadMesh
NodeSpec make_quadrangulate_spec();

//! The greedy split of one polygon (corners in order) into quads (and one triangle when the
//! count is odd). `diagonal_class(i, j)`, if given, classifies a diagonal between local corners
//! i and j: 0 free, 1 avoided (taken only when every free cut is gone), -1 forbidden; the best
//! (lowest shape number) cut of the best class is taken and reported to `on_cut(i, j)`.
//! Returns local corner index lists, each in the polygon's orientation.
//! \throw InvalidInput when n < 3 or every cut is forbidden.
std::vector<std::vector<int>> split_polygon(const std::vector<Vec3>& corners,
                                            const std::function<int(int, int)>& diagonal_class = {},
                                            const std::function<void(int, int)>& on_cut = {});

}  // namespace patina
