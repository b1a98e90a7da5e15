#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "nodes/domain/extract.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/register.h"
#include "tests/fixtures/domain_checks.h"
#include "tests/fixtures/domain_fixtures.h"
#include "tests/fixtures/meshes.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

// all quads, each directed edge at most once, each edge in 1 or 2 quads (2 everywhere when closed),
// valences consistent with the faces, locations consistent with M_B
void expect_valid(const PolyMesh& c, const QuadMesh& q, bool closed) {
  const int nv = int(q.points.size());
  ASSERT_EQ(q.face_coarse.size(), q.faces.size());
  ASSERT_EQ(q.shape_numbers.size(), q.faces.size());
  ASSERT_EQ(q.valences.size(), q.points.size());
  ASSERT_EQ(q.vertex_location.size(), q.points.size());
  std::map<std::pair<int, int>, int> directed;
  std::map<std::pair<int, int>, int> undirected;
  for (const auto& f : q.faces)
    for (int k = 0; k < 4; ++k) {
      ASSERT_GE(f[k], 0);
      ASSERT_LT(f[k], nv);
      int a = f[k], b = f[(k + 1) % 4];
      EXPECT_EQ(++directed[std::pair(a, b)], 1) << "directed edge twice " << a << "-" << b;
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<int> val(nv, 0);
  for (const auto& [e, n] : undirected) {
    EXPECT_LE(n, 2);
    if (closed) {
      EXPECT_EQ(n, 2);
    }
    val[e.first]++;
    val[e.second]++;
  }
  for (int v = 0; v < nv; ++v) EXPECT_EQ(q.valences[v], val[v]) << v;
  ASSERT_EQ(q.on_boundary.size(), q.points.size());
  std::vector<char> bnd(nv, 0);
  for (const auto& [e, n] : undirected)
    if (n == 1) bnd[e.first] = bnd[e.second] = 1;
  for (int v = 0; v < nv; ++v) EXPECT_EQ(q.on_boundary[v], bnd[v]) << v;
  EXPECT_EQ(nv - int(undirected.size()) + int(q.faces.size()), c.euler_characteristic);
  for (int f = 0; f < int(q.faces.size()); ++f) {
    EXPECT_GE(q.face_coarse[f], 0);
    EXPECT_LT(q.face_coarse[f], int(c.faces.size()));
    EXPECT_GE(q.shape_numbers[f], 1.0 - 1e-9);
  }
  int corners = 0;
  for (const auto& L : q.vertex_location) {
    switch (L.kind) {
      case QuadVertexLocation::Kind::Corner:
        ++corners;
        EXPECT_GE(L.id, 0);
        EXPECT_LT(L.id, int(c.points.size()));
        break;
      case QuadVertexLocation::Kind::Edge:
        EXPECT_GE(L.id, 0);
        EXPECT_LT(L.id, int(c.edges.size()));
        EXPECT_DOUBLE_EQ(L.weight[0], 0.5);
        break;
      case QuadVertexLocation::Kind::Face: {
        ASSERT_GE(L.id, 0);
        ASSERT_LT(L.id, int(c.faces.size()));
        double w = 0;
        for (int k = 0; k < kLocationCorners; ++k)
          if (L.corner[k] >= 0) {
            EXPECT_LT(L.corner[k], int(c.faces[L.id].size()));
            w += L.weight[k];
          }
        EXPECT_NEAR(w, 1.0, 1e-12);
        break;
      }
    }
  }
  EXPECT_EQ(corners, int(c.points.size()));
  // quads lie in the coarse face of their vertices: each has at least one M_B-face-interior
  // vertex (the face point of its split face), and every such vertex lies in the quad's face
  for (int f = 0; f < int(q.faces.size()); ++f) {
    int inside = 0;
    for (int v : q.faces[f]) {
      const auto& L = q.vertex_location[v];
      if (L.kind == QuadVertexLocation::Kind::Face) {
        ++inside;
        EXPECT_EQ(L.id, q.face_coarse[f]);
      }
    }
    EXPECT_GE(inside, 1);
  }
}

PolyMesh polygon(int n) {
  PolyMesh m;
  for (int i = 0; i < n; ++i) m.points.push_back(Vec3(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0));
  m.faces.push_back({});
  m.face_region = {0};
  m.face_edges.resize(1);
  m.face_edge_forward.resize(1);
  for (int i = 0; i < n; ++i) {
    PolyMesh::Edge e;
    e.v0 = i;
    e.v1 = (i + 1) % n;
    e.boundary = true;
    e.faces = {0, -1};
    m.edges.push_back(e);
    m.faces[0].push_back(i);
    m.face_edges[0].push_back(i);
    m.face_edge_forward[0].push_back(1);
  }
  m.euler_characteristic = 1;
  m.boundary_loops = 1;
  return m;
}

}  // namespace

