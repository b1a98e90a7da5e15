#include <algorithm>
#include "nodes/metrics/metrics.h"

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include <unistd.h>

#include <gtest/gtest.h>

#include "framework/cache.h"
#include "framework/errors.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "nodes/metrics/mesh_measures.h"
#include "nodes/metrics/shape_number.h"
#include "nodes/register.h"
#include "tests/fixtures/meshes.h"

using namespace patina;
using nlohmann::json;

namespace {

TriMesh trimesh(const TriangleSoup& s) {
  TriMesh t;
  for (const auto& p : s.points) t.mesh.add_vertex(p);
  for (const auto& f : s.triangles)
    t.mesh.add_face(OMesh::VertexHandle(f[0]), OMesh::VertexHandle(f[1]), OMesh::VertexHandle(f[2]));
  return t;
}

std::vector<Vec3> cube_points(double s = 1.0) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.push_back(Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * s);
  return p;
}
const std::vector<std::array<int, 4>> kCubeQuads = {
    {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

// the unit cube with each face split into 2 x 2 planar quads (24 quads, 26 vertices)
MultiresSurface cube_surface() {
  MultiresSurface m;
  MultiresSurface::Level l0{cube_points(), kCubeQuads};
  MultiresSurface::Level l1;
  l1.points = l0.points;
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    auto k = std::minmax(a, b);
    if (auto it = mid.find(k); it != mid.end()) return it->second;
    l1.points.push_back((l0.points[a] + l0.points[b]) * 0.5);
    return mid[k] = int(l1.points.size()) - 1;
  };
  for (const auto& q : kCubeQuads) {
    const int c = int(l1.points.size());
    l1.points.push_back((l0.points[q[0]] + l0.points[q[1]] + l0.points[q[2]] + l0.points[q[3]]) * 0.25);
    const int e[4] = {midpoint(q[0], q[1]), midpoint(q[1], q[2]), midpoint(q[2], q[3]),
                      midpoint(q[3], q[0])};
    for (int k = 0; k < 4; ++k) l1.faces.push_back({q[k], e[k], c, e[(k + 3) % 4]});
  }
  m.levels = {l0, l1};
  m.details = {{}, std::vector<Vec3>(l1.points.size(), Vec3(0, 0, 0))};
  return m;
}

// fixtures::flat_grid(n, n) at height z
TriangleSoup plane(int n, double z) {
  TriangleSoup s = soup_from_mesh(fixtures::flat_grid(n, n).mesh);
  for (auto& p : s.points) p[2] = z;
  return s;
}

QuadMesh cube_quads(bool with_shape_numbers) {
  QuadMesh q;
  q.points = cube_points();
  q.faces = kCubeQuads;
  q.face_coarse = {0, 1, 2, 3, 4, 5};
  if (with_shape_numbers) q.shape_numbers.assign(6, 1.0);
  return q;
}

}  // namespace

