#pragma once
//! quadrangulate: M_B -> M_H0 (report section 3.4, "Resampling and multiresolution analysis",
//! first paragraph; section 4 on shape numbers). Each coarse face with 2k sides is split into
//! k-1 quads, one with 2k+1 sides into k-1 quads and a triangle, without Steiner points,
//! greedily: of the quads made of four consecutive corners of the remaining polygon, the one
//! of lowest shape number is cut off, and so on. One Catmull-Clark step (OpenSubdiv Far,
//! boundary VTX_BOUNDARY_EDGE_ONLY, sharp coarse edges as infinitely sharp creases) then
//! gives the all-quad M_H0, with per-quad shape numbers, per-vertex valences, the coarse face
//! of each quad and the location of each vertex on M_B (for resampling; docs/domain.md).
//! \pre a valid PolyMesh (extract's output; see check_polymesh).
//! \throw InvalidInput when it is not, or when a face cannot be split without repeating an edge.
#include <functional>
#include <vector>

#include "framework/node.h"
#include "nodes/domain.h"

namespace patina {

struct QuadrangulateParams {
  bool creases = true;  // sharp (constraint) coarse edges become infinitely sharp creases
};

QuadMesh quadrangulate(const PolyMesh& coarse, const QuadrangulateParams& params = {});

//! Node `quadrangulate`: coarse: PolyMesh -> quads: QuadMesh
NodeSpec make_quadrangulate_spec();

//! The greedy split of one polygon (corners in order) into quads (and one triangle when the
//! count is odd). `allowed(i, j)`, if given, says whether a diagonal between local corners i
//! and j may be cut. Returns local corner index lists, each in the polygon's orientation.
//! \throw InvalidInput when n < 3 or no allowed diagonal exists.
std::vector<std::vector<int>> split_polygon(const std::vector<Vec3>& corners,
                                            const std::function<bool(int, int)>& allowed = {});

}  // namespace patina
