// nodes/geometry/types.h: TriMesh helpers, make_trimesh, the cache serialization of every type (exact
// round trip) and the exporters.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "framework/registry.h"
#include "nodes/io/mesh_io.h"
#include "nodes/geometry/types.h"
#include "nodes/register.h"
#include "tests/fixtures/meshes.h"

namespace patina {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

Registry& registry() {
  static Registry r = [] {
    Registry x;
    register_types(x);
    register_value_exporters(x);
    return x;
  }();
  return r;
}

std::string serialize(const Value& v) {
  auto* t = registry().type(std::string(v.type_name()));
  EXPECT_NE(t, nullptr) << v.type_name();
  BinaryWriter w;
  t->write(v, w);
  return w.take();
}

ValuePtr deserialize(const std::string& type, const std::string& bytes) {
  BinaryReader r(bytes);
  auto v = registry().type(type)->read(r);
  EXPECT_TRUE(r.at_end()) << type;
  return v;
}

//! write -> read -> write gives the same bytes; returns the value read back
template <class T>
std::shared_ptr<const T> round_trip(const T& v) {
  auto a = serialize(v);
  auto back = deserialize(T::kTypeName, a);
  EXPECT_EQ(serialize(*back), a) << T::kTypeName;
  return std::static_pointer_cast<const T>(back);
}

// --- TriMesh helpers -------------------------------------------------------------------------

TEST(TriMesh, CubeMeasures) {
  auto cube = fixtures::unit_cube();
  EXPECT_EQ(cube.num_vertices(), 8u);
  EXPECT_EQ(cube.num_faces(), 12u);
  double area = 0;
  for (int f = 0; f < 12; ++f) area += cube.face_area(f);
  EXPECT_DOUBLE_EQ(area, 6.0);
  EXPECT_DOUBLE_EQ(cube.bbox_diagonal(), std::sqrt(3.0));
  EXPECT_NEAR(cube.mean_edge_length(), (12 + 6 * std::sqrt(2.0)) / 18, 1e-15);
  EXPECT_EQ(cube.face_vertices(0), (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(cube.face_centroid(0), Vec3(1, 2, 0) / 3.0);
  // closed, outward: the side's normal is the axis
  EXPECT_EQ(cube.face_normal(0), Vec3(0, 0, -1));
  EXPECT_EQ(cube.face_normal(11), Vec3(1, 0, 0));
}

TEST(TriMesh, FixturesAreValid) {
  struct C {
    TriMesh m;
    std::size_t v, f, boundary;
    bool closed_outward;
  };
  std::vector<C> cases;
  cases.push_back({fixtures::unit_cube(), 8, 12, 0, true});
  cases.push_back({fixtures::tetrahedron(), 4, 4, 0, true});
  cases.push_back({fixtures::flat_grid(4, 3), 20, 24, 14, false});
  cases.push_back({fixtures::icosphere(0), 12, 20, 0, true});
  cases.push_back({fixtures::icosphere(2), 162, 320, 0, true});
  cases.push_back({fixtures::uv_sphere(8, 12), 2 + 7 * 12, 2 * 7 * 12, 0, true});
  cases.push_back({fixtures::open_cylinder(12, 3), 48, 72, 24, false});
  for (auto& c : cases) {
    SCOPED_TRACE(c.m.source_name);
    EXPECT_EQ(c.m.num_vertices(), c.v);
    EXPECT_EQ(c.m.num_faces(), c.f);
    std::size_t boundary = 0;
    for (auto eh : c.m.mesh.edges()) boundary += c.m.mesh.is_boundary(eh);
    EXPECT_EQ(boundary, c.boundary);
    double volume = 0;
    for (int f = 0; f < int(c.m.num_faces()); ++f) {
      EXPECT_NEAR(c.m.face_normal(f).norm(), 1.0, 1e-12);
      auto v = c.m.face_vertices(f);
      volume += OpenMesh::dot(c.m.point(v[0]), OpenMesh::cross(c.m.point(v[1]), c.m.point(v[2]))) / 6;
    }
    if (c.closed_outward) EXPECT_GT(volume, 0);
  }
  // grid normals +z, cylinder normals outward
  auto grid = fixtures::flat_grid();
  for (int f = 0; f < int(grid.num_faces()); ++f) EXPECT_EQ(grid.face_normal(f), Vec3(0, 0, 1));
  auto cyl = fixtures::open_cylinder();
  for (int f = 0; f < int(cyl.num_faces()); ++f) {
    auto c = cyl.face_centroid(f);
    EXPECT_GT(OpenMesh::dot(cyl.face_normal(f), Vec3(c[0], c[1], 0)), 0);
  }
}

TEST(TriMesh, JitterIsDeterministic) {
  auto a = fixtures::jittered(fixtures::icosphere(1), 0.1, 7);
  auto b = fixtures::jittered(fixtures::icosphere(1), 0.1, 7);
  auto c = fixtures::jittered(fixtures::icosphere(1), 0.1, 8);
  EXPECT_EQ(a.point(5), b.point(5));
  EXPECT_NE(a.point(5), c.point(5));
}

TEST(MakeTrimesh, RejectsBadInput) {
  std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  try {
    make_trimesh(p, {{0, 1, 3}});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("face 0 refers to vertex 3"));
  }
  EXPECT_THROW(make_trimesh(p, {{0, 1, 1}}), InvalidInput);
  EXPECT_THROW(make_trimesh({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}, {{0, 1, 2}}), InvalidInput);
  // two faces traversing edge 0-1 the same way
  try {
    make_trimesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 1, 3}});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("face 1"));
  }
}

