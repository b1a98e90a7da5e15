// load-mesh / read_mesh / write_mesh: every bad-input class on small broken files, repairs,
// attributes (colors, UVs, textures), the real meshes of data/, and the node's cache key.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <set>
#include <thread>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "nodes/io/load_mesh.h"
#include "nodes/io/mesh_io.h"
#include "nodes/register.h"
#include "nodes/io/save_mesh.h"
#include "tests/fixtures/meshes.h"
#include "tests/fixtures/scratch_dir.h"

namespace patina {
namespace {
namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

struct TempDir : fixtures::ScratchDir {
  TempDir() : ScratchDir("io_test") {}
};

//! the message of the InvalidInput / IoError that loading throws ("" if it loads)
template <class E = InvalidInput>
std::string load_error(const std::string& path, LoadMeshOptions o = {}) {
  try {
    read_mesh(path, o);
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

const char* kPlyHeader3 =
    "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
    "element face %d\nproperty list uchar int vertex_indices\nend_header\n";

std::string ply_ascii(const std::vector<std::string>& verts, const std::vector<std::string>& faces) {
  char head[512];
  std::snprintf(head, sizeof head, kPlyHeader3, int(verts.size()), int(faces.size()));
  std::string s = head;
  for (auto& v : verts) s += v + "\n";
  for (auto& f : faces) s += f + "\n";
  return s;
}

std::string ply_binary(const std::vector<Vec3>& verts, const std::vector<std::array<int, 3>>& faces) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(verts.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (auto& v : verts)
    for (int k = 0; k < 3; ++k) {
      float x = float(v[k]);
      s.append(reinterpret_cast<const char*>(&x), 4);
    }
  for (auto& f : faces) {
    s.push_back(char(3));
    for (int k = 0; k < 3; ++k) s.append(reinterpret_cast<const char*>(&f[k]), 4);
  }
  return s;
}

// A square of two triangles, plus extras per test.
const std::string kObjSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

// --- empty ---------------------------------------------------------------------------------

TEST(LoadMeshErrors, EmptyFile) {
  TempDir d;
  EXPECT_THAT(load_error(d.write("empty.obj", "")), AllOf(HasSubstr("empty.obj"), HasSubstr("empty (0 bytes)")));
}

TEST(LoadMeshErrors, NoVertices) {
  TempDir d;
  EXPECT_THAT(load_error(d.write("comments.obj", "# nothing here\n")),
              AllOf(HasSubstr("comments.obj"), HasSubstr("no vertices")));
  EXPECT_THAT(load_error(d.write("none.ply", ply_ascii({}, {}))), AllOf(HasSubstr("none.ply"), HasSubstr("no vertices")));
}

TEST(LoadMeshErrors, NoFaces) {
  TempDir d;
  EXPECT_THAT(load_error(d.write("cloud.obj", kObjSquare)),
              AllOf(HasSubstr("cloud.obj"), HasSubstr("4 vertices but no faces"), HasSubstr("point cloud")));
  EXPECT_THAT(load_error(d.write("cloud.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")), HasSubstr("no faces"));
}

// --- NaN / Inf -----------------------------------------------------------------------------

TEST(LoadMeshErrors, NanInObj) {
  TempDir d;
  auto msg = load_error(d.write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("nan.obj"), HasSubstr("vertex 2 (line 3)"), HasSubstr("non-finite"),
                         HasSubstr("'nan'")));
}

TEST(LoadMeshErrors, InfInOff) {
  TempDir d;
  auto msg = load_error(d.write("inf.off", "OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("inf.off"), HasSubstr("vertex 1 (line 4)"), HasSubstr("'-inf'")));
}

TEST(LoadMeshErrors, NanInAsciiPly) {
  TempDir d;
  auto msg = load_error(d.write("nan.ply", ply_ascii({"0 0 0", "1 0 0", "0 1 NaN"}, {"3 0 1 2"})));
  EXPECT_THAT(msg, AllOf(HasSubstr("nan.ply"), HasSubstr("vertex 2"), HasSubstr("'NaN'")));
}

TEST(LoadMeshErrors, NanInBinaryPly) {
  TempDir d;
  auto msg = load_error(d.write("nanbin.ply", ply_binary({{0, 0, 0}, {1, std::nan(""), 0}, {0, 1, 0}}, {{0, 1, 2}})));
  EXPECT_THAT(msg, AllOf(HasSubstr("nanbin.ply"), HasSubstr("vertex 1 has a non-finite coordinate")));
}

TEST(LoadMeshErrors, ShortVertexLineInObj) {
  // OpenMesh skips the line, which would shift every later vertex index
  TempDir d;
  auto msg = load_error(d.write("short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("vertex 1 (line 2)"), HasSubstr("3 readable coordinates")));
}

// --- indices -------------------------------------------------------------------------------

TEST(LoadMeshErrors, IndexOutOfRangeObj) {
  TempDir d;
  auto msg = load_error(d.write("range.obj", kObjSquare + "f 1 2 3\nf 1 3 9\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("range.obj"), HasSubstr("face 1 refers to vertex 8"), HasSubstr("4 vertices"),
                         HasSubstr("0..3")));
}

TEST(LoadMeshErrors, IndexOutOfRangePly) {
  TempDir d;
  auto msg = load_error(d.write("range.ply", ply_ascii({"0 0 0", "1 0 0", "0 1 0"}, {"3 0 1 2", "3 0 2 5"})));
  EXPECT_THAT(msg, AllOf(HasSubstr("range.ply"), HasSubstr("face 1 refers to vertex 5")));
}

TEST(LoadMeshErrors, NegativeIndexOff) {
  TempDir d;
  auto msg = load_error(d.write("neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("neg.off"), HasSubstr("face 0 refers to vertex -1")));
  // repair cannot fix indices
  LoadMeshOptions o;
  o.repair = true;
  EXPECT_THAT(load_error(d.file("neg.off"), o), HasSubstr("refers to vertex -1"));
}

// --- degenerate faces ----------------------------------------------------------------------

TEST(LoadMeshErrors, RepeatedVertexObj) {
  // OpenMesh's OBJ reader drops such a face silently; we count the face lines
  TempDir d;
  auto msg = load_error(d.write("rep.obj", kObjSquare + "f 1 2 3\nf 1 3 3\nf 1 3 4\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("rep.obj"), HasSubstr("face 1 (line 6"), HasSubstr("degenerate"),
                         HasSubstr("repair: true")));
}

TEST(LoadMeshErrors, RepeatedVertexOff) {
  TempDir d;
  auto msg = load_error(d.write("rep.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 2\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("rep.off"), HasSubstr("1 degenerate face"), HasSubstr("face 1 with vertices 0, 2, 2"),
                         HasSubstr("repeats a vertex"), HasSubstr("repair: true")));
}

TEST(LoadMeshErrors, ZeroAreaPly) {
  TempDir d;
  auto msg = load_error(d.write("flat.ply", ply_ascii({"0 0 0", "1 0 0", "1 1 0", "2 0 0"}, {"3 0 1 2", "3 0 3 1"})));
  EXPECT_THAT(msg, AllOf(HasSubstr("flat.ply"), HasSubstr("face 1 with vertices 0, 3, 1"), HasSubstr("zero area")));
}

TEST(LoadMeshErrors, TwoVertexFacePly) {
  TempDir d;
  auto msg = load_error(d.write("two.ply", ply_ascii({"0 0 0", "1 0 0", "1 1 0"}, {"3 0 1 2", "2 0 1"})));
  EXPECT_THAT(msg, AllOf(HasSubstr("two.ply"), HasSubstr("face 1 has 2 vertices"), HasSubstr("repair: true")));
}

// --- non-manifold --------------------------------------------------------------------------

TEST(LoadMeshErrors, NonManifoldEdge) {
  // three triangles on edge 0-1
  TempDir d;
  auto msg = load_error(d.write("fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                                           "f 1 2 3\nf 2 1 4\nf 1 2 5\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("fin.obj"), HasSubstr("1 non-manifold edge"), HasSubstr("edge 0-1"),
                         HasSubstr("faces 0, 1, 2"), HasSubstr("repair: true")));
}

TEST(LoadMeshErrors, NonManifoldVertex) {
  // bow tie: two triangles sharing only vertex 0
  TempDir d;
  auto msg = load_error(d.write("bowtie.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n"
                                              "3 0 1 2\n3 0 3 4\n"));
  EXPECT_THAT(msg, AllOf(HasSubstr("bowtie.off"), HasSubstr("1 non-manifold vertex"), HasSubstr("vertex 0"),
                         HasSubstr("2 fans"), HasSubstr("repair: true")));
}

TEST(LoadMeshErrors, InconsistentOrientation) {
  TempDir d;
  auto msg = load_error(d.write("flip.ply", ply_ascii({"0 0 0", "1 0 0", "1 1 0", "0 -1 0"}, {"3 0 1 2", "3 0 1 3"})));
  EXPECT_THAT(msg, AllOf(HasSubstr("flip.ply"), HasSubstr("inconsistent orientation"),
                         HasSubstr("edge 0->1 in faces 0 and 1"), HasSubstr("repair: true")));
}

// --- files ---------------------------------------------------------------------------------

TEST(LoadMeshErrors, FileProblems) {
  TempDir d;
  EXPECT_THAT(load_error<IoError>(d.file("missing.obj")), HasSubstr("not found"));
  EXPECT_THAT(load_error<IoError>(d.write("mesh.xyz", "1 2 3\n")), HasSubstr("unsupported mesh format '.xyz'"));
  EXPECT_THAT(load_error<InvalidInput>(d.write("garbage.ply", "this is not a ply\n")),
              AllOf(HasSubstr("garbage.ply"), HasSubstr("not a PLY file")));
}

// --- repair --------------------------------------------------------------------------------

LoadMeshOptions repairing() {
  LoadMeshOptions o;
  o.repair = true;
  return o;
}

TEST(LoadMeshRepair, DropsDegenerateFaces) {
  TempDir d;
  auto m = read_mesh(d.write("rep.obj", kObjSquare + "f 1 2 3\nf 1 3 3\nf 1 3 4\n"), repairing());
  EXPECT_EQ(m.num_faces(), 2u);
  EXPECT_EQ(m.num_vertices(), 4u);
  auto off = load_mesh_file(d.write("flat.ply", ply_ascii({"0 0 0", "1 0 0", "1 1 0", "2 0 0"}, {"3 0 1 2", "3 0 3 1"})),
                            repairing());
  EXPECT_EQ(off.mesh.num_faces(), 1u);
  EXPECT_EQ(off.repairs.degenerate_faces_dropped, 1);
  EXPECT_THAT(off.repairs.summary(), HasSubstr("dropped 1 degenerate face"));
}

TEST(LoadMeshRepair, OrientsComponents) {
  // a cube with two faces flipped: repaired normals all point outward
  auto cube = fixtures::unit_cube();
  std::string obj;
  for (int v = 0; v < 8; ++v) {
    auto p = cube.point(v);
    obj += "v " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  }
  for (int f = 0; f < 12; ++f) {
    auto t = cube.face_vertices(f);
    if (f == 3 || f == 7) std::swap(t[1], t[2]);
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
  }
  TempDir d;
  auto path = d.write("cube.obj", obj);
  EXPECT_THAT(load_error(path), HasSubstr("inconsistent orientation"));
  auto l = load_mesh_file(path, repairing());
  EXPECT_EQ(l.repairs.faces_flipped, 2);
  ASSERT_EQ(l.mesh.num_faces(), 12u);
  for (int f = 0; f < 12; ++f) {
    Vec3 out = l.mesh.face_centroid(f) - Vec3(0.5, 0.5, 0.5);
    EXPECT_GT(OpenMesh::dot(l.mesh.face_normal(f), out), 0) << "face " << f;
  }
  for (auto eh : l.mesh.mesh.edges()) EXPECT_FALSE(l.mesh.mesh.is_boundary(eh));
}

TEST(LoadMeshRepair, SplitsNonManifoldVertex) {
  TempDir d;
  auto l = load_mesh_file(d.write("bowtie.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n"
                                                 "3 0 1 2\n3 0 3 4\n"),
                          repairing());
  EXPECT_EQ(l.mesh.num_vertices(), 6u);  // vertex 0 keeps its id, the second fan gets vertex 5
  EXPECT_EQ(l.repairs.vertices_split, 1);
  EXPECT_EQ(l.mesh.face_vertices(0), (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(l.mesh.face_vertices(1), (std::array<int, 3>{5, 3, 4}));
  EXPECT_EQ(l.mesh.point(5), l.mesh.point(0));
}

TEST(LoadMeshRepair, CutsNonManifoldEdge) {
  TempDir d;
  auto l = load_mesh_file(d.write("fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                                             "f 1 2 3\nf 2 1 4\nf 1 2 5\n"),
                          repairing());
  EXPECT_EQ(l.mesh.num_faces(), 3u);
  EXPECT_GE(l.repairs.non_manifold_edges_cut, 1);
  // faces 0 and 1 stay glued (opposite directions); the fin gets its own copy of the edge
  EXPECT_EQ(l.mesh.num_vertices(), 7u);
  EXPECT_EQ(l.mesh.face_vertices(0), (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(l.mesh.face_vertices(1), (std::array<int, 3>{1, 0, 3}));
}

TEST(LoadMeshRepair, MoebiusStripLoadsWithACut) {
  // non-orientable: no consistent orientation exists, repair cuts one glue
  const int n = 12;
  std::string obj;
  for (int i = 0; i < n; ++i) {
    double u = 2 * M_PI * i / n;
    for (double w : {-0.3, 0.3}) {
      double r = 1 + w * std::cos(u / 2);
      obj += "v " + std::to_string(r * std::cos(u)) + " " + std::to_string(r * std::sin(u)) + " " +
             std::to_string(w * std::sin(u / 2)) + "\n";
    }
  }
  auto a = [](int i) { return 2 * i + 1; };  // OBJ ids
  auto b = [](int i) { return 2 * i + 2; };
  auto f = [&](int x, int y, int z) {
    obj += "f " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
  };
  for (int i = 0; i + 1 < n; ++i) {
    f(a(i), b(i), b(i + 1));
    f(a(i), b(i + 1), a(i + 1));
  }
  f(a(n - 1), b(n - 1), a(0));  // the twist: b(n-1) meets a(0)
  f(a(n - 1), a(0), b(0));
  TempDir d;
  auto path = d.write("moebius.obj", obj);
  EXPECT_THAT(load_error(path), HasSubstr("inconsistent orientation"));
  auto l = load_mesh_file(path, repairing());
  EXPECT_EQ(l.mesh.num_faces(), std::size_t(2 * n));
  EXPECT_GE(l.repairs.non_manifold_edges_cut, 1);
  for (int t = 0; t < 2 * n; ++t) EXPECT_NEAR(l.mesh.face_normal(t).norm(), 1.0, 1e-9);
}

TEST(LoadMeshRepair, RemovesUnreferencedOnRequest) {
  TempDir d;
  auto path = d.write("extra.obj", kObjSquare + "v 5 5 5\nf 1 2 3\nf 1 3 4\n");
  EXPECT_EQ(read_mesh(path).num_vertices(), 5u);  // kept by default: ids match the file
  auto l = load_mesh_file(path);
  EXPECT_THAT(l.warnings, testing::Contains(HasSubstr("1 vertex is not used by any face")));
  LoadMeshOptions o;
  o.remove_unreferenced = true;
  EXPECT_EQ(read_mesh(path, o).num_vertices(), 4u);
}

// --- attributes ----------------------------------------------------------------------------

TEST(LoadMesh, FaceOrderAndPolygonsFanTriangulated) {
  TempDir d;
  auto m = read_mesh(d.write("quad.obj", kObjSquare + "v 2 0 0\nv 2 1 0\nf 2 5 6 3\nf 1 2 3 4\n"));
  ASSERT_EQ(m.num_faces(), 4u);
  EXPECT_EQ(m.face_vertices(0), (std::array<int, 3>{1, 4, 5}));
  EXPECT_EQ(m.face_vertices(1), (std::array<int, 3>{1, 5, 2}));
  EXPECT_EQ(m.face_vertices(2), (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.face_vertices(3), (std::array<int, 3>{0, 2, 3}));
  for (int f = 0; f < 4; ++f) EXPECT_NEAR(m.face_normal(f)[2], 1.0, 1e-12);
  EXPECT_EQ(m.source_name, "quad.obj");
}

TEST(LoadMesh, StlMergesVertices) {
  TempDir d;
  std::string stl = "solid t\n";
  auto facet = [&](const char* a, const char* b, const char* c) {
    stl += std::string("facet normal 0 0 1\nouter loop\nvertex ") + a + "\nvertex " + b + "\nvertex " + c +
           "\nendloop\nendfacet\n";
  };
  facet("0 0 0", "1 0 0", "1 1 0");
  facet("0 0 0", "1 1 0", "0 1 0");
  stl += "endsolid t\n";
  auto m = read_mesh(d.write("sq.stl", stl));
  EXPECT_EQ(m.num_vertices(), 4u);
  EXPECT_EQ(m.num_faces(), 2u);
}

TEST(LoadMesh, PlyVertexColorsAndUVs) {
  TempDir d;
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float u\nproperty float v\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0 255 0 0\n1 0 0 1 0 0 255 0\n0 1 0 0 1 0 0 51\n3 0 1 2\n";
  auto m = read_mesh(d.write("col.ply", ply));
  ASSERT_EQ(m.vertex_colors.size(), 3u);
  EXPECT_EQ(m.vertex_colors[0], Vec3(1, 0, 0));
  EXPECT_EQ(m.vertex_colors[1], Vec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(m.vertex_colors[2][2], 0.2);
  ASSERT_EQ(m.corner_uvs.size(), 3u);
  EXPECT_EQ(m.corner_uvs[1], Vec2(1, 0));
  EXPECT_EQ(m.corner_uvs[2], Vec2(0, 1));
}

TEST(LoadMesh, ObjVertexColors) {
  TempDir d;
  auto m = read_mesh(d.write("col.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nf 1 2 3\n"));
  ASSERT_EQ(m.vertex_colors.size(), 3u);
  EXPECT_EQ(m.vertex_colors[0], Vec3(1, 0, 0));
  EXPECT_DOUBLE_EQ(m.vertex_colors[2][2], 0.5);
}

Image checker(int w, int h) {
  Image img;
  img.width = w, img.height = h, img.channels = 3;
  img.pixels.resize(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = ((x + y) % 2) ? 1.0f : (c == 0 ? 0.2f : 0.0f);
  return img;
}

TEST(LoadMesh, ObjMaterialTexture) {
  TempDir d;
  write_image(checker(4, 2), d.file("tex.png"));
  d.write("mat.mtl", "newmtl m\nKd 1 1 1\nmap_Kd tex.png\n");
  auto path = d.write("tex.obj", "mtllib mat.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                 "usemtl m\nf 1/1 2/2 3/3\n");
  auto m = read_mesh(path);
  EXPECT_EQ(m.texture_name, "tex.png");
  EXPECT_EQ(m.texture.width, 4);
  EXPECT_EQ(m.texture.height, 2);
  EXPECT_EQ(m.texture.channels, 3);
  EXPECT_FLOAT_EQ(m.texture.at(1, 0, 0), 1.0f);
  EXPECT_NEAR(m.texture.at(0, 0, 0), 0.2f, 1.0 / 255);
  ASSERT_EQ(m.corner_uvs.size(), 3u);
  EXPECT_EQ(m.corner_uvs[1], Vec2(1, 0));
  // the material library and its texture join the input's content hash
  auto side = obj_sidecars(path);
  ASSERT_EQ(side.size(), 2u);
  EXPECT_EQ(side[0].filename(), "mat.mtl");
  EXPECT_EQ(side[1].filename(), "tex.png");
}

TEST(LoadMesh, ConcurrentLoads) {
  // the executor runs independent load-mesh nodes at the same time; OpenMesh's reader
  // singletons keep per-call state, so read_mesh serializes them
  TempDir d;
  write_image(checker(4, 2), d.file("tex.png"));
  d.write("mat.mtl", "newmtl m\nmap_Kd tex.png\n");
  auto textured = d.write("tex.obj", "mtllib mat.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                     "usemtl m\nf 1/1 2/2 3/3\n");
  auto plain = fixtures::data_path("bunny_small.obj");
  std::vector<std::thread> threads;
  std::atomic<int> bad{0};
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 3; ++i) {
        auto m = read_mesh(t % 2 ? textured : plain);
        if (t % 2 ? (m.texture.width != 4 || m.num_faces() != 1) : m.num_faces() != 3674) ++bad;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(bad.load(), 0);
}

TEST(LoadMesh, MissingMaterialIsAWarning) {
  TempDir d;
  auto l = load_mesh_file(d.write("nomat.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_EQ(l.mesh.num_faces(), 1u);
  EXPECT_THAT(l.warnings, testing::Contains(HasSubstr("'gone.mtl'")));
}

TEST(LoadMesh, TextureOption) {
  TempDir d;
  fs::create_directories(d.path() / "img");
  write_image(checker(2, 2), d.file("img/t.png"));
  auto path = d.write("uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  LoadMeshOptions o;
  o.texture = "img/t.png";  // relative to the mesh's folder
  auto m = read_mesh(path, o);
  EXPECT_EQ(m.texture_name, "t.png");
  EXPECT_EQ(m.texture.width, 2);
  o.texture = "img/none.png";
  EXPECT_THAT(load_error<IoError>(path, o), AllOf(HasSubstr("texture 'img/none.png' not found")));
  o.texture = "img/t.png";
  auto nouv = d.write("nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_THAT(load_error(nouv, o), HasSubstr("no UV coordinates"));
}

// --- writing -------------------------------------------------------------------------------

TEST(WriteMesh, RoundTripEveryFormat) {
  TempDir d;
  auto sphere = fixtures::icosphere(2);
  sphere.vertex_colors.assign(sphere.num_vertices(), Vec3(1, 0.5, 0));
  for (const char* ext : {".ply", ".obj", ".off", ".stl"}) {
    auto path = d.file(std::string("s") + ext);
    write_mesh(sphere, path);
    auto back = read_mesh(path);
    ASSERT_EQ(back.num_vertices(), sphere.num_vertices()) << ext;
    ASSERT_EQ(back.num_faces(), sphere.num_faces()) << ext;
    if (std::string(ext) != ".stl") {  // STL re-indexes vertices when merging
      for (int f = 0; f < int(sphere.num_faces()); ++f) ASSERT_EQ(back.face_vertices(f), sphere.face_vertices(f));
      for (int v = 0; v < int(sphere.num_vertices()); ++v)
        ASSERT_LT((back.point(v) - sphere.point(v)).norm(), 1e-6) << ext;
    }
    if (std::string(ext) == ".ply" || std::string(ext) == ".off") {
      ASSERT_EQ(back.vertex_colors.size(), sphere.num_vertices()) << ext;
      EXPECT_NEAR(back.vertex_colors[3][1], 0.5, 1.0 / 255) << ext;
    }
  }
  EXPECT_THROW(write_mesh(sphere, d.file("s.xyz")), IoError);
  EXPECT_THROW(write_mesh(sphere, d.file("nofolder/s.ply")), IoError);
}

TEST(WriteMesh, ObjWithTextureRoundTrip) {
  TempDir d;
  auto grid = fixtures::flat_grid(2, 2);
  for (int f = 0; f < int(grid.num_faces()); ++f)
    for (int v : grid.face_vertices(f)) grid.corner_uvs.push_back(Vec2(grid.point(v)[0], grid.point(v)[1]));
  grid.texture = checker(8, 8);
  grid.texture_name = "orig.png";
  write_mesh(grid, d.file("g.obj"));
  EXPECT_TRUE(fs::exists(d.file("g_texture.png")));
  auto back = read_mesh(d.file("g.obj"));
  EXPECT_EQ(back.texture.width, 8);
  EXPECT_EQ(back.texture_name, "g_texture.png");
  ASSERT_EQ(back.corner_uvs.size(), grid.corner_uvs.size());
  for (std::size_t i = 0; i < grid.corner_uvs.size(); ++i)
    EXPECT_LT((back.corner_uvs[i] - grid.corner_uvs[i]).norm(), 1e-6) << i;
}

TEST(WriteMesh, PartitionPly) {
  TempDir d;
  auto cube = fixtures::unit_cube();
  Partition p;
  p.num_regions = 6;
  for (int f = 0; f < 12; ++f) p.labels.push_back(f / 2);
  write_partition_ply(cube, p, d.file("p.ply"));
  std::ifstream in(d.file("p.ply"), std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(all, HasSubstr("property int region"));
  EXPECT_THAT(all, HasSubstr("property uchar red"));
  EXPECT_THAT(all, HasSubstr("element face 12"));
  p.labels.pop_back();
  try {
    write_partition_ply(cube, p, d.file("q.ply"));
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("11 labels but the mesh has 12 faces"));
  }
}

// --- the real meshes of data/ (counts from data/README.md) ----------------------------------

struct DataCase {
  const char* file;
  std::size_t vertices, faces, boundary_edges;
  double bbox_diagonal;
  bool uvs;
};

class DataMeshes : public testing::TestWithParam<DataCase> {};

TEST_P(DataMeshes, CountsMatchReadme) {
  const auto& c = GetParam();
  const TriMesh& m = fixtures::data_mesh(c.file);
  EXPECT_EQ(m.num_vertices(), c.vertices);
  EXPECT_EQ(m.num_faces(), c.faces);
  std::size_t boundary = 0;
  for (auto eh : m.mesh.edges()) boundary += m.mesh.is_boundary(eh);
  EXPECT_EQ(boundary, c.boundary_edges);
  EXPECT_NEAR(m.bbox_diagonal(), c.bbox_diagonal, 1e-5 * c.bbox_diagonal);
  EXPECT_EQ(m.corner_uvs.size(), c.uvs ? 3 * c.faces : 0u);
  for (int f = 0; f < int(m.num_faces()); f += 97) EXPECT_NEAR(m.face_normal(f).norm(), 1.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    Data, DataMeshes,
    testing::Values(DataCase{"bunny_small.obj", 1839, 3674, 0, 15.7572, false},
                    DataCase{"bunny_closed.obj", 29834, 59664, 0, 2.49096, false},
                    DataCase{"bun_zipper.ply", 35947, 69451, 223, 0.250246, false},
                    DataCase{"demosthenes_lowres.obj", 8394, 16719, 67, 3.56065, false},
                    DataCase{"fandisk.obj", 6475, 12946, 0, 7.61559, false},
                    DataCase{"spot_triangulated.obj", 2930, 5856, 0, 2.58809, true},
                    DataCase{"blub_triangulated.obj", 7106, 14208, 0, 3.67903, true}),
    [](const auto& info) {
      std::string n = info.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(DataMeshesExtra, SpotUVsAndTexture) {
  LoadMeshOptions o;
  o.texture = "spot_texture.png";
  auto m = read_mesh(fixtures::data_path("spot_triangulated.obj"), o);
  EXPECT_EQ(m.texture.width, 1024);
  EXPECT_EQ(m.texture.height, 1024);
  EXPECT_EQ(m.texture.channels, 3);
  EXPECT_EQ(m.texture_name, "spot_texture.png");
  // data/README.md: 3,225 distinct vt, u down to -0.052, v up to 1.00065
  std::set<std::pair<double, double>> distinct;
  double umin = 1, vmax = 0;
  for (auto& uv : m.corner_uvs) {
    distinct.insert({uv[0], uv[1]});
    umin = std::min(umin, uv[0]);
    vmax = std::max(vmax, uv[1]);
  }
  EXPECT_EQ(distinct.size(), 3225u);
  EXPECT_NEAR(umin, -0.052, 1e-3);
  EXPECT_NEAR(vmax, 1.00065, 1e-5);
}

TEST(DataMeshesExtra, BlubUVsAndTexture) {
  LoadMeshOptions o;
  o.texture = "blub_texture.png";
  auto m = read_mesh(fixtures::data_path("blub_triangulated.obj"), o);
  EXPECT_EQ(m.texture.width, 2048);
  EXPECT_EQ(m.texture.height, 2048);
  std::set<std::pair<double, double>> distinct;
  for (auto& uv : m.corner_uvs) distinct.insert({uv[0], uv[1]});
  EXPECT_EQ(distinct.size(), 7317u);
}

TEST(DataMeshesExtra, BunZipperUnreferencedVertices) {
  LoadMeshOptions o;
  o.remove_unreferenced = true;
  auto l = load_mesh_file(fixtures::data_path("bun_zipper.ply"), o);
  EXPECT_EQ(l.mesh.num_vertices(), 35947u - 1113u);
  EXPECT_EQ(l.repairs.unreferenced_removed, 1113);
  EXPECT_EQ(l.mesh.num_faces(), 69451u);
}

// --- nodes -----------------------------------------------------------------------------------

Registry& registry() {
  static Registry r = [] {
    Registry x;
    register_all(x);
    return x;
  }();
  return r;
}

TEST(LoadMeshNode, CacheKey) {
  TempDir d;
  write_mesh(fixtures::unit_cube(), d.file("cube.ply"));
  auto graph = [&](const std::string& params) {
    return load_graph_text("inputs:\n  mesh: cube.ply\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}" +
                               params + "}\n",
                           "t.yaml", d.path(), registry());
  };
  Cache cache("");
  Executor ex(registry(), cache);
  auto k0 = ex.keys(graph(""))["load"];
  EXPECT_EQ(ex.keys(graph(""))["load"], k0);
  EXPECT_NE(ex.keys(graph(", params: {repair: true}"))["load"], k0);
  EXPECT_NE(ex.keys(graph(", params: {texture: t.png}"))["load"], k0);
  // the key follows the file's content, not its name or folder
  fs::copy_file(d.file("cube.ply"), d.file("other.ply"));
  auto other = load_graph_text("inputs:\n  mesh: other.ply\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n",
                               "t.yaml", d.path(), registry());
  EXPECT_EQ(ex.keys(other)["load"], k0);
}

TEST(LoadMeshNode, RunsAndReportsBadInput) {
  TempDir d;
  d.write("bowtie.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n3 0 1 2\n3 0 3 4\n");
  auto g = load_graph_text(
      "inputs:\n  mesh: bowtie.off\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n", "t.yaml",
      d.path(), registry());
  Cache cache("");
  Executor ex(registry(), cache);
  ExecOptions eo;
  eo.progress = eo.summary = false;
  eo.throw_on_failure = false;
  auto rep = ex.run(g, eo);
  ASSERT_NE(rep.node("load"), nullptr);
  EXPECT_EQ(rep.node("load")->status, NodeStatus::Failed);
  EXPECT_THAT(rep.node("load")->error, AllOf(HasSubstr("bowtie.off"), HasSubstr("non-manifold vertex")));

  auto g2 = load_graph_text(
      "inputs:\n  mesh: bowtie.off\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}, params: {repair: true}}\n",
      "t.yaml", d.path(), registry());
  auto rep2 = ex.run(g2, eo);
  ASSERT_TRUE(rep2.ok());
  auto& mesh = value_as<TriMesh>(*rep2.values.at("load").at("mesh"));
  EXPECT_EQ(mesh.num_vertices(), 6u);
}

TEST(SaveMeshNode, WritesIntoOutDir) {
  TempDir d;
  write_mesh(fixtures::tetrahedron(), d.file("t.off"));
  auto text = std::string("inputs:\n  mesh: t.off\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n") +
              "  save: {type: save-mesh, in: {mesh: load.mesh}, params: {file: sub/t.obj}}\n";
  auto g = load_graph_text(text, "t.yaml", d.path(), registry());
  Cache cache("");
  Executor ex(registry(), cache);
  ExecOptions eo;
  eo.progress = eo.summary = false;
  eo.out_dir = d.path() / "out";
  auto rep = ex.run(g, eo);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ(read_mesh((d.path() / "out/sub/t.obj").string()).num_faces(), 4u);

  // save_mesh itself: no output folder, escaping names
  auto tet = fixtures::tetrahedron();
  try {
    save_mesh(tet, "", {});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("--out DIR"));
  }
  SaveMeshParams p;
  p.file = "../x.ply";
  EXPECT_THROW(save_mesh(tet, d.path(), p), InvalidInput);
  p.file = "/tmp/x.ply";
  EXPECT_THROW(save_mesh(tet, d.path(), p), InvalidInput);
}

}  // namespace
}  // namespace patina