TEST(Quadrangulate, CubeGives24Quads) {
  TriMesh t = cube_grid(4);
  PolyMesh c = extract_coarse_mesh(t, dom_label_by_normal_axis(t));
  QuadMesh q = quadrangulate(c);
  expect_valid(c, q, true);
  EXPECT_EQ(q.split_faces.size(), 6u);
  EXPECT_EQ(q.faces.size(), 24u);
  EXPECT_EQ(q.points.size(), 26u);
  std::map<int, int> hv;
  for (int v : q.valences) hv[v]++;
  EXPECT_EQ(hv, (std::map<int, int>{{3, 8}, {4, 18}}));
  EXPECT_TRUE(q.creases.empty());
}

TEST(Quadrangulate, HexagonAndHeptagonWithoutNewVertices) {
  QuadrangulateParams greedy;
  greedy.fan_sides = 0;
  for (int n : {6, 7}) {
    PolyMesh c = polygon(n);
    QuadMesh q = quadrangulate(c, greedy);
    expect_valid(c, q, false);
    int quads = 0, tris = 0;
    for (const auto& f : q.split_faces) {
      (f.size() == 4 ? quads : tris)++;
      for (int v : f) EXPECT_LT(v, n);  // no Steiner points
    }
    EXPECT_EQ(quads, 2);
    EXPECT_EQ(tris, n == 7 ? 1 : 0);
    EXPECT_EQ(int(q.faces.size()), n == 6 ? 8 : 11);
  }
}

// Many-sided faces (quadrangulate's `fan_sides`, docs/domain.md): the greedy split of a round
// 16-gon is a ladder of thin quads spanning it; the fan of 8 quads around a centre vertex has
// edges half as long, so it is taken. The centre sits at the mean of four spread corners, its
// M_H0 vertex has valence 8, and its location is the polygon's centre. A strip-shaped 16-gon (8 x 1)
// keeps the greedy split, and a 24-gon, whose centre would have valence 12 > max_valence, is
// first cut in two.
TEST(Quadrangulate, RoundManySidedFacesBecomeFans) {
  QuadrangulateParams fans;
  fans.ring_depth = 0;  // else the round ones get a ring (below)
  PolyMesh round = polygon(16);
  QuadMesh q = quadrangulate(round, fans);
  expect_valid(round, q, false);
  EXPECT_EQ(q.split_faces.size(), 8u);
  for (const auto& f : q.split_faces) {
    ASSERT_EQ(f.size(), 4u);
    EXPECT_EQ(f[0], 16);  // the centre, after the coarse vertices
  }
  EXPECT_EQ(q.faces.size(), 32u);
  EXPECT_EQ(*std::max_element(q.valences.begin(), q.valences.end()), 8);
  // with u the identity on the polygon: the centre's vertex at the origin, every other
  // face-interior vertex strictly inside
  int at_origin = 0;
  for (std::size_t v = 0; v < q.points.size(); ++v) {
    const auto& L = q.vertex_location[v];
    if (L.kind != QuadVertexLocation::Kind::Face) continue;
    Vec3 u(0, 0, 0);
    for (int k = 0; k < kLocationCorners; ++k)
      if (L.corner[k] >= 0) u += round.points[round.faces[0][L.corner[k]]] * L.weight[k];
    EXPECT_LT(u.norm(), 1 - 1e-9) << v;
    at_origin += u.norm() < 1e-12;
  }
  EXPECT_EQ(at_origin, 1);
  // the greedy split's longest M_H0 edge is much longer
  QuadrangulateParams greedy;
  greedy.fan_sides = 0;
  greedy.ring_depth = 0;
  auto longest = [](const QuadMesh& m) {
    double l = 0;
    for (const auto& f : m.faces)
      for (int j = 0; j < 4; ++j) l = std::max(l, (m.points[f[j]] - m.points[f[(j + 1) % 4]]).norm());
    return l;
  };
  EXPECT_LT(longest(q), 0.7 * longest(quadrangulate(round, greedy)));

  PolyMesh strip = polygon(16);
  for (auto& p : strip.points) p[0] *= 8;
  const QuadMesh qs = quadrangulate(strip, fans);
  expect_valid(strip, qs, false);
  for (const auto& f : qs.split_faces)
    for (int v : f) EXPECT_LT(v, 16);  // no centre

  PolyMesh big = polygon(24);
  const QuadMesh qb = quadrangulate(big, fans);
  expect_valid(big, qb, false);
  int centres = 0;
  for (std::size_t v = 0; v < qb.points.size(); ++v) centres += qb.vertex_location[v].kind == QuadVertexLocation::Kind::Face &&
                                                             qb.valences[v] > 4;
  EXPECT_EQ(centres, 2);
  EXPECT_LE(*std::max_element(qb.valences.begin(), qb.valences.end()), QuadrangulateParams{}.max_valence);
}