TEST(Metrics, ScaledCubeAgainstCube) {
  const TriMesh in = trimesh(soup_from_quads(cube_points(), kCubeQuads));
  const TriMesh out = trimesh(soup_from_quads(cube_points(1.1), kCubeQuads));
  MetricsParams p;
  p.samples = 20000;
  const MetricsResult r = compute_metrics(in, nullptr, nullptr, nullptr, &out, p);
  const json& m = r.metrics;
  EXPECT_EQ(m["input_faces"], 12);
  EXPECT_EQ(m["output_faces"], 12);
  EXPECT_EQ(m["output_source"], "output");
  ASSERT_TRUE(m["volume_ratio"].is_number());
  EXPECT_NEAR(m["volume_ratio"].get<double>(), 1.1 * 1.1 * 1.1, 1e-14);
  EXPECT_TRUE(m["volume_ratio_reason"].is_null());
  EXPECT_NEAR(m["volume"]["input"]["volume"].get<double>(), 1.0, 1e-15);
  const json& h = m["hausdorff"];
  // the far corner (1,1,1) -> (1.1,1.1,1.1): backward max = 0.1 sqrt(3); forward 0.1 at most
  EXPECT_NEAR(h["max_sampled_abs"].get<double>(), 0.1 * std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(h["backward"]["max_sampled_abs"].get<double>(), 0.1 * std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(h["forward"]["max_sampled_abs"].get<double>(), 0.1, 1e-14);
  EXPECT_NEAR(h["max_sampled_pct_diag"].get<double>(), 100 * 0.1 * std::sqrt(3.0) / std::sqrt(3.0), 1e-12);
  EXPECT_LT(h["max_sampled_pct_metro"].get<double>(), h["max_sampled_pct_diag"].get<double>());
  // certified: the far corner is the maximum, bracketed within 1 %
  EXPECT_LE(h["max_lower_abs"].get<double>(), 0.1 * std::sqrt(3.0) * (1 + 1e-12));
  EXPECT_GE(h["max_upper_abs"].get<double>(), 0.1 * std::sqrt(3.0));
  EXPECT_LE(h["max_upper_abs"].get<double>() - h["max_lower_abs"].get<double>(),
            0.01 * h["max_lower_abs"].get<double>());
  EXPECT_EQ(h["max_at"]["direction"], "backward");
  EXPECT_EQ(h["max_at"]["surface"], "output");
  EXPECT_NEAR(h["max_at"]["point"][0].get<double>(), 1.1, 1e-12);
  EXPECT_TRUE(h["certified"]["converged"].get<bool>());
  for (const char* k : {"max_sampled_abs", "mean_abs", "rms_abs", "max_sampled_pct_diag", "mean_pct_diag",
                        "rms_pct_diag", "max_sampled_pct_metro", "max_lower_abs", "max_upper_abs",
                        "max_lower_pct_diag", "max_upper_pct_diag", "max_upper_pct_metro"}) {
    EXPECT_TRUE(h[k].is_number()) << k;
    EXPECT_TRUE(h["forward"][k].is_number()) << k;
    EXPECT_TRUE(h["backward"][k].is_number()) << k;
  }
  EXPECT_LE(h["mean_abs"].get<double>(), h["rms_abs"].get<double>());
  EXPECT_LE(h["rms_abs"].get<double>(), h["max_sampled_abs"].get<double>());
  EXPECT_EQ(h["forward"]["samples"], 20000);
  // error field: the output's vertices, each the largest error of the samples around it
  ASSERT_EQ(r.error.points.size(), 8u);
  ASSERT_EQ(r.error.error.size(), 8u);
  EXPECT_EQ(r.error.triangles.size(), 12u);
  EXPECT_EQ(*std::max_element(r.error.error.begin(), r.error.error.end()), h["max_sampled_abs"].get<double>());
  EXPECT_NEAR(r.error.error[7], 0.1 * std::sqrt(3.0), 1e-14);  // (1.1,1.1,1.1)
  // (0,0,0) stays put, but its faces move away from the input towards their far corners
  EXPECT_GT(r.error.error[0], 0.0);
  EXPECT_LT(r.error.error[0], r.error.error[7]);
  EXPECT_NEAR(r.error.normalizer, std::sqrt(3.0), 1e-15);
  EXPECT_TRUE(m["coarse_faces"].is_null());
  EXPECT_TRUE(m["level_faces"].is_null());
  EXPECT_TRUE(m["shape_histogram"].is_null());
}

TEST(Metrics, SurfaceQuadsAndCoarse) {
  const TriMesh in = trimesh(soup_from_quads(cube_points(), kCubeQuads));
  const MultiresSurface surf = cube_surface();
  const QuadMesh quads = cube_quads(true);
  PolyMesh coarse;
  coarse.points = cube_points();
  for (const auto& q : kCubeQuads) coarse.faces.push_back({q[0], q[1], q[2], q[3]});
  MetricsParams p;
  p.samples = 5000;
  const MetricsResult r = compute_metrics(in, &surf, &quads, &coarse, nullptr, p);
  const json& m = r.metrics;
  EXPECT_EQ(m["output_source"], "surface");
  EXPECT_EQ(m["output_faces"], 48);  // 24 quads split
  EXPECT_EQ(m["coarse_faces"], 6);
  EXPECT_EQ(m["level_faces"], json::array({6, 24}));
  EXPECT_NEAR(m["hausdorff"]["max_sampled_abs"].get<double>(), 0.0, 1e-15);  // the same surface
  EXPECT_NEAR(m["volume_ratio"].get<double>(), 1.0, 1e-15);
  EXPECT_EQ(m["h0_source"], "quads");
  EXPECT_EQ(m["shape_histogram"]["counts"], json::array({6, 0, 0, 0, 0, 0}));
  EXPECT_EQ(m["valence_histogram"]["bins"], json::array({"3"}));
  EXPECT_EQ(m["valence_histogram"]["counts"], json::array({8}));
  const auto counts = m["valence_histogram"]["counts"].get<std::vector<long long>>();
  EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), 0LL), (long long)quads.points.size());
  EXPECT_EQ(r.error.points.size(), surf.levels.back().points.size());
}

