#include <cmath>
#include <limits>

#include "nodes/geometry/domain.h"
#include "nodes/metrics/shape_number.h"

namespace patina {

double quad_shape_number(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3 p[4] = {p0, p1, p2, p3};
  // Newell normal: the quad's orientation, so that a reflex (concave) corner, whose
  // triangle turns the other way, scores +inf like a degenerate one.
  Vec3 n(0, 0, 0);
  for (int i = 0; i < 4; ++i) n += OpenMesh::cross(p[i], p[(i + 1) % 4]);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = p[(i + 1) % 4] - p[i];  // p_j - p_i
    const Vec3 b = p[(i + 3) % 4] - p[i];  // p_j+2 - p_i
    const Vec3 c = OpenMesh::cross(a, b);
    const double twice_area = c.norm();
    const double len2 = a.sqrnorm() + b.sqrnorm();
    if (!(twice_area > 1e-14 * len2) || OpenMesh::dot(c, n) <= 0) return kInf;
    sum += len2 / twice_area;
  }
  return sum / 8.0;  // mean of the four K, halved
}

}  // namespace patina