// A deep face (2 area / perimeter at least ring_depth mean sides) gets a ring of quads along its
// border around an inner polygon of 12 vertices, fanned around a centre: a round 24-gon gives
// 12 ring vertices and a centre, 6 + 2 x 6 sector quads (odd gaps of 1 and 3 corners) and a fan
// of 6; its longest M_H0 edge is shorter than the fan's, its vertices stay within max_valence.
// A strip-shaped 24-gon is shallow and keeps its greedy split.
TEST(Quadrangulate, DeepManySidedFacesGetARing) {
  PolyMesh round = polygon(24);
  const QuadMesh q = quadrangulate(round);
  expect_valid(round, q, false);
  int steiner = 0;
  for (const auto& f : q.split_faces)
    for (int v : f) steiner = std::max(steiner, v - 23);
  EXPECT_EQ(steiner, 13);
  EXPECT_EQ(q.split_faces.size(), 24u);
  for (const auto& f : q.split_faces) EXPECT_EQ(f.size(), 4u);
  EXPECT_EQ(q.faces.size(), 96u);
  EXPECT_LE(*std::max_element(q.valences.begin(), q.valences.end()), QuadrangulateParams{}.max_valence);
  // the corners on the open border: the 12 spokes' ends have valence 3 (two sides, one edge
  // inward), the sectors' diagonals add one more at 6 corners, the others keep 2
  std::map<int, int> corner_valence;
  for (std::size_t v = 0; v < q.points.size(); ++v)
    if (q.vertex_location[v].kind == QuadVertexLocation::Kind::Corner) corner_valence[q.valences[v]]++;
  EXPECT_EQ(corner_valence, (std::map<int, int>{{2, 6}, {3, 18}})) << ::testing::PrintToString(corner_valence);
  // with u the identity on the polygon every face-interior vertex lies strictly inside
  for (std::size_t v = 0; v < q.points.size(); ++v) {
    const auto& L = q.vertex_location[v];
    if (L.kind != QuadVertexLocation::Kind::Face) continue;
    Vec3 u(0, 0, 0);
    double w = 0;
    for (int k = 0; k < kLocationCorners; ++k)
      if (L.corner[k] >= 0) u += round.points[round.faces[0][L.corner[k]]] * L.weight[k], w += L.weight[k];
    EXPECT_NEAR(w, 1.0, 1e-12) << v;
    EXPECT_LT(u.norm(), 1 - 1e-9) << v;
  }
  auto longest = [](const QuadMesh& m) {
    double l = 0;
    for (const auto& f : m.faces)
      for (int j = 0; j < 4; ++j) l = std::max(l, (m.points[f[j]] - m.points[f[(j + 1) % 4]]).norm());
    return l;
  };
  QuadrangulateParams fans;
  fans.ring_depth = 0;
  EXPECT_LT(longest(q), 0.8 * longest(quadrangulate(round, fans)));

  PolyMesh strip = polygon(24);
  for (auto& p : strip.points) p[0] *= 8;
  const QuadMesh qs = quadrangulate(strip);
  expect_valid(strip, qs, false);
  for (const auto& f : qs.split_faces)
    for (int v : f) EXPECT_LT(v, 24);  // no Steiner vertex
}

