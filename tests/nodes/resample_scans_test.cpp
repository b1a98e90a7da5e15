// Issue 5 on a real CAD scan: fandisk with detected features through the whole shape path.
// "Sharp edges stay sharp": the feature curves that separate regions become infinitely sharp
// creases of the hierarchy, every finest crease edge runs along input feature edges, and the
// finest creases cover those feature curves. The symmetric Hausdorff distance (10^6 samples per
// direction, as graphs/table1.yaml measures it) meets the 0.05 % of the bbox diagonal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>

#include "nodes/hausdorff.h"
#include "nodes/mesh_measures.h"
#include "nodes/resample.h"
#include "tests/nodes/resample_fixtures.h"

namespace patina {
namespace {

double point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.sqrnorm();
  const double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + ab * t)).norm();
}

TEST(ResampleScans, FandiskSharpEdgesStaySharp) {
  // fandisk's shallow creases are 20-25 deg; its smooth parts stay below 15
  const auto& d = testing::shape_domain("fandisk.obj", 20);
  const TriMesh& mesh = d.mesh;
  const Constraints& features = d.features;
  const PolyMesh& coarse = d.coarse;
  const QuadMesh& quads = d.quads;
  ResampleParams p;
  p.levels = 4;
  const auto r = testing::resample_domain(d, p);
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
    for (const Vec3& q : {p0, p1}) {
      double d = 1e300;
      for (const auto& s : cut_features) d = std::min(d, point_segment(q, s[0], s[1]));
      worst = std::max(worst, d);
    }
  }
  EXPECT_LT(worst, 1e-9 * diag) << "a finest crease vertex is off the feature curves";
  // and they cover them: the finest crease polylines are chords of the feature polylines
  EXPECT_LE(crease_length, cut_length * (1 + 1e-9));
  EXPECT_GT(crease_length, 0.99 * cut_length);

  HausdorffParams hp;
  hp.samples = 1000000;
  const auto hd = hausdorff(a, soup_from_quads(fin.points, fin.faces), hp);
  std::printf("fandisk (20 deg features) L=4: %zu coarse faces, %zu M_H0 quads, %zu sharp M_H0 edges, "
              "Hausdorff max %.4f %% of the bbox diagonal (issue target 0.05 %%), mean %.5f %%\n",
              coarse.faces.size(), quads.faces.size(), quads.creases.size(), 100 * hd.max / hd.diag_a,
              100 * hd.mean / hd.diag_a);
  // measured 0.0484 % (session 4: angle chart polygons, the R4 size rule and convex_tol_edges
  // 0.5 of cleanup, non-convex quads split through their reflex corner; it was 0.085 %); the
  // default 45 deg features leave a 42 deg crease to the finest level and give ~0.25 %.
  EXPECT_LT(hd.max / hd.diag_a, 0.0005) << "issue 5: fandisk with detected features, Hausdorff at most 0.05 %";
}

}  // namespace
}  // namespace patina
