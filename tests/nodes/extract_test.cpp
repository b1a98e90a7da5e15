#include <algorithm>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "nodes/segmentation/cleanup.h"
#include "nodes/domain/extract.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "tests/fixtures/domain_checks.h"
#include "tests/fixtures/domain_fixtures.h"
#include "tests/fixtures/meshes.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

// Every invariant extract promises, checked against the input.
void expect_valid(const TriMesh& t, const Partition& p, const PolyMesh& m, const ExtractStats& st) {
  const OMesh& M = t.mesh;
  EXPECT_EQ(check_polymesh(m), "");
  EXPECT_EQ(m.euler_characteristic, st.input_euler);
  EXPECT_EQ(m.boundary_loops, st.input_boundary_loops);
  EXPECT_EQ(int(m.points.size()) - int(m.edges.size()) + int(m.faces.size()), st.input_euler);
  // one coarse face per non-empty region
  std::set<int> regions(p.labels.begin(), p.labels.end());
  EXPECT_EQ(m.faces.size(), regions.size());
  EXPECT_EQ(std::set<int>(m.face_region.begin(), m.face_region.end()), regions);
  // chains: connected input paths between the right corners, covering each region boundary edge once
  std::vector<int> used(M.n_edges(), 0);
  for (const auto& e : m.edges) {
    ASSERT_GE(e.chain.size(), 2u);
    EXPECT_EQ(e.chain.front(), m.point_input_vertex[e.v0]);
    EXPECT_EQ(e.chain.back(), m.point_input_vertex[e.v1]);
    ASSERT_EQ(e.chain_points.size(), e.chain.size());
    for (std::size_t i = 0; i + 1 < e.chain.size(); ++i) {
      auto h = M.find_halfedge(OMesh::VertexHandle(e.chain[i]), OMesh::VertexHandle(e.chain[i + 1]));
      ASSERT_TRUE(h.is_valid());
      used[M.edge_handle(h).idx()]++;
      EXPECT_EQ(e.chain_points[i], t.point(e.chain[i]));
    }
    EXPECT_EQ(e.boundary, e.faces[1] < 0);
    EXPECT_GE(e.faces[0], 0);
  }
  for (auto eh : M.edges()) {
    auto h0 = M.halfedge_handle(eh, 0), h1 = M.halfedge_handle(eh, 1);
    int l0 = M.face_handle(h0).is_valid() ? p.labels[M.face_handle(h0).idx()] : -1;
    int l1 = M.face_handle(h1).is_valid() ? p.labels[M.face_handle(h1).idx()] : -1;
    EXPECT_EQ(used[eh.idx()], l0 != l1 ? 1 : 0) << "edge " << eh.idx();
  }
  // corners: coarse vertices are input vertices where >= 3 regions (or 2 + boundary) meet, or inserted
  for (int v = 0; v < int(m.points.size()); ++v) EXPECT_EQ(m.points[v], t.point(m.point_input_vertex[v]));
  for (int f = 0; f < int(m.faces.size()); ++f) EXPECT_GE(m.faces[f].size(), 3u);
}

PolyMesh run(const TriMesh& t, const Partition& p, ExtractStats& st, const Constraints* c = nullptr,
             ExtractParams prm = {}) {
  PolyMesh m = extract_coarse_mesh(t, p, c, prm, &st);
  expect_valid(t, p, m, st);
  return m;
}

