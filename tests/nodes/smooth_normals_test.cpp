// smooth-normals: unit length, 0 passes = face normals, flat stays flat, noise goes down,
// thread-count independence, bad input, cache key.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include <tbb/global_control.h>

#include "framework/cache.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "nodes/register.h"
#include "nodes/segmentation/smooth_normals.h"
#include "tests/fixtures/meshes.h"

namespace patina {
namespace {
using ::testing::HasSubstr;

//! mean angle (radians) between the field and the exact sphere normal at face centroids
double mean_error_on_sphere(const TriMesh& m, const std::vector<Vec3>& n) {
  double sum = 0;
  for (int f = 0; f < int(m.num_faces()); ++f) {
    Vec3 truth = m.face_centroid(f).normalized();
    sum += std::acos(std::clamp(OpenMesh::dot(n[f], truth), -1.0, 1.0));
  }
  return sum / double(m.num_faces());
}

TEST(SmoothNormals, UnitLength) {
  auto m = fixtures::jittered(fixtures::icosphere(3), 0.3, 11);
  auto n = smooth_normals(m);
  ASSERT_EQ(n.values.size(), m.num_faces());
  for (auto& v : n.values) EXPECT_NEAR(v.norm(), 1.0, 1e-12);
}

TEST(SmoothNormals, ZeroIterationsAreFaceNormals) {
  auto m = fixtures::jittered(fixtures::icosphere(2), 0.3, 2);
  auto n = smooth_normals(m, {.iterations = 0});
  for (int f = 0; f < int(m.num_faces()); ++f) EXPECT_EQ(n.values[f], m.face_normal(f));
}

TEST(SmoothNormals, FlatGridStaysFlat) {
  auto n = smooth_normals(fixtures::flat_grid(10, 7), {.iterations = 25});
  for (auto& v : n.values) EXPECT_EQ(v, Vec3(0, 0, 1));
}

TEST(SmoothNormals, NoiseDecreases) {
  auto m = fixtures::jittered(fixtures::icosphere(4), 0.25, 5);
  double e0 = mean_error_on_sphere(m, smooth_normals(m, {.iterations = 0}).values);
  double e1 = mean_error_on_sphere(m, smooth_normals(m, {.iterations = 1}).values);
  double e10 = mean_error_on_sphere(m, smooth_normals(m, {.iterations = 10}).values);
  EXPECT_LT(e1, e0);
  EXPECT_LT(e10, e1);
  EXPECT_LT(e10, 0.5 * e0);
}

TEST(SmoothNormals, SameWithAnyThreadCount) {
  auto m = fixtures::jittered(fixtures::icosphere(5), 0.2, 9);  // 20480 faces: several chunks
  std::vector<Vec3> one, two, arena;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = smooth_normals(m).values;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = smooth_normals(m).values;
  }
  arena = smooth_normals(m, {.iterations = 10, .threads = 2}).values;
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t f = 0; f < one.size(); ++f) {
    ASSERT_EQ(one[f], two[f]) << f;
    ASSERT_EQ(one[f], arena[f]) << f;
  }
}

TEST(SmoothNormals, OpenMeshBoundaryAndRealScan) {
  // boundary faces have fewer neighbours; still unit and close to the cylinder's normal
  auto cyl = fixtures::open_cylinder(24, 6);
  auto n = smooth_normals(cyl);
  for (int f = 0; f < int(cyl.num_faces()); ++f) {
    auto c = cyl.face_centroid(f);
    EXPECT_GT(OpenMesh::dot(n.values[f], Vec3(c[0], c[1], 0).normalized()), 0.95);
  }
  auto& bunny = fixtures::data_mesh("bunny_small.obj");
  auto b = smooth_normals(bunny);
  for (auto& v : b.values) ASSERT_NEAR(v.norm(), 1.0, 1e-12);
}

TEST(SmoothNormals, RejectsBadInput) {
  TriMesh empty;
  empty.source_name = "nothing.obj";
  try {
    smooth_normals(empty);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("'nothing.obj' has no faces"));
  }
  try {
    smooth_normals(fixtures::tetrahedron(), {.iterations = -1});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("iterations must be in [0, 1000], got -1"));
  }
}

TEST(SmoothNormalsNode, CacheKey) {
  Registry reg;
  register_all(reg);
  auto dir = std::filesystem::temp_directory_path() / ("patina_sn_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_mesh(fixtures::tetrahedron(), (dir / "t.off").string());
  auto graph = [&](const std::string& params) {
    return load_graph_text("inputs:\n  mesh: t.off\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
                           "  sn: {type: smooth-normals, in: {mesh: load.mesh}" +
                               params + "}\n",
                           "t.yaml", dir, reg);
  };
  Cache cache("");
  Executor ex(reg, cache);
  auto k = ex.keys(graph(""));
  EXPECT_EQ(ex.keys(graph(", params: {iterations: 10}"))["sn"], k["sn"]);  // the default
  EXPECT_NE(ex.keys(graph(", params: {iterations: 3}"))["sn"], k["sn"]);
  EXPECT_EQ(ex.keys(graph(", params: {threads: 1}"))["sn"], k["sn"]);
  EXPECT_EQ(ex.keys(graph(", params: {iterations: 3}"))["load"], k["load"]);
  // and it runs
  ExecOptions eo;
  eo.progress = eo.summary = false;
  auto rep = ex.run(graph(""), eo);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ(value_as<FaceField>(*rep.values.at("sn").at("normals")).values.size(), 4u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace patina
