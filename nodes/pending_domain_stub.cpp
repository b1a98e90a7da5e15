// TEMPORARY (metrics branch): lets `patina` link until the domain module's
// nodes/shape_number.cpp lands; DELETE THIS FILE when merging the domain branch.
// It throws rather than returning a made-up number.
#include <stdexcept>

#include "nodes/domain.h"

namespace patina {
double quad_shape_number(const Vec3&, const Vec3&, const Vec3&, const Vec3&) {
  throw std::logic_error("quad_shape_number: not linked yet (pending the domain merge)");
}
}  // namespace patina
