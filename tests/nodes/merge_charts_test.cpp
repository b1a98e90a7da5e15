// merge-charts: greedy merging of neighbouring regions into height-field disk charts within a
// stretch bound. The height-field checker here is independent of the node's code: it
// projects every chart along its region-table normal and tests orientation and overlap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "framework/errors.h"
#include "nodes/paint/atlas.h"
#include "nodes/paint/atlas_metrics.h"
#include "nodes/paint/merge_charts.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/smooth_normals.h"
#include "tests/fixtures/meshes.h"

namespace patina {
namespace {

using Tri2 = std::array<Vec2, 3>;

double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// Interiors of two counter-clockwise triangles overlap: no edge of either separates them
// (with a margin `eps` so that shared edges and vertices do not count).
bool interiors_overlap(const Tri2& s, const Tri2& t, double eps) {
  auto separated = [eps](const Tri2& a, const Tri2& b) {
    for (int k = 0; k < 3; ++k) {
      const Vec2 &p = a[k], &q = a[(k + 1) % 3];
      const double len = (q - p).norm();
      bool all_out = true;
      for (const Vec2& r : b) all_out = all_out && orient(p, q, r) / len <= eps;
      if (all_out) return true;
    }
    return false;
  };
  return !separated(s, t) && !separated(t, s);
}

// Test-side height-field check of one chart (faces, height direction h): every face
// projects with positive orientation and no two projected triangles overlap (grid buckets).
::testing::AssertionResult is_height_field(const TriMesh& mesh, const std::vector<int>& faces, Vec3 h) {
  h.normalize();
  Vec3 a = std::abs(h[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  a = (a - h * OpenMesh::dot(a, h)).normalized();
  const Vec3 b = OpenMesh::cross(h, a);
  std::vector<Tri2> tri(faces.size());
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  double mean_edge = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const auto v = mesh.face_vertices(faces[i]);
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = mesh.mesh.point(OMesh::VertexHandle(v[k]));
      tri[i][k] = Vec2(OpenMesh::dot(p, a), OpenMesh::dot(p, b));
      lo.minimize(tri[i][k]), hi.maximize(tri[i][k]);
    }
    if (!(orient(tri[i][0], tri[i][1], tri[i][2]) > 0))
      return ::testing::AssertionFailure() << "face " << faces[i] << " projects reversed or flat along h";
    mean_edge += (tri[i][1] - tri[i][0]).norm();
  }
  mean_edge /= double(faces.size());
  const double eps = 1e-9 * mean_edge;
  const double cell = 2 * mean_edge;
  std::map<std::pair<long, long>, std::vector<int>> grid;
  for (std::size_t i = 0; i < tri.size(); ++i) {
    Vec2 tl = tri[i][0], th = tri[i][0];
    for (const auto& q : tri[i]) tl.minimize(q), th.maximize(q);
    for (long x = long((tl[0] - lo[0]) / cell); x <= long((th[0] - lo[0]) / cell); ++x)
      for (long y = long((tl[1] - lo[1]) / cell); y <= long((th[1] - lo[1]) / cell); ++y)
        grid[{x, y}].push_back(int(i));
  }
  for (const auto& [key, ids] : grid)
    for (std::size_t p = 0; p < ids.size(); ++p)
      for (std::size_t q = p + 1; q < ids.size(); ++q)
        if (interiors_overlap(tri[ids[p]], tri[ids[q]], eps))
          return ::testing::AssertionFailure() << "faces " << faces[ids[p]] << " and " << faces[ids[q]]
                                               << " overlap in the projection along h";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult every_chart_is_a_height_field(const TriMesh& mesh, const Partition& part) {
  std::vector<std::vector<int>> faces(part.num_regions);
  for (int f = 0; f < int(part.labels.size()); ++f) faces[part.labels[f]].push_back(f);
  for (int r = 0; r < part.num_regions; ++r) {
    auto res = is_height_field(mesh, faces[r], part.regions[r].normal);
    if (!res) return res << " (chart " << r << ", " << faces[r].size() << " faces)";
  }
  return ::testing::AssertionSuccess();
}

Partition labels_to_partition(std::vector<int> labels) {
  Partition p;
  p.num_regions = *std::max_element(labels.begin(), labels.end()) + 1;
  p.labels = std::move(labels);
  return p;
}

// A flat grid cut into an 8 x 8 checkerboard of regions.
Partition checkerboard(int n, int cells) {
  std::vector<int> labels;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      for (int t = 0; t < 2; ++t) labels.push_back((j * cells / n) * cells + i * cells / n);
  return labels_to_partition(labels);
}

TEST(MergeCharts, HeightFieldCheckerRefusesFoldsAndOverlaps) {
  const TriMesh cube = fixtures::unit_cube();
  EXPECT_FALSE(is_height_field(cube, {0, 1, 2, 3}, Vec3(0, 0, 1)));  // sides -z and +z
  EXPECT_TRUE(is_height_field(cube, {2, 3}, Vec3(0, 0, 1)));
  // two parallel triangles, one above the other
  const TriMesh stacked = fixtures::from_arrays(
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.2, 0.2, 1), Vec3(1.2, 0.2, 1), Vec3(0.2, 1.2, 1)},
      {{0, 1, 2}, {3, 4, 5}});
  EXPECT_FALSE(is_height_field(stacked, {0, 1}, Vec3(0, 0, 1)));
  EXPECT_TRUE(is_height_field(stacked, {0, 1}, Vec3(1, 1, 0.1)));  // seen from the side they do not overlap
}

TEST(MergeCharts, FlatGridInManyRegionsBecomesOneChart) {
  const TriMesh grid = fixtures::flat_grid(16, 16);
  const Partition in = checkerboard(16, 8);
  ASSERT_EQ(in.num_regions, 64);
  MergeChartsStats st;
  const Partition out = merge_charts(grid, in, nullptr, {}, &st);
  EXPECT_EQ(out.num_regions, 1);
  EXPECT_EQ(st.merges, 63);
  EXPECT_TRUE(every_chart_is_a_height_field(grid, out));
}

TEST(MergeCharts, CubeSidesStaySeparateWhenTheBoundForbidsTheirCrease) {
  // two cube sides merged have h at 45 degrees to both: n.h = cos 45 = 0.707
  const TriMesh cube = fixtures::cube_grid(4);
  const Partition sides = [&] {
    std::vector<int> labels;
    for (auto f : cube.mesh.faces()) {
      const Vec3 n = cube.mesh.calc_face_normal(f);
      int axis = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
      labels.push_back(2 * axis + (n[axis] > 0));
    }
    return labels_to_partition(labels);
  }();
  MergeChartsParams strict;
  strict.min_cos = 0.72;
  EXPECT_EQ(merge_charts(cube, sides, nullptr, strict).num_regions, 6);
  MergeChartsParams loose;
  loose.min_cos = 0.70;
  loose.relax = ChartRelax::None;  // projection: stretch 1/cos 45 = 1.414 for two sides
  loose.max_stretch = 1.45;
  const Partition merged = merge_charts(cube, sides, nullptr, loose);
  EXPECT_LT(merged.num_regions, 6);
  EXPECT_GE(merged.num_regions, 3);  // a chart holds at most two sides: three meet at n.h = 0.577
  EXPECT_TRUE(every_chart_is_a_height_field(cube, merged));
  loose.max_stretch = 1.40;
  EXPECT_EQ(merge_charts(cube, sides, nullptr, loose).num_regions, 6);
}

TEST(MergeCharts, ConstraintEdgesAreNeverCrossed) {
  const int n = 16;
  const TriMesh grid = fixtures::flat_grid(n, n);
  Constraints cons;  // the vertical line x = 0.5
  for (int j = 0; j < n; ++j) cons.edges.push_back({j * (n + 1) + n / 2, (j + 1) * (n + 1) + n / 2, Constraints::Tag::User});
  const Partition out = merge_charts(grid, checkerboard(n, 8), &cons);
  EXPECT_EQ(out.num_regions, 2);
  for (int f = 0; f < int(out.labels.size()); ++f) {
    const auto v = grid.face_vertices(f);
    double cx = 0;
    for (int k = 0; k < 3; ++k) cx += grid.mesh.point(OMesh::VertexHandle(v[k]))[0] / 3;
    EXPECT_EQ(out.labels[f], out.labels[cx < 0.5 ? 0 : 2 * n - 1]) << "face " << f;
  }
}

TEST(MergeCharts, ChartsStayDisks) {
  // a flat square annulus in four quadrant regions: every union is a height field, but the
  // union of all four has two boundary loops
  const int n = 12;
  const TriMesh grid = fixtures::flat_grid(n, n);
  std::vector<Vec3> points;
  for (auto v : grid.mesh.vertices()) points.push_back(grid.mesh.point(v));
  std::vector<std::array<int, 3>> faces;
  std::vector<int> labels;
  for (auto f : grid.mesh.faces()) {  // flat_grid: faces 2 (j n + i) and 2 (j n + i) + 1 form square (i, j)
    const int i = (f.idx() / 2) % n, j = (f.idx() / 2) / n;
    if (i >= 4 && i < 8 && j >= 4 && j < 8) continue;
    faces.push_back(grid.face_vertices(f.idx()));
    labels.push_back((i < n / 2) + 2 * (j < n / 2));
  }
  const TriMesh annulus = fixtures::from_arrays(points, faces);
  MergeChartsStats st;
  const Partition out = merge_charts(annulus, labels_to_partition(labels), nullptr, {}, &st);
  EXPECT_EQ(out.num_regions, 2);
  EXPECT_EQ(st.merges, 2);
  EXPECT_GE(st.rejected_topology, 1) << st.rejected_height_field << " refused as height fields";
  EXPECT_TRUE(every_chart_is_a_height_field(annulus, out));
}

TEST(MergeCharts, SameResultForOneAndTwoThreads) {
  const TriMesh mesh = fixtures::jittered(fixtures::icosphere(3), 0.02, 7);
  const FaceField normals = smooth_normals(mesh);
  const Partition pn = normal_cvt(mesh, normals, nullptr);
  MergeChartsParams p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  const Partition a = merge_charts(mesh, pn, nullptr, p1), b = merge_charts(mesh, pn, nullptr, p2);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_LT(a.num_regions, pn.num_regions);
  EXPECT_TRUE(every_chart_is_a_height_field(mesh, a));
}

TEST(MergeCharts, RejectsBadInputWithAClearMessage) {
  const TriMesh grid = fixtures::flat_grid(4, 4);
  Partition short_part = labels_to_partition(std::vector<int>(10, 0));
  try {
    merge_charts(grid, short_part, nullptr);
    FAIL() << "a partition of 10 labels for 32 faces was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("10 labels for 32 faces"), std::string::npos) << e.what();
  }
  Partition bad = labels_to_partition(std::vector<int>(32, 0));
  bad.labels[5] = 3;
  EXPECT_THROW(merge_charts(grid, bad, nullptr), InvalidInput);
  MergeChartsParams p;
  p.max_stretch = 0.5;
  EXPECT_THROW(merge_charts(grid, labels_to_partition(std::vector<int>(32, 0)), nullptr, p), InvalidInput);
  Constraints not_an_edge;
  not_an_edge.edges.push_back({0, 24, Constraints::Tag::User});
  EXPECT_THROW(merge_charts(grid, labels_to_partition(std::vector<int>(32, 0)), &not_an_edge), InvalidInput);
}

TEST(MergeCharts, ClosedBunnyGetsFewerChartsThanXatlasWithinTheStretchBound) {
  // xatlas makes 37 charts of this mesh (L-infinity stretch 2.29)
  const TriMesh& bunny = fixtures::data_mesh("bunny_closed.obj");
  SmoothNormalsParams sp;
  sp.iterations = 10;
  const Partition pn = normal_cvt(bunny, smooth_normals(bunny, sp), nullptr);
  MergeChartsStats st;
  const Partition charts = merge_charts(bunny, pn, nullptr, {}, &st);
  EXPECT_TRUE(every_chart_is_a_height_field(bunny, charts));
  AtlasParams ap;
  ap.min_cos = MergeChartsParams{}.min_cos;
  const Atlas atlas = make_atlas_layout(MeshArrays::from(bunny), charts.labels, ap);
  const AtlasStats s = atlas_stats(atlas);
  EXPECT_EQ(s.charts, charts.num_regions) << "the atlas split a merged chart";
  EXPECT_LT(s.charts, 37) << "from " << st.charts_in << " charts";
  EXPECT_LE(s.linf_stretch, 1.5);
}

}  // namespace
}  // namespace patina