TEST(Metrics, ShapeNumbersComputedWhenMissing) {
  // M_H0 from the surface's level 0, shape numbers through quad_shape_number (domain module)
  const TriMesh in = trimesh(soup_from_quads(cube_points(), kCubeQuads));
  const MultiresSurface surf = cube_surface();
  MetricsParams p;
  p.samples = 2000;
  const MetricsResult r = compute_metrics(in, &surf, nullptr, nullptr, nullptr, p);
  EXPECT_EQ(r.metrics["h0_source"], "surface.levels[0]");
  // a square's shape number is 1: the six unit squares fill the first bin
  EXPECT_EQ(r.metrics["shape_histogram"]["counts"], json::array({6, 0, 0, 0, 0, 0}));
  EXPECT_NEAR(r.metrics["shape_stats"]["max"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(quad_shape_number({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), 1.0, 1e-15);
}

TEST(Metrics, OpenInputHasNoVolumeRatio) {
  const TriMesh in = trimesh(plane(8, 0.0));
  const TriMesh out = trimesh(plane(5, 0.25));
  MetricsParams p;
  p.samples = 5000;
  const MetricsResult r = compute_metrics(in, nullptr, nullptr, nullptr, &out, p);
  EXPECT_TRUE(r.metrics["volume_ratio"].is_null());
  EXPECT_EQ(r.metrics["volume_ratio_reason"], "input not closed: 32 boundary edges");
  EXPECT_FALSE(r.metrics["volume"]["input"]["closed"].get<bool>());
  EXPECT_NEAR(r.metrics["hausdorff"]["max_sampled_abs"].get<double>(), 0.25, 1e-14);
  // parallel planes 0.25 apart: the certified bracket holds 0.25 and is within 1 %
  EXPECT_NEAR(r.metrics["hausdorff"]["max_lower_abs"].get<double>(), 0.25, 1e-14);
  EXPECT_GE(r.metrics["hausdorff"]["max_upper_abs"].get<double>(), 0.25);
  EXPECT_LE(r.metrics["hausdorff"]["max_upper_abs"].get<double>(), 0.25 * 1.01);
  EXPECT_NEAR(r.metrics["hausdorff"]["mean_abs"].get<double>(), 0.25, 1e-14);
}

TEST(Metrics, NoOutputSurface) {
  const TriMesh in = trimesh(plane(3, 0.0));
  const QuadMesh quads = cube_quads(true);
  const MetricsResult r = compute_metrics(in, nullptr, &quads, nullptr, nullptr);
  EXPECT_TRUE(r.metrics["hausdorff"].is_null());
  EXPECT_TRUE(r.metrics["volume_ratio"].is_null());
  EXPECT_EQ(r.metrics["volume_ratio_reason"], "no output surface connected");
  EXPECT_TRUE(r.error.points.empty());
  EXPECT_TRUE(r.metrics["valence_histogram"].is_object());
}

TEST(Metrics, RejectsBadInput) {
  const TriMesh empty;
  try {
    compute_metrics(empty, nullptr, nullptr, nullptr, nullptr);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("input mesh has no faces"), std::string::npos) << e.what();
  }
  const TriMesh in = trimesh(plane(3, 0.0));
  QuadMesh bad = cube_quads(true);
  bad.faces[2][1] = 42;
  try {
    compute_metrics(in, nullptr, &bad, nullptr, nullptr);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("M_H0 quad 2 refers to vertex 42"), std::string::npos)
        << e.what();
  }
  MultiresSurface no_levels;
  EXPECT_THROW(compute_metrics(in, &no_levels, nullptr, nullptr, nullptr), InvalidInput);
}

// a struct handed to the kernel directly meets the catalogue's bounds
TEST(Metrics, RejectsParametersOutsideTheirRange) {
  const TriMesh in = trimesh(plane(3, 0.0));
  auto message = [&](const MetricsParams& p) {
    try {
      compute_metrics(in, nullptr, nullptr, nullptr, &in, p);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  MetricsParams p;
  p.samples = 0;
  EXPECT_EQ(message(p), "metrics: samples must be in [1, 1e+08], got 0");
  p = {};
  p.tolerance = 0;
  EXPECT_EQ(message(p).rfind("metrics: tolerance must be in [1e-06, 1], got ", 0), 0u) << message(p);
}

TEST(ErrorField, SerializationRoundTripAndPly) {
  ErrorField f;
  f.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5}};
  f.triangles = {{0, 1, 2}};
  f.error = {0.0, 0.25, 1e-300};
  f.normalizer = 3.5;
  BinaryWriter w;
  write_error_field(f, w);
  BinaryReader rd(w.data());
  const auto g = read_error_field(rd);
  EXPECT_TRUE(rd.at_end());
  EXPECT_EQ(g->points, f.points);
  EXPECT_EQ(g->triangles, f.triangles);
  EXPECT_EQ(g->error, f.error);
  EXPECT_EQ(g->normalizer, f.normalizer);
  const std::string truncated = w.data().substr(0, w.data().size() - 5);
  BinaryReader rt(truncated);
  EXPECT_THROW(read_error_field(rt), IoError);

  const auto path = std::filesystem::temp_directory_path() / "patina_error_field_test.ply";
  write_error_field_ply(f, path);
  std::ifstream in(path, std::ios::binary);
  std::string header, line;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("element vertex 3"), std::string::npos);
  EXPECT_NE(header.find("property double error"), std::string::npos);
  double v[4];
  in.seekg(0, std::ios::cur);
  in.seekg(static_cast<std::streamoff>(header.size() + std::string("end_header\n").size()) +
           4 * 8 * 1);
  in.read(reinterpret_cast<char*>(v), sizeof v);
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(v[3], 0.25);
  std::filesystem::remove(path);
  EXPECT_THROW(write_error_field_ply(f, "/nonexistent-dir/x.ply"), IoError);
}