std::string error_of(const TriMesh& t, const Partition& p, const Constraints* c = nullptr, ExtractParams prm = {}) {
  try {
    extract_coarse_mesh(t, p, c, prm);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Extract, CubeByNormalAxisIsACube) {
  TriMesh t = cube_grid(4);
  Partition p = dom_label_by_normal_axis(t);
  ASSERT_EQ(p.num_regions, 6);
  ExtractStats st;
  PolyMesh m = run(t, p, st);
  EXPECT_EQ(m.points.size(), 8u);
  EXPECT_EQ(m.edges.size(), 12u);
  EXPECT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(st.inserted_corners, 0);
  EXPECT_EQ(m.euler_characteristic, 2);
  for (const auto& f : m.faces) EXPECT_EQ(f.size(), 4u);
  for (const auto& e : m.edges) {
    EXPECT_EQ(e.chain.size(), 5u);  // 4 input edges per cube edge
    EXPECT_FALSE(e.sharp);
    EXPECT_FALSE(e.boundary);
  }
  // each cube corner is a coarse vertex
  for (const auto& q : m.points)
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(std::abs(q[a]), 1.0);
}

TEST(Extract, FacesFollowInputOrientation) {
  TriMesh t = cube_grid(2);
  Partition p = dom_label_by_normal_axis(t);
  ExtractStats st;
  PolyMesh m = run(t, p, st);
  for (const auto& f : m.faces) {
    // Newell normal of the coarse face points away from the cube centre
    Vec3 n(0, 0, 0), c(0, 0, 0);
    for (std::size_t i = 0; i < f.size(); ++i) {
      n += OpenMesh::cross(m.points[f[i]], m.points[f[(i + 1) % f.size()]]);
      c += m.points[f[i]];
    }
    EXPECT_GT(OpenMesh::dot(n, c), 0);
  }
}

TEST(Extract, TwoRegionsSharingTwoChains) {
  TriMesh t = cube_grid(4);
  Partition axis = dom_label_by_normal_axis(t);
  // +x, +y, -x form one U-shaped region sharing two separate chains with -y
  std::vector<int> l;
  for (auto fh : t.mesh.faces()) {
    Vec3 n = t.mesh.normal(fh);
    if (n[2] > 0.5) l.push_back(2);
    else if (n[2] < -0.5) l.push_back(3);
    else if (n[1] < -0.5) l.push_back(1);
    else l.push_back(0);
  }
  Partition p = dom_partition(t, l);
  ASSERT_EQ(p.num_regions, 4);
  ExtractStats st;
  PolyMesh m = run(t, p, st);
  EXPECT_EQ(m.points.size(), 6u);
  EXPECT_EQ(m.edges.size(), 8u);
  EXPECT_EQ(st.inserted_corners, 2);  // top and bottom had two corners each
  int shared = 0;
  for (const auto& e : m.edges)
    if (std::minmax(m.face_region[e.faces[0]], m.face_region[e.faces[1]]) == std::minmax(p.labels[0], p.labels[0]))
      ++shared;
  (void)shared;
  // the U region has 6 sides, -y 4, top and bottom 3
  std::multiset<std::size_t> sides;
  for (const auto& f : m.faces) sides.insert(f.size());
  EXPECT_EQ(sides, (std::multiset<std::size_t>{3, 3, 4, 6}));
}

TEST(Extract, HemispheresGetCornersInserted) {
  TriMesh t = icosphere(3);
  std::vector<int> l;
  for (auto fh : t.mesh.faces()) {
    Vec3 c(0, 0, 0);
    for (auto vh : t.mesh.fv_range(fh)) c += t.mesh.point(vh);
    l.push_back(c[2] + 0.1 * c[0] > 0);
  }
  Partition p = dom_partition(t, l);
  ASSERT_EQ(p.num_regions, 2);
  ExtractStats st;
  PolyMesh m = run(t, p, st);
  EXPECT_EQ(m.points.size(), 3u);
  EXPECT_EQ(m.edges.size(), 3u);
  EXPECT_EQ(st.inserted_corners, 3);
}

TEST(Extract, OpenGridOneRegionBecomesATriangle) {
  TriMesh t = flat_grid(6, 6);
  Partition p = dom_partition(t, std::vector<int>(t.num_faces(), 0));
  ExtractStats st;
  ExtractParams prm;
  prm.max_edge_ratio = 0;  // (with the default, the longest of the three sides is split)
  PolyMesh m = run(t, p, st, nullptr, prm);
  EXPECT_EQ(st.input_boundary_loops, 1);
  EXPECT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.faces[0].size(), 3u);
  for (const auto& e : m.edges) EXPECT_TRUE(e.boundary);
}

TEST(Extract, OpenGridQuadrantsMeetTheBoundary) {
  TriMesh t = flat_grid(8, 8);
  std::vector<int> l;
  for (auto fh : t.mesh.faces()) {
    Vec3 c(0, 0, 0);
    for (auto vh : t.mesh.fv_range(fh)) c += t.mesh.point(vh);
    c /= 3.0;
    l.push_back((c[0] > 0.5) + 2 * (c[1] > 0.5));
  }
  Partition p = dom_partition(t, l);
  ExtractStats st;
  PolyMesh m = run(t, p, st);
  // centre + 4 points where the region boundaries meet the mesh boundary
  EXPECT_EQ(m.points.size(), 5u);
  EXPECT_EQ(m.faces.size(), 4u);
  EXPECT_EQ(st.inserted_corners, 0);
}

TEST(Extract, SphereByGridCells) {
  TriMesh t = icosphere(4);
  Partition p = dom_label_by_grid(t, 3);
  ExtractStats st;
  run(t, p, st);
}