TEST(Quadrangulate, SharpEdgesBecomeCreases) {
  TriMesh t = cube_grid(4);
  Partition p = dom_label_by_normal_axis(t);
  PolyMesh c = extract_coarse_mesh(t, p);
  for (auto& e : c.edges) e.sharp = true;
  QuadMesh q = quadrangulate(c);
  expect_valid(c, q, true);
  EXPECT_EQ(q.creases.size(), 24u);
  // three infinitely sharp creases pin each cube corner
  for (int v = 0; v < int(q.points.size()); ++v) {
    if (q.vertex_location[v].kind == QuadVertexLocation::Kind::Corner) {
      EXPECT_LT((q.points[v] - c.points[q.vertex_location[v].id]).norm(), 1e-12);
    }
  }
  QuadrangulateParams off;
  off.creases = false;
  EXPECT_TRUE(quadrangulate(c, off).creases.empty());
}

TEST(Quadrangulate, OpenMeshKeepsItsBoundary) {
  TriMesh t = flat_grid(8, 8);
  std::vector<int> l;
  for (auto fh : t.mesh.faces()) {
    Vec3 m(0, 0, 0);
    for (auto vh : t.mesh.fv_range(fh)) m += t.mesh.point(vh);
    m /= 3.0;
    l.push_back((m[0] > 0.5) + 2 * (m[1] > 0.5));
  }
  PolyMesh c = extract_coarse_mesh(t, dom_partition(t, l));
  QuadMesh q = quadrangulate(c);
  expect_valid(c, q, false);
}

TEST(Quadrangulate, ClosedBunnyIsMostlyRegular) {
  const TriMesh& t = fixtures::data_mesh("bunny_closed.obj");
  PolyMesh c = extract_coarse_mesh(t, dom_label_voronoi(t, 150));
  QuadMesh q = quadrangulate(c);
  expect_valid(c, q, true);
  expect_bunny_h0_quality(q);
  // the valence cap only steers cuts away from busy corners
  QuadrangulateParams low;
  low.max_valence = 5;
  QuadMesh q5 = quadrangulate(c, low);
  expect_valid(c, q5, true);
  EXPECT_LE(*std::max_element(q5.valences.begin(), q5.valences.end()),
            *std::max_element(q.valences.begin(), q.valences.end()));
}

TEST(Quadrangulate, RejectsBrokenCoarseMesh) {
  PolyMesh c = polygon(5);
  c.faces[0].pop_back();
  try {
    quadrangulate(c);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("coarse mesh is invalid"), std::string::npos) << e.what();
  }
  EXPECT_THROW(quadrangulate(PolyMesh{}), InvalidInput);
}

// a struct handed to the kernels directly meets the catalogue's bounds
TEST(Quadrangulate, RejectsParametersOutsideTheirRange) {
  TriMesh t = cube_grid(4);
  const Partition part = dom_label_by_normal_axis(t);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  ExtractParams ep;
  ep.constraint_corner_deg = 200;
  EXPECT_EQ(message([&] { extract_coarse_mesh(t, part, nullptr, ep); }),
            "extract: constraint_corner_deg must be in [0, 180], got 200.0");
  ep = {};
  ep.max_edge_ratio = -1;
  EXPECT_EQ(message([&] { extract_coarse_mesh(t, part, nullptr, ep); }),
            "extract: max_edge_ratio must be in [0, 1e+06], got -1.0");
  const PolyMesh c = extract_coarse_mesh(t, part);
  QuadrangulateParams qp;
  qp.max_valence = 2;
  EXPECT_EQ(message([&] { quadrangulate(c, qp); }), "quadrangulate: max_valence must be in [3, 1000], got 2");
  qp = {};
  qp.ring_depth = 101;
  EXPECT_EQ(message([&] { quadrangulate(c, qp); }), "quadrangulate: ring_depth must be in [0, 100], got 101.0");
}