// ---------------------------------------------------------------------------------------
// through the framework: cache keys and thread-count independence

namespace {

// Stand-ins for the other modules' types and the io module's loader, so the test does not
// depend on them having landed.
Registry test_registry() {
  Registry r;
  for (const char* t : {"TriMesh", "MultiresSurface", "QuadMesh", "PolyMesh"})
    if (!r.type(t)) r.add_type(ValueType{t, 1, "test stand-in", nullptr, nullptr});
  NodeSpec load;
  load.type = "test-load";
  load.doc = "OpenMesh reader (test)";
  load.inputs = {{"path", "File", "mesh file", false}};
  load.outputs = {{"mesh", "TriMesh", "", false}};
  load.params = {ParamSpec::real("scale", 1.0, 0.0, 10.0, "multiplies coordinates")};
  load.run = [](const NodeInputs& in, const ParamSet& ps, Context&) -> NodeOutputs {
    auto t = std::make_shared<TriMesh>();
    if (!OpenMesh::IO::read_mesh(t->mesh, in.get<FileValue>("path").path.string()))
      throw IoError("cannot read");
    const double s = ps.get_real("scale");
    for (auto v : t->mesh.vertices()) t->mesh.point(v) *= s;
    return {{"mesh", t}};
  };
  r.add_node(load);
  register_metrics_nodes(r);
  return r;
}

const char* kGraph = R"(
inputs:
  mesh: data/bunny_small.obj
nodes:
  a: {type: test-load, in: {path: inputs.mesh}}
  b: {type: test-load, in: {path: inputs.mesh}, params: {scale: 1.01}}
  m: {type: metrics, in: {mesh: a.mesh, output: b.mesh}, params: {samples: 30000}}
)";

Graph graph_with(const Registry& r, const std::vector<std::string>& sets = {}) {
  GraphOverrides o;
  o.sets = sets;
  return load_graph_text(kGraph, "metrics_test.yaml", PATINA_SOURCE_DIR, r, o);
}

}  // namespace