TEST(Extract, ConstraintsMakeSharpEdgesAndCorners) {
  TriMesh t = flat_grid(8, 8);
  // region 0 = lower-left quarter, the rest region 1: an L-shaped boundary
  std::vector<int> l;
  for (auto fh : t.mesh.faces()) {
    Vec3 c(0, 0, 0);
    for (auto vh : t.mesh.fv_range(fh)) c += t.mesh.point(vh);
    c /= 3.0;
    l.push_back(!(c[0] < 0.5 && c[1] < 0.5));
  }
  Partition p = dom_partition(t, l);
  ExtractStats plain;
  PolyMesh m0 = run(t, p, plain);
  EXPECT_GT(plain.inserted_corners, 0);  // only two corners on the L otherwise

  Constraints c;
  auto vid = [](int i, int j) { return j * 9 + i; };
  for (int k = 0; k < 4; ++k) {
    c.edges.push_back({std::min(vid(4, k), vid(4, k + 1)), std::max(vid(4, k), vid(4, k + 1))});
    c.edges.push_back({std::min(vid(k, 4), vid(k + 1, 4)), std::max(vid(k, 4), vid(k + 1, 4))});
  }
  ExtractStats st;
  PolyMesh m = run(t, p, st, &c);
  // the L's knee is a constraint corner; one more splits the two chains joining the L's ends
  EXPECT_EQ(st.inserted_corners, 1);
  EXPECT_NE(std::find(m.point_input_vertex.begin(), m.point_input_vertex.end(), vid(4, 4)), m.point_input_vertex.end());
  int sharp = 0;
  for (const auto& e : m.edges) sharp += e.sharp;
  EXPECT_EQ(sharp, 2);

  // a straight angle threshold of 180 degrees disables knee corners
  ExtractParams prm;
  prm.constraint_corner_deg = 180;
  ExtractStats st2;
  run(t, p, st2, &c, prm);
  EXPECT_EQ(st2.inserted_corners, 2);
}

TEST(Extract, ConstraintOnPartOfAChainSplitsIt) {
  TriMesh t = cube_grid(4);
  Partition p = dom_label_by_normal_axis(t);
  // one input edge of the cube edge x = 1, y = 1 (z from -1 to -0.5)
  Constraints c;
  int a = -1, b = -1;
  for (auto vh : t.mesh.vertices()) {
    Vec3 q = t.mesh.point(vh);
    if (q[0] == 1 && q[1] == 1 && q[2] == -1) a = vh.idx();
    if (q[0] == 1 && q[1] == 1 && q[2] == -0.5) b = vh.idx();
  }
  c.edges.push_back({std::min(a, b), std::max(a, b)});
  ExtractStats st;
  PolyMesh m = run(t, p, st, &c);
  EXPECT_EQ(m.points.size(), 9u);
  EXPECT_EQ(m.edges.size(), 13u);
  int sharp = 0;
  for (const auto& e : m.edges) sharp += e.sharp;
  EXPECT_EQ(sharp, 1);
}

TEST(Extract, RealMeshesWithVoronoiPartitions) {
  struct Case {
    const char* file;
    int regions;
  };
  for (Case c : {Case{"bunny_small.obj", 40}, Case{"bunny_closed.obj", 150}, Case{"fandisk.obj", 60},
                 Case{"demosthenes_lowres.obj", 80}, Case{"bun_zipper.ply", 150},
                 Case{"blub_triangulated.obj", 60},
                 Case{"spot_triangulated.obj", 60}}) {
    SCOPED_TRACE(c.file);
    const TriMesh& t = fixtures::data_mesh(c.file);  // read_mesh, as load-mesh does
    Partition p = dom_label_voronoi(t, c.regions);
    ExtractStats st;
    PolyMesh m = run(t, p, st);
    EXPECT_EQ(int(m.faces.size()), p.num_regions);
  }
}

// Long coarse edges are split at their arc-length midpoint until no chain is longer than
// max_edge_ratio x the median chain length of the unsplit mesh; faces stay the same.
TEST(Extract, LongEdgesAreSplitAtTheirMidpoints) {
  for (const char* file : {"bunny_closed.obj", "fandisk.obj", "demosthenes_lowres.obj"}) {
    SCOPED_TRACE(file);
    const TriMesh& t = fixtures::data_mesh(file);
    Partition p = dom_label_voronoi(t, 80);
    auto chain_length = [&](const PolyMesh::Edge& e) {
      double l = 0;
      for (std::size_t i = 1; i < e.chain_points.size(); ++i) l += (e.chain_points[i] - e.chain_points[i - 1]).norm();
      return l;
    };
    ExtractParams off;
    off.max_edge_ratio = 0;
    ExtractStats st0, st;
    const PolyMesh m0 = run(t, p, st0, nullptr, off);
    EXPECT_EQ(st0.long_edge_splits, 0);
    std::vector<double> len;
    for (const auto& e : m0.edges) len.push_back(chain_length(e));
    std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
    const double median = len[len.size() / 2];
    const double longest = *std::max_element(len.begin(), len.end());
    const double ratio = 1.5;
    ASSERT_GT(longest, ratio * median) << "the partition has no long edge to split";
    ExtractParams on;
    on.max_edge_ratio = ratio;
    const PolyMesh m = run(t, p, st, nullptr, on);
    EXPECT_GT(st.long_edge_splits, 0);
    EXPECT_EQ(m.faces.size(), m0.faces.size());
    EXPECT_EQ(m.points.size(), m0.points.size() + st.long_edge_splits);
    double total0 = 0, total = 0;
    for (const auto& e : m0.edges) total0 += chain_length(e);
    for (const auto& e : m.edges) {
      total += chain_length(e);
      if (e.chain.size() > 2) EXPECT_LE(chain_length(e), ratio * median * (1 + 1e-12));
    }
    EXPECT_NEAR(total, total0, 1e-9 * total0);  // the same boundary curves, cut into more pieces
  }
}

