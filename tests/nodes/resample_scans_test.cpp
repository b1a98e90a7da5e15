// The accuracy targets on real scans through the whole shape path: fandisk with detected
// features, and the open bust. For fandisk:
// "Sharp edges stay sharp": the feature curves that separate regions become infinitely sharp
// creases of the hierarchy, every finest crease edge runs along input feature edges, and the
// finest creases cover those feature curves. The symmetric Hausdorff distance (10^6 samples per
// direction, as graphs/table1.yaml measures it) meets the target 0.05 % of the bbox diagonal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>

#include "nodes/metrics/hausdorff.h"
#include "nodes/metrics/mesh_measures.h"
#include "nodes/multires/resample.h"
#include "tests/nodes/resample_fixtures.h"

namespace patina {
namespace {

double point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.sqrnorm();
  const double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + ab * t)).norm();
}

// distance from q to the nearest of the segments
double to_segments(const Vec3& q, const std::vector<std::array<Vec3, 2>>& segs) {
  double d = 1e300;
  for (const auto& s : segs) d = std::min(d, point_segment(q, s[0], s[1]));
  return d;
}

// a finest polyline whose vertices lie (within `worst`) on a reference polyline is a chord of
// it: as long, within the chords' shortening
void expect_chords(double worst, double length, double reference_length, double diag, const char* what) {
  EXPECT_LT(worst, 1e-9 * diag) << what;
  EXPECT_LE(length, reference_length * (1 + 1e-9)) << what;
  EXPECT_GT(length, 0.99 * reference_length) << what;
}

// the finest level's own triangles against the input, 10^6 samples per direction (as
// graphs/table1.yaml measures it)
HausdorffResult finest_hausdorff(const TriangleSoup& input, const MultiresSurface& s) {
  HausdorffParams hp;
  hp.samples = 1000000;
  const auto& fin = s.levels.back();
  return hausdorff(input, TriangleSoup{fin.points, level_triangles(s, int(s.levels.size()) - 1, fin.points)}, hp);
}

TEST(ResampleScans, FandiskSharpEdgesStaySharp) {
  // fandisk's shallow creases are 20-25 deg; its smooth parts stay below 15
  const auto& d = fixtures::shape_domain("fandisk.obj", 20);
  const TriMesh& mesh = d.mesh;
  const Constraints& features = d.features;
  const QuadMesh& quads = d.quads;
  ResampleParams p;
  p.levels = 4;
  const auto r = fixtures::resample_domain(d, p);
  const auto& fin = r.surface.levels.back();
  const CatmarkHierarchy h = CatmarkHierarchy::from_quads(int(quads.points.size()), quads.faces, quads.creases, 4);
  const auto fine_creases = h.creases(3);
  ASSERT_FALSE(quads.creases.empty());
  EXPECT_EQ(fine_creases.size(), quads.creases.size() * 8);  // infinitely sharp at every level

  // the input feature edges that separate two regions (those extract turns into sharp edges)
  std::vector<std::array<Vec3, 2>> cut_features;
  double cut_length = 0;
  for (const auto& e : features.edges) {
    const auto he = mesh.mesh.find_halfedge(OMesh::VertexHandle(e.v0), OMesh::VertexHandle(e.v1));
    ASSERT_TRUE(he.is_valid());
    const auto f0 = mesh.mesh.face_handle(he), f1 = mesh.mesh.face_handle(mesh.mesh.opposite_halfedge_handle(he));
    if (!f0.is_valid() || !f1.is_valid() || d.partition.labels[f0.idx()] == d.partition.labels[f1.idx()]) continue;
    cut_features.push_back({mesh.point(e.v0), mesh.point(e.v1)});
    cut_length += (mesh.point(e.v1) - mesh.point(e.v0)).norm();
  }
  ASSERT_FALSE(cut_features.empty());
  const TriangleSoup a = soup_from_mesh(mesh.mesh);
  const double diag = referenced_bbox(a).diagonal();
  // every finest crease edge lies on the feature curves (both its ends on feature edges)
  double worst = 0, crease_length = 0;
  for (const auto& c : fine_creases) {
    const Vec3 p0 = fin.points[c[0]], p1 = fin.points[c[1]];
    crease_length += (p1 - p0).norm();
    for (const Vec3& q : {p0, p1}) worst = std::max(worst, to_segments(q, cut_features));
  }
  // and they cover them: the finest crease polylines are chords of the feature polylines
  expect_chords(worst, crease_length, cut_length, diag, "the finest creases against the feature curves");

  const auto hd = finest_hausdorff(a, r.surface);
  // measured 0.028 % (docs/table1.md); with the default 45 deg features a 42 deg crease is left
  // to the crease and chain snapping (0.048 %).
  EXPECT_LT(hd.max / hd.diag_a, 0.0005) << "fandisk with detected features, Hausdorff at most 0.05 %";
}

// The open bust through the shape path as graphs/shape.yaml runs it (45 deg features, L = 4):
// its open boundary stays the finest level's boundary (every finest boundary vertex on an input
// boundary edge, the boundary as long as the input's within its chords), and the symmetric
// Hausdorff distance (10^6 samples per direction, the finest level's own triangles) meets the
// target 0.05 % of the bbox diagonal.
TEST(ResampleScans, OpenBustKeepsItsBoundaryWithinTheTargetBound) {
  const auto& d = fixtures::shape_domain("demosthenes_lowres.obj", 45);
  const TriMesh& mesh = d.mesh;
  ResampleParams p;
  p.levels = 4;
  const auto r = fixtures::resample_domain(d, p);
  std::vector<std::array<Vec3, 2>> border;
  double border_length = 0;
  for (auto e : mesh.mesh.edges())
    if (mesh.mesh.is_boundary(e)) {
      const auto h = mesh.mesh.halfedge_handle(e, 0);
      border.push_back({mesh.mesh.point(mesh.mesh.from_vertex_handle(h)), mesh.mesh.point(mesh.mesh.to_vertex_handle(h))});
      border_length += (border.back()[1] - border.back()[0]).norm();
    }
  ASSERT_FALSE(border.empty());
  const TriangleSoup a = soup_from_mesh(mesh.mesh);
  const double diag = referenced_bbox(a).diagonal();
  double worst = 0, fine_length = 0;
  int nb = 0;
  for (auto e : r.finest.mesh.edges()) {
    if (!r.finest.mesh.is_boundary(e)) continue;
    const auto h = r.finest.mesh.halfedge_handle(e, 0);
    const Vec3 p0 = r.finest.mesh.point(r.finest.mesh.from_vertex_handle(h)), p1 = r.finest.mesh.point(r.finest.mesh.to_vertex_handle(h));
    fine_length += (p1 - p0).norm();
    ++nb;
    worst = std::max(worst, to_segments(p0, border));
  }
  EXPECT_GT(nb, 0);
  expect_chords(worst, fine_length, border_length, diag, "the finest boundary against the input's");

  const auto hd = finest_hausdorff(a, r.surface);
  // measured 0.038 % (docs/table1.md; without the rings in deep coarse faces, the finest
  // diagonals nearer the input and the chain vertices 0.076 %)
  EXPECT_LT(hd.max / hd.diag_a, 0.0005) << "the open bust, Hausdorff at most 0.05 %";
}

}  // namespace
}  // namespace patina
