// Fuzz harness: the constraints file reader (nodes/io/load_constraints.cpp parse_constraints) on
// a small mesh: a 4 x 4 vertex grid of triangles and a separate triangle (two components).
#include "framework/errors.h"
#include "nodes/io/load_constraints.h"
#include "nodes/geometry/types.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

const patina::TriMesh& grid() {
  static const patina::TriMesh mesh = [] {
    std::vector<patina::Vec3> pts;
    std::vector<std::array<int, 3>> tris;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) pts.emplace_back(x, y, 0.1 * x * y);
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) {
        const int a = 4 * y + x;
        tris.push_back({a, a + 1, a + 5});
        tris.push_back({a, a + 5, a + 4});
      }
    pts.emplace_back(10, 0, 0);
    pts.emplace_back(11, 0, 0);
    pts.emplace_back(10, 1, 0);
    tris.push_back({16, 17, 18});
    return patina::make_trimesh(pts, tris);
  }();
  return mesh;
}

}  // namespace

PATINA_FUZZ_TARGET(constraints) {
  try {
    (void)patina::parse_constraints(grid(), std::string(reinterpret_cast<const char*>(data), size), "c.json");
  } catch (const patina::Error&) {
  }
}