TEST(UpdateFaceNormals, ZeroForDegenerateFaces) {
  auto m = make_trimesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 3, 1}});
  EXPECT_EQ(m.face_normal(0), Vec3(0, 0, 0));
  EXPECT_EQ(m.face_normal(1), Vec3(0, 0, -1));
}

// --- serialization ---------------------------------------------------------------------------

TEST(Serialization, TriMeshExactRoundTrip) {
  auto m = fixtures::jittered(fixtures::icosphere(2), 0.2, 3);
  m.vertex_colors.assign(m.num_vertices(), Vec3(0.25, 0.5, 1.0 / 3));
  for (int f = 0; f < int(m.num_faces()); ++f)
    for (int k = 0; k < 3; ++k) m.corner_uvs.push_back(Vec2(f * 0.001, k / 3.0));
  m.texture.width = 3, m.texture.height = 2, m.texture.channels = 4;
  m.texture.pixels.assign(24, 0.125f);
  m.texture_name = "t.png";
  m.source_name = "sphere.obj";
  auto back = round_trip(m);
  ASSERT_EQ(back->num_faces(), m.num_faces());
  for (int f = 0; f < int(m.num_faces()); ++f) {
    ASSERT_EQ(back->face_vertices(f), m.face_vertices(f));
    ASSERT_EQ(back->face_normal(f), m.face_normal(f));
  }
  for (int v = 0; v < int(m.num_vertices()); ++v) ASSERT_EQ(back->point(v), m.point(v));
  EXPECT_EQ(back->vertex_colors, m.vertex_colors);
  EXPECT_EQ(back->corner_uvs, m.corner_uvs);
  EXPECT_EQ(back->texture.pixels, m.texture.pixels);
  EXPECT_EQ(back->texture_name, "t.png");
  EXPECT_EQ(back->source_name, "sphere.obj");
  // real scan with isolated vertices
  auto& bunny = fixtures::data_mesh("bun_zipper.ply");
  EXPECT_EQ(round_trip(bunny)->num_vertices(), bunny.num_vertices());
}

TEST(Serialization, OtherTypesRoundTrip) {
  Image img;
  img.width = 2, img.height = 1, img.channels = 3;
  img.pixels = {0, 0.5f, 1, 0.25f, 0.75f, 0.1f};
  EXPECT_EQ(round_trip(img)->pixels, img.pixels);

  FaceField ff;
  ff.values = {{1, 0, 0}, {0, 0.6, 0.8}};
  EXPECT_EQ(round_trip(ff)->values, ff.values);

  Partition p;
  p.labels = {0, 0, 1, 2};
  p.num_regions = 3;
  p.regions.resize(3);
  p.regions[1] = {{0, 0, 1}, {1, 2, 3}, 0.5, 1, 0};
  auto pb = round_trip(p);
  EXPECT_EQ(pb->labels, p.labels);
  EXPECT_EQ(pb->num_regions, 3);
  EXPECT_EQ(pb->regions[1].center, Vec3(1, 2, 3));
  EXPECT_EQ(pb->regions[1].parent, 0);
  EXPECT_EQ(pb->regions[0].parent, -1);

  Generators g;
  g.seeds = {{3, 1, {0.5, 0.25, 0}}, {7, 2, {1, 1, 1}}};
  auto gb = round_trip(g);
  ASSERT_EQ(gb->seeds.size(), 2u);
  EXPECT_EQ(gb->seeds[1].face, 7);
  EXPECT_EQ(gb->seeds[0].point, Vec3(0.5, 0.25, 0));

  Constraints c;
  c.edges = {{0, 1, Constraints::Tag::Feature}, {1, 5, Constraints::Tag::User}};
  c.curves = {{0, 1, 5}, {}};
  auto cb = round_trip(c);
  ASSERT_EQ(cb->edges.size(), 2u);
  EXPECT_EQ(cb->edges[1].tag, Constraints::Tag::User);
  EXPECT_EQ(cb->curves, c.curves);
}