TEST(MetricsNode, CacheKey) {
  const Registry r = test_registry();
  ASSERT_NE(r.node("metrics"), nullptr);
  const Cache cache("");
  const Executor ex(r, cache);
  const auto base = ex.keys(graph_with(r)).at("m");
  EXPECT_EQ(ex.keys(graph_with(r)).at("m"), base);
  EXPECT_NE(ex.keys(graph_with(r, {"m.samples=30001"})).at("m"), base);
  EXPECT_NE(ex.keys(graph_with(r, {"m.seed=2"})).at("m"), base);
  EXPECT_EQ(ex.keys(graph_with(r, {"m.threads=1"})).at("m"), base);  // no_effect
  EXPECT_NE(ex.keys(graph_with(r, {"b.scale=1.02"})).at("m"), base);  // upstream change
}

TEST(MetricsNode, SameNumbersWithOneAndTwoThreads) {
  const Registry r = test_registry();
  const Cache cache("");
  const Executor ex(r, cache);
  json results[2];
  for (int t = 1; t <= 2; ++t) {
    ExecOptions o;
    o.threads = t;
    o.progress = o.summary = false;
    const RunReport rep = ex.run(graph_with(r, {"m.threads=" + std::to_string(t)}), o);
    ASSERT_TRUE(rep.ok());
    results[t - 1] = value_as<Metrics>(*rep.values.at("m").at("metrics")).data;
    const auto& err = value_as<ErrorField>(*rep.values.at("m").at("error"));
    EXPECT_EQ(err.error.size(), err.points.size());
  }
  EXPECT_EQ(results[0].dump(), results[1].dump());
  EXPECT_NEAR(results[0]["volume_ratio"].get<double>(), 1.01 * 1.01 * 1.01, 1e-9);
  EXPECT_GT(results[0]["hausdorff"]["max_upper_abs"].get<double>(), 0);
}

TEST(MetricsNode, Catalogue) {
  const Registry r = test_registry();
  const NodeSpec* s = r.node("metrics");
  ASSERT_NE(s, nullptr);
  EXPECT_TRUE(s->input("surface")->optional);
  EXPECT_FALSE(s->input("mesh")->optional);
  EXPECT_EQ(s->output("error")->type, "ErrorField");
  EXPECT_EQ(s->param("samples")->default_value, MetricsParams{}.samples);
  EXPECT_FALSE(s->param("threads")->affects_result);
  EXPECT_NE(r.exporter("ErrorField", ".ply"), nullptr);
}

TEST(Metrics, MeasuresExactlyTheExportedFinestTriangles) {
  // the finest level with stored diagonals (some against the shorter-diagonal rule): the
  // triangles metrics measures are those of the surface's .ply export, point for point
  const TriMesh in = trimesh(soup_from_quads(cube_points(), kCubeQuads));
  MultiresSurface surf = cube_surface();
  surf.finest_split.assign(surf.levels.back().faces.size(), 0);
  for (std::size_t f = 0; f < surf.finest_split.size(); f += 3) surf.finest_split[f] = 1;
  MetricsParams p;
  p.samples = 2000;
  const MetricsResult r = compute_metrics(in, &surf, nullptr, nullptr, nullptr, p);
  EXPECT_NE(r.metrics["output_triangulation"].get<std::string>().find("finest_split"), std::string::npos);
  const auto dir = std::filesystem::temp_directory_path() / ("patina_metrics_ply_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "finest.ply").string();
  write_finest_ply(surf, path, false);
  OMesh m;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(m, path));
  ASSERT_EQ(m.n_vertices(), r.error.points.size());
  ASSERT_EQ(m.n_faces(), r.error.triangles.size());
  for (std::size_t v = 0; v < r.error.points.size(); ++v)
    EXPECT_EQ(m.point(OMesh::VertexHandle(int(v))), r.error.points[v]) << "vertex " << v;
  for (std::size_t f = 0; f < r.error.triangles.size(); ++f) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto fv : m.fv_range(OMesh::FaceHandle(int(f)))) t[k++] = fv.idx();
    // the same triangle, up to the rotation OpenMesh may start it at
    const auto& e = r.error.triangles[f];
    const bool same = (t == e) || (t == std::array<int, 3>{e[1], e[2], e[0]}) ||
                      (t == std::array<int, 3>{e[2], e[0], e[1]});
    EXPECT_TRUE(same) << "triangle " << f;
  }
  std::filesystem::remove_all(dir);
}
