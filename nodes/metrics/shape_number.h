#pragma once
//! The shape number of a quad (docs/metrics.md): how far a quad is
//! from a square, used by quadrangulate to choose splits and by metrics for the histogram H_S.
#include "nodes/geometry/types.h"

namespace patina {

//! Shape number of the quad (p0, p1, p2, p3): mean of the four corner condition numbers
//! K = (|p_j - p_i|^2 + |p_j+2 - p_i|^2) / (2 A), divided by 2, so a square scores 1.
//! Returns +inf for a degenerate corner.
double quad_shape_number(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);

}  // namespace patina