TEST(Quadrangulate, SerializationRoundTrip) {
  TriMesh t = cube_grid(3);
  PolyMesh c = extract_coarse_mesh(t, dom_label_by_normal_axis(t));
  QuadMesh q = quadrangulate(c);
  BinaryWriter w;
  write_polymesh(c, w);
  write_quadmesh(q, w);
  BinaryReader r(w.data());
  auto c2 = read_polymesh(r);
  auto q2 = read_quadmesh(r);
  EXPECT_TRUE(r.at_end());
  BinaryWriter w2;
  write_polymesh(*c2, w2);
  write_quadmesh(*q2, w2);
  EXPECT_EQ(w.data(), w2.data());
  EXPECT_EQ(c2->edges[3].chain, c.edges[3].chain);
  EXPECT_EQ(q2->faces, q.faces);
  // truncated data is an IoError, never a partial value
  BinaryReader bad(std::string_view(w.data()).substr(0, w.data().size() / 2));
  EXPECT_THROW({ read_polymesh(bad); read_quadmesh(bad); }, IoError);
}

TEST(Quadrangulate, Exporters) {
  TriMesh t = cube_grid(3);
  PolyMesh c = extract_coarse_mesh(t, dom_label_by_normal_axis(t));
  QuadMesh q = quadrangulate(c);
  const std::string dir = ::testing::TempDir();
  export_polymesh_obj(c, dir + "/mb.obj");
  export_polymesh_ply(c, dir + "/mb.ply");
  export_chains_obj(c, dir + "/chains.obj");
  export_quadmesh_obj(q, dir + "/mh0.obj");
  export_quadmesh_ply(q, dir + "/mh0.ply");
  TriMesh back = load_with_openmesh(dir + "/mh0.obj");  // OpenMesh triangulates the quads on read
  EXPECT_EQ(back.mesh.n_vertices(), q.points.size());
  std::ifstream f(dir + "/mb.obj");
  std::string line;
  int faces = 0, lines = 0;
  while (std::getline(f, line)) {
    faces += line.rfind("f ", 0) == 0;
    lines += line.rfind("l ", 0) == 0;
  }
  EXPECT_EQ(faces, 6);
  EXPECT_EQ(lines, 12);
  EXPECT_THROW(export_quadmesh_obj(q, "/nonexistent/dir/x.obj"), IoError);
}

TEST(DomainNodes, CacheKeys) {
  Registry reg;
  register_types(reg);
  // stand-in types and source so that the graph validates without the io / segmentation nodes
  for (const char* tn : {"TriMesh", "Partition", "Constraints"})
    if (!reg.type(tn)) {
      ValueType vt;
      vt.name = tn;
      vt.write = [](const Value&, BinaryWriter&) {};
      vt.read = [](BinaryReader&) -> ValuePtr { return nullptr; };
      reg.add_type(vt);
    }
  register_domain_nodes(reg);
  NodeSpec src;
  src.type = "test-source";
  src.outputs = {{"mesh", "TriMesh", ""}, {"partition", "Partition", ""}};
  src.run = [](const NodeInputs&, const ParamSet&, Context&) -> NodeOutputs { return {}; };
  reg.add_node(src);
  auto keys = [&](const std::string& extract_params, const std::string& quad_params) {
    const std::string text = "nodes:\n  src: {type: test-source}\n"
                             "  ex: {type: extract, in: {mesh: src.mesh, partition: src.partition}, params: {" +
                             extract_params + "}}\n  q: {type: quadrangulate, in: {coarse: ex.coarse}, params: {" +
                             quad_params + "}}\n";
    Graph g = load_graph_text(text, "test.yaml", ::testing::TempDir(), reg);
    Cache cache(::testing::TempDir() + "/domain-cache");
    return Executor(reg, cache).keys(g);
  };
  auto k0 = keys("", "");
  auto k1 = keys("constraint_corner_deg: 30", "");
  auto k2 = keys("", "creases: false");
  EXPECT_NE(k0.at("ex"), k1.at("ex"));
  EXPECT_NE(k0.at("q"), k1.at("q"));  // downstream follows
  EXPECT_EQ(k0.at("ex"), k2.at("ex"));
  EXPECT_NE(k0.at("q"), k2.at("q"));
  EXPECT_EQ(k0.at("ex"), keys("constraint_corner_deg: 45", "").at("ex"));  // the default, spelled out
}