TEST(Serialization, TruncatedEntryThrows) {
  auto bytes = serialize(fixtures::unit_cube());
  for (std::size_t cut : {std::size_t(0), std::size_t(10), bytes.size() / 2, bytes.size() - 1}) {
    BinaryReader r(std::string_view(bytes).substr(0, cut));
    EXPECT_THROW(registry().type("TriMesh")->read(r), IoError) << cut;
  }
  Constraints c;
  c.edges = {{0, 1, Constraints::Tag::Feature}};
  auto cbytes = serialize(c);
  cbytes[8 + 16] = 9;  // tag
  BinaryReader r(cbytes);
  EXPECT_THROW(registry().type("Constraints")->read(r), IoError);
}

// --- exporters -------------------------------------------------------------------------------

class ExportDir : public testing::Test {
 protected:
  ExportDir() {
    dir_ = fs::temp_directory_path() / ("patina_types_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  ~ExportDir() override { fs::remove_all(dir_); }
  fs::path file(const std::string& n) const { return dir_ / n; }
  void export_as(const Value& v, const std::string& ext, const fs::path& p) {
    auto* fn = registry().exporter(std::string(v.type_name()), ext);
    ASSERT_NE(fn, nullptr) << v.type_name() << ext;
    (*fn)(v, p);
  }
  static nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }
  fs::path dir_;
};

TEST_F(ExportDir, EveryTypeExports) {
  auto cube = fixtures::unit_cube();
  for (const char* ext : {".ply", ".obj", ".off", ".stl"}) {
    export_as(cube, ext, file(std::string("c") + ext));
    EXPECT_EQ(read_mesh(file(std::string("c") + ext).string()).num_faces(), 12u) << ext;
  }
  Partition p;
  p.num_regions = 2;
  p.labels = {0, 1, 1};
  p.regions.resize(2);
  export_as(p, ".json", file("p.json"));
  EXPECT_EQ(read_json(file("p.json"))["labels"], nlohmann::json({0, 1, 1}));
  export_as(p, ".csv", file("p.csv"));
  std::ifstream csv(file("p.csv"));
  std::string all((std::istreambuf_iterator<char>(csv)), {});
  EXPECT_EQ(all, "face,region\n0,0\n1,1\n2,1\n");

  FaceField ff;
  ff.values = {{0, 0, 1}};
  export_as(ff, ".json", file("f.json"));
  EXPECT_EQ(read_json(file("f.json"))["values"][0][2], 1.0);

  Generators g;
  g.seeds = {{2, 0, {0.5, 0.5, 0}}};
  export_as(g, ".json", file("g.json"));
  EXPECT_EQ(read_json(file("g.json"))["seeds"][0]["face"], 2);
  export_as(g, ".ply", file("g.ply"));
  EXPECT_TRUE(fs::file_size(file("g.ply")) > 0);

  Constraints c;
  c.edges = {{0, 1, Constraints::Tag::Boundary}};
  c.curves = {{0, 1}};
  export_as(c, ".json", file("c.json"));
  auto cj = read_json(file("c.json"));
  EXPECT_EQ(cj["edges"][0][2], "boundary");
  EXPECT_EQ(cj["curves"][0], nlohmann::json({0, 1}));

  Image img;
  img.width = 2, img.height = 2, img.channels = 3;
  img.pixels.assign(12, 0.5f);
  export_as(img, ".png", file("i.png"));
  auto back = read_image(file("i.png").string());
  EXPECT_EQ(back.width, 2);
  EXPECT_NEAR(back.pixels[0], 0.5, 1.0 / 255);
}

TEST_F(ExportDir, PartitionPlyUsesProducersMesh) {
  auto* fn = registry().context_exporter("Partition", ".ply");
  ASSERT_NE(fn, nullptr);
  auto cube = std::make_shared<TriMesh>(fixtures::unit_cube());
  Partition p;
  p.num_regions = 1;
  p.labels.assign(12, 0);
  NodeInputs producer({{"mesh", cube}});
  (*fn)(p, producer, file("p.ply"));
  EXPECT_GT(fs::file_size(file("p.ply")), 12u * 13);
  try {
    (*fn)(p, NodeInputs(), file("q.ply"));
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("no TriMesh input"));
  }
}

}  // namespace
}  // namespace patina