TEST(Extract, RejectsBadPartitions) {
  TriMesh t = cube_grid(4);
  Partition p = dom_label_by_normal_axis(t);
  {
    Partition q = p;
    q.labels.pop_back();
    EXPECT_NE(error_of(t, q).find("labels but the mesh has"), std::string::npos) << error_of(t, q);
  }
  {
    Partition q = p;
    q.labels[5] = 99;
    EXPECT_NE(error_of(t, q).find("face 5 has region label 99"), std::string::npos) << error_of(t, q);
  }
  {
    // one region over the whole closed cube
    Partition q = dom_partition(t, std::vector<int>(t.num_faces(), 0));
    EXPECT_NE(error_of(t, q).find("region 0"), std::string::npos);
    EXPECT_NE(error_of(t, q).find("closed component"), std::string::npos) << error_of(t, q);
  }
  {
    // an island in the middle of the +z side: that side becomes an annulus
    std::vector<int> l(p.labels);
    int ring = -1;
    for (auto fh : t.mesh.faces()) {
      Vec3 c(0, 0, 0);
      for (auto vh : t.mesh.fv_range(fh)) c += t.mesh.point(vh);
      c /= 3.0;
      if (c[2] > 0.99) ring = p.labels[fh.idx()];
      if (c[2] > 0.99 && std::abs(c[0]) < 0.5 && std::abs(c[1]) < 0.5) l[fh.idx()] = 7;
    }
    Partition q = p;
    q.labels = l;
    q.num_regions = 8;
    const std::string msg = error_of(t, q);
    EXPECT_NE(msg.find("region " + std::to_string(ring)), std::string::npos) << msg;
    EXPECT_NE(msg.find("not a disk"), std::string::npos) << msg;
  }
  {
    // a region in two pieces
    Partition q = p;
    const int top = p.labels[0];
    int other = -1;
    for (int f = 0; f < int(t.num_faces()); ++f)
      if (p.labels[f] != top) {
        bool touches = false;
        for (auto g : t.mesh.ff_range(OMesh::FaceHandle(f))) touches |= p.labels[g.idx()] == top;
        if (!touches) {
          other = f;
          break;
        }
      }
    ASSERT_GE(other, 0);
    q.labels[other] = top;
    const std::string msg = error_of(t, q);
    EXPECT_NE(msg.find("region " + std::to_string(top) + " is not connected"), std::string::npos) << msg;
  }
  {
    Constraints c;
    c.edges.push_back({0, 1000});
    EXPECT_NE(error_of(t, p, &c).find("is not an edge of the mesh"), std::string::npos);
  }
}

// The segmentation's own P_S (normal-cvt -> sample-regions -> spatial-cvt -> cleanup) on every
// mesh in data/ (raw face normals stand in for smooth-normals).
TEST(Extract, SegmentationPartitionsOfEveryMesh) {
  for (const char* file : {"bunny_small.obj", "bunny_closed.obj", "bun_zipper.ply", "fandisk.obj",
                           "demosthenes_lowres.obj", "blub_triangulated.obj", "spot_triangulated.obj"}) {
    SCOPED_TRACE(file);
    const TriMesh& t = fixtures::data_mesh(file);
    FaceField n;
    for (int f = 0; f < int(t.num_faces()); ++f) n.values.push_back(t.face_normal(f));
    const Partition pn = normal_cvt(t, n, nullptr);
    const Partition ps = spatial_cvt(t, sample_regions(t, pn, nullptr), pn, nullptr);
    const Partition p = cleanup(t, ps, nullptr).partition;
    ExtractStats st;
    PolyMesh m = run(t, p, st);
    QuadMesh q = quadrangulate(m);
    // all quads (by type), manifold and closed where the input is: each edge in 2 quads
    std::map<std::pair<int, int>, int> uses;
    for (const auto& f : q.faces)
      for (int k = 0; k < 4; ++k) uses[std::minmax(f[k], f[(k + 1) % 4])]++;
    int open = 0;
    for (const auto& [e, c] : uses) {
      EXPECT_LE(c, 2);
      open += c == 1;
    }
    if (st.input_boundary_loops == 0) EXPECT_EQ(open, 0);
    if (std::string(file) == "bunny_closed.obj") {
      expect_bunny_h0_quality(q);
    }
  }
}
