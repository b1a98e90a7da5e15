// resample: the diagonal each finest quad is split along.
#include "nodes/multires/resample_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <tbb/parallel_for.h>

#include "nodes/metrics/hausdorff.h"

namespace patina {

using resample_detail::VertexQuads;

// Each finest quad's triangles: split_quads' choice (the shorter diagonal, or the one a
// non-convex quad or an interior valence-2 corner forces), unless the quad is bent (the
// midpoints of its diagonals more than 2 `tol` apart), the midpoint of that diagonal lies more
// than `tol` off the input, and the other diagonal, with both its triangles facing the same way,
// lies nearer the input: the largest distance to the input of the diagonal's midpoint and the
// two triangles' centroids, exact closest points (`near`: an input triangle at each vertex, a
// hint that does not change the result). An input crease under the feature angle that runs
// along a finest quad's longer diagonal is then kept. A choice that would give an edge more than
// two triangles (the new diagonal is an edge of the quad mesh or another quad's chosen
// diagonal) is undone, in quad order. 0 = split along q0-q2, 1 = along q1-q3. Per-quad work in
// parallel, the undoing serial: the result does not depend on the thread count.
std::vector<std::uint8_t> choose_diagonals(const std::vector<std::array<int, 4>>& faces, const std::vector<Vec3>& pos,
                                           const std::vector<int>& near, const ClosestPointIndex& cpi, double tol) {
  const int nf = int(faces.size());
  const auto tris = split_quads(faces, pos);
  std::vector<std::uint8_t> split(nf), forced(nf, 0);
  for (int f = 0; f < nf; ++f) split[f] = tris[2 * f][2] == faces[f][2] && tris[2 * f][0] == faces[f][0] ? 0 : 1;
  {  // split_quads' forced choices: through an interior valence-2 corner
    const auto shorter = [&](int f) {
      const auto t = split_quad(faces[f], pos);
      return t[0][0] == faces[f][0] && t[0][2] == faces[f][2] ? 0 : 1;
    };
    for (int f = 0; f < nf; ++f) forced[f] = split[f] != shorter(f);
  }
  auto normal = [&](int a, int b, int c) { return OpenMesh::cross(pos[b] - pos[a], pos[c] - pos[a]); };
  // stops once above `bound`
  auto deviation = [&](const std::array<int, 4>& q, int d, double bound, int points) {
    const int a = q[d], b = q[d + 1], c = q[(d + 2) % 4], e = q[(d + 3) % 4];  // diagonal a-c
    double m = 0;
    int hint = near[a];
    int k = 0;
    for (const Vec3& x : {(pos[a] + pos[c]) * 0.5, (pos[a] + pos[b] + pos[c]) / 3.0, (pos[a] + pos[c] + pos[e]) / 3.0}) {
      if (k++ >= points) break;
      int closest = -1;
      m = std::max(m, cpi.distance_hinted(x, hint, &closest));
      if (m >= bound) break;
      hint = closest;
    }
    return m;
  };
  std::vector<std::uint8_t> flip(nf, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 2048), [&](const auto& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      if (forced[f]) continue;
      const auto& q = faces[f];
      if ((pos[q[0]] + pos[q[2]] - pos[q[1]] - pos[q[3]]).norm() * 0.5 <= tol) continue;
      const int other = 1 - split[f];
      const int a = q[other], b = q[other + 1], c = q[(other + 2) % 4], e = q[(other + 3) % 4];
      if (!(OpenMesh::dot(normal(a, b, c), normal(a, c, e)) > 0)) continue;
      if (deviation(q, split[f], tol, 1) < tol) continue;  // its diagonal's midpoint is on the input
      const double now = deviation(q, split[f], std::numeric_limits<double>::infinity(), 3);
      if (deviation(q, other, now, 3) < now) flip[f] = 1;
    }
  });
  // undo a flip whose diagonal is already an edge or the chosen diagonal of another quad
  const VertexQuads vq(int(pos.size()), faces);
  for (int f = 0; f < nf; ++f) {
    if (!flip[f]) continue;
    const int d = 1 - split[f], a = faces[f][d], c = faces[f][d + 2];
    bool clash = false;
    for (int i = vq.start[a]; i < vq.start[a + 1] && !clash; ++i) {
      const int g = vq.inc[i] / 4, j = vq.inc[i] % 4;
      clash = faces[g][(j + 1) % 4] == c || faces[g][(j + 3) % 4] == c ||
              (g != f && faces[g][(j + 2) % 4] == c && (flip[g] ? 1 - split[g] : split[g]) == j % 2);
    }
    if (clash) flip[f] = 0;
    else split[f] = std::uint8_t(d);
  }
  return split;
}

}  // namespace patina
