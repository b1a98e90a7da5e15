#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>
#include <iterator>

#include "nodes/paint/atlas.h"
#include "nodes/paint/atlas_metrics.h"
#include "nodes/register.h"
#include "framework/cache.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "nodes/paint/bake.h"
#include "nodes/paint/chart_flatten.h"
#include "tests/nodes/atlas_testing.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

// Every UV triangle positive, non-degenerate, inside [0,1]^2, and no texel center (at the
// atlas resolution and at `oversample` times it) covered by two triangles.
void expect_valid_layout(const Atlas& a, int oversample) {
  ASSERT_EQ(a.corner_uvs.size(), 3 * a.faces.size());
  for (const auto& uv : a.corner_uvs) {
    ASSERT_GE(uv[0], 0.0);
    ASSERT_LE(uv[0], 1.0);
    ASSERT_GE(uv[1], 0.0);
    ASSERT_LE(uv[1], 1.0);
  }
  for (std::size_t f = 0; f < a.faces.size(); ++f) {
    Vec2 p0 = a.to_pixel(a.corner_uvs[3 * f]), p1 = a.to_pixel(a.corner_uvs[3 * f + 1]),
         p2 = a.to_pixel(a.corner_uvs[3 * f + 2]);
    // y down in pixels: counter-clockwise in (u, v) is negative here
    const double area = -0.5 * ((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]));
    ASSERT_GT(area, 1e-6) << "face " << f << " flipped or degenerate in UV";
  }
  for (int s : {1, oversample}) {
    const int w = a.width() * s, h = a.height() * s;
    std::vector<int> owner(std::size_t(w) * h, -1);
    std::size_t overlaps = 0;
    for (std::size_t f = 0; f < a.faces.size(); ++f) {
      Vec2 p[3];
      for (int k = 0; k < 3; ++k) p[k] = a.to_pixel(a.corner_uvs[3 * f + k]) * double(s);
      rasterize_triangle(p[0], p[1], p[2], w, h, [&](int x, int y, double, double, double) {
        int& o = owner[std::size_t(y) * w + x];
        if (o >= 0) ++overlaps;
        o = int(f);
      });
    }
    EXPECT_EQ(overlaps, 0u) << "at " << s << "x";
  }
}

double bake_psnr(const TriMesh& mesh, const Atlas& atlas, int n, std::uint64_t seed) {
  MeshArrays m = MeshArrays::from(mesh);
  auto samples = sample_surface(m, n, seed);
  double se = 0;
  for (const auto& s : samples) {
    float a[3], b[3];
    sample_through(mesh.corner_uvs, mesh.texture, s, a);
    sample_through(atlas.corner_uvs, atlas.image, s, b);
    for (int c = 0; c < 3; ++c) se += double(a[c] - b[c]) * (a[c] - b[c]);
  }
  const double mse = se / (3.0 * n);
  return 10 * std::log10(1.0 / std::max(mse, 1e-20));
}

}  // namespace

TEST(Atlas, FaceOrderMatchesFile) {
  auto mesh = load_obj(data_path("spot_triangulated.obj"));
  MeshArrays m = MeshArrays::from(mesh);
  // first face of spot_triangulated.obj
  std::ifstream in(data_path("spot_triangulated.obj"));
  std::string line;
  while (std::getline(in, line) && line.rfind("f ", 0) != 0) {
  }
  std::istringstream ss(line.substr(2));
  int v[3];
  std::string c;
  for (int k = 0; k < 3; ++k) ss >> c, v[k] = std::stoi(c) - 1;
  EXPECT_EQ(m.faces[0][0], v[0]);
  EXPECT_EQ(m.faces[0][1], v[1]);
  EXPECT_EQ(m.faces[0][2], v[2]);
}

TEST(Atlas, SpotLayoutIsValidAndBakesFaithfully) {
  LoadMeshOptions o;
  o.texture = "spot_texture.png";
  auto mesh = read_mesh(data_path("spot_triangulated.obj"), o);
  ASSERT_EQ(mesh.corner_uvs.size(), 3 * mesh.num_faces());
  ASSERT_EQ(mesh.texture.width, 1024);
  Partition part = standin_partition(mesh);
  AtlasParams p;
  Atlas a = make_atlas(mesh, part, p);
  EXPECT_GT(a.charts.size(), 0u);
  EXPECT_GE(a.charts.size(), std::size_t(part.num_regions));
  expect_valid_layout(a, 2);
  const double psnr = bake_psnr(mesh, a, 100000, 7);
  EXPECT_GE(psnr, 35.0);
}

TEST(Atlas, BlubBakesFaithfully) {
  LoadMeshOptions o;
  o.texture = "blub_texture.png";
  auto mesh = read_mesh(data_path("blub_triangulated.obj"), o);
  ASSERT_EQ(mesh.texture.width, 2048);
  Partition part = standin_partition(mesh);
  Atlas a = make_atlas(mesh, part, {});
  expect_valid_layout(a, 1);
  const double psnr = bake_psnr(mesh, a, 100000, 11);
  EXPECT_GE(psnr, 35.0);
}

TEST(Atlas, OneRegionForAClosedMeshIsSplitNotFolded) {
  auto mesh = load_obj(data_path("bunny_small.obj"));
  Partition part;
  part.labels.assign(mesh.num_faces(), 0);
  part.num_regions = 1;
  part.regions.resize(1);
  AtlasParams p;
  p.width = p.height = 1024;
  Atlas a = make_atlas(mesh, part, p);
  EXPECT_GT(a.charts.size(), 1u);  // a closed surface cannot be one height field
  expect_valid_layout(a, 2);
  MeshArrays m = MeshArrays::from(mesh);
  // every chart is a height field over its h: n.h >= min_cos
  for (std::size_t f = 0; f < a.faces.size(); ++f)
    EXPECT_GE(OpenMesh::dot(m.normals[f], a.charts[a.face_chart[f]].normal), p.min_cos - 1e-12);
}

TEST(Atlas, ProjectionOnlyIsValidToo) {
  auto mesh = load_obj(data_path("fandisk.obj"));
  AtlasParams p;
  p.width = p.height = 1024;
  p.relax = ChartRelax::None;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  expect_valid_layout(a, 2);
  for (const auto& c : a.charts) EXPECT_FALSE(c.relaxed);
}

TEST(Atlas, ConstraintCurveAroundSpotsEyeLiesOnChartBorders) {
  auto mesh = load_obj(data_path("spot_triangulated.obj"), data_path("spot_texture.png"));
  MeshArrays m = MeshArrays::from(mesh);
  // a closed curve: the boundary of the faces within radius r of a point on spot's head
  // (the vertex with the largest x + z, the front of the face)
  int apex = 0;
  for (int v = 0; v < int(m.points.size()); ++v)
    if (m.points[v][0] + m.points[v][2] > m.points[apex][0] + m.points[apex][2]) apex = v;
  const double r = 0.12;
  std::vector<char> inside(m.faces.size(), 0);
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const auto& t = m.faces[f];
    Vec3 c = (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0;
    inside[f] = (c - m.points[apex]).norm() < r;
  }
  std::vector<std::array<int, 2>> curve;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      int g = m.adjacent[f][k];
      if (inside[f] && g >= 0 && !inside[g]) curve.push_back({m.faces[f][k], m.faces[f][(k + 1) % 3]});
    }
  ASSERT_GT(curve.size(), 10u);
  // the partition takes constraint edges as clip boundaries (as normal-cvt does)
  Partition part = standin_partition(mesh, curve);
  Atlas a = make_atlas(mesh, part, {});
  expect_valid_layout(a, 1);
  int on_border = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      int g = m.adjacent[f][k];
      if (!(inside[f] && g >= 0 && !inside[g])) continue;
      EXPECT_NE(a.face_chart[f], a.face_chart[g]) << "constraint edge inside a chart";
      ++on_border;
    }
  EXPECT_EQ(on_border, int(curve.size()));
}

TEST(Atlas, SerializationRoundTripIsExact) {
  auto mesh = load_obj(data_path("bunny_small.obj"));
  AtlasParams p;
  p.width = p.height = 256;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  BinaryWriter w;
  write_atlas(a, w);
  BinaryReader r(w.data());
  auto b = read_atlas(r);
  EXPECT_TRUE(r.at_end());
  EXPECT_EQ(b->corner_uvs, a.corner_uvs);
  EXPECT_EQ(b->face_chart, a.face_chart);
  EXPECT_EQ(b->image.pixels, a.image.pixels);
  EXPECT_EQ(b->texels_per_unit, a.texels_per_unit);
  ASSERT_EQ(b->charts.size(), a.charts.size());
  EXPECT_EQ(b->charts.back().x, a.charts.back().x);
  // truncated entries are rejected, not half-read
  std::string cut = w.data().substr(0, w.data().size() / 2);
  BinaryReader rc(cut);
  EXPECT_THROW(read_atlas(rc), IoError);
}

TEST(Atlas, ExportWritesObjMtlImageAndOverlay) {
  auto mesh = load_obj(data_path("spot_triangulated.obj"), data_path("spot_texture.png"));
  AtlasParams p;
  p.width = p.height = 512;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  auto dir = std::filesystem::temp_directory_path() / "patina_atlas_export";
  std::filesystem::create_directories(dir);
  export_atlas_obj(a, dir / "spot.obj");
  for (const char* f : {"spot.obj", "spot.mtl", "spot.png", "spot_charts.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // reading it back gives the same UVs (to the printed precision) and the same image
  TriMesh back = load_obj((dir / "spot.obj").string(), (dir / "spot.png").string());
  ASSERT_EQ(back.corner_uvs.size(), a.corner_uvs.size());
  for (std::size_t i = 0; i < a.corner_uvs.size(); ++i) EXPECT_NEAR(back.corner_uvs[i][0], a.corner_uvs[i][0], 1e-8);
  EXPECT_EQ(back.texture.width, 512);
  EXPECT_NEAR(back.texture.at(100, 100, 0), a.image.at(100, 100, 0), 0.5 / 255 + 1e-6);
  std::ifstream mtl(dir / "spot.mtl");
  std::string text((std::istreambuf_iterator<char>(mtl)), {});
  EXPECT_NE(text.find("map_Kd spot.png"), std::string::npos);
  // TIFF and EXR by the atlas' image format
  Atlas t = a;
  t.image_format = "exr";
  export_atlas_obj(t, dir / "spot_exr.obj");
  EXPECT_TRUE(std::filesystem::exists(dir / "spot_exr.exr"));
  Image exr = load_image((dir / "spot_exr.exr").string());
  EXPECT_NEAR(exr.at(100, 100, 1), a.image.at(100, 100, 1), 1e-3);
  Image overlay = chart_overlay(a);
  EXPECT_EQ(overlay.channels, 4);
  double lines = 0;
  for (int y = 0; y < overlay.height; ++y)
    for (int x = 0; x < overlay.width; ++x) lines += overlay.at(x, y, 3);
  EXPECT_GT(lines, 100);
}

TEST(Atlas, RejectsMismatchedPartition) {
  auto mesh = load_obj(data_path("bunny_small.obj"));
  Partition part;
  part.labels.assign(10, 0);
  part.num_regions = 1;
  try {
    make_atlas(mesh, part, {});
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("10 labels"), std::string::npos) << e.what();
  }
  part.labels.assign(mesh.num_faces(), 0);
  part.labels[5] = -1;
  EXPECT_THROW(make_atlas(mesh, part, {}), InvalidInput);
  part.labels[5] = 0;
  AtlasParams p;
  p.texels_per_unit = 1e6;  // cannot fit
  try {
    make_atlas(mesh, part, p);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("do not fit"), std::string::npos) << e.what();
  }
}

TEST(Atlas, MetricsAgainstNaiveBaseline) {
  auto mesh = load_obj(data_path("fandisk.obj"));
  AtlasParams p;
  p.width = p.height = 1024;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  AtlasStats s = atlas_stats(a);
  EXPECT_EQ(s.charts, int(a.charts.size()));
  EXPECT_GE(s.l2_stretch, 1.0 - 1e-9);
  EXPECT_GE(s.linf_stretch, s.l2_stretch - 1e-9);
  EXPECT_GE(s.area_distortion, 1.0 - 1e-9);
  EXPECT_GT(s.packing_efficiency, 0.3);
  EXPECT_LT(s.packing_efficiency, 1.0);
  auto j = atlas_metrics(mesh, a, {});
  EXPECT_TRUE(j.contains("baseline"));
  EXPECT_GT(j["baseline"]["charts"].get<int>(), 0);
}

TEST(Atlas, StretchOfAnIsometryIsOne) {
  // a flat square: projection along its normal is an isometry
  TriMesh t;
  auto v0 = t.mesh.add_vertex(Vec3(0, 0, 0)), v1 = t.mesh.add_vertex(Vec3(1, 0, 0)),
       v2 = t.mesh.add_vertex(Vec3(1, 1, 0)), v3 = t.mesh.add_vertex(Vec3(0, 1, 0));
  t.mesh.add_face(v0, v1, v2);
  t.mesh.add_face(v0, v2, v3);
  t.mesh.update_face_normals();
  Partition part;
  part.labels = {0, 0};
  part.num_regions = 1;
  AtlasParams p;
  p.width = p.height = 64;
  Atlas a = make_atlas(t, part, p);
  AtlasStats s = atlas_stats(a);
  EXPECT_EQ(s.charts, 1);
  EXPECT_NEAR(s.l2_stretch, 1.0, 1e-9);
  EXPECT_NEAR(s.linf_stretch, 1.0, 1e-9);
  EXPECT_NEAR(s.area_distortion, 1.0, 1e-9);
  EXPECT_NEAR(s.scale_ratio, 1.0, 1e-9);
}

// ---- graph-level: cache keys and an end-to-end run through the executor --------------------

namespace {

struct AtlasGraph : ::testing::Test {
  Registry reg;
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "patina_atlas_graph";
  void SetUp() override {
    std::filesystem::create_directories(dir);
    register_all(reg);
    // a stand-in for normal-cvt, so that the atlas tests do not depend on the segmentation nodes
    NodeSpec part;
    part.type = "test-partition";
    part.inputs = {{"mesh", "TriMesh", ""}};
    part.outputs = {{"partition", "Partition", ""}};
    part.run = [](const NodeInputs& in, const ParamSet&, Context&) {
      NodeOutputs out;
      out["partition"] = std::make_shared<Partition>(standin_partition(in.get<TriMesh>("mesh")));
      return out;
    };
    reg.add_node(part);
    save_image(grey(64), (dir / "edited.png").string());
  }
  static Image grey(int n) {
    Image i;
    i.width = i.height = n;
    i.channels = 3;
    i.pixels.assign(std::size_t(n) * n * 3, 0.5f);
    return i;
  }
  Graph load(const std::vector<std::string>& sets = {}) {
    const std::string text = "inputs:\n  mesh: " + data_path("bunny_small.obj") + "\n  edited: " +
                             (dir / "edited.png").string() +
                             "\nnodes:\n"
                             "  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
                             "  pn: {type: test-partition, in: {mesh: load.mesh}}\n"
                             "  atlas: {type: atlas, in: {mesh: load.mesh, partition: pn.partition}, params: {width: 64, height: 64, padding: 1}}\n"
                             "  apply: {type: apply-atlas, in: {atlas: atlas.atlas, image: inputs.edited}}\n"
                             "  am: {type: atlas-metrics, in: {mesh: load.mesh, atlas: atlas.atlas}}\n";
    GraphOverrides o;
    o.sets = sets;
    return load_graph_text(text, "atlas-test.yaml", dir, reg, o);
  }
};

}  // namespace

TEST_F(AtlasGraph, CacheKeysFollowParameters) {
  Cache cache(dir / "cache");
  Executor ex(reg, cache);
  auto k = ex.keys(load());
  auto same = ex.keys(load({"atlas.threads=1", "apply.threads=2", "am.threads=1"}));
  EXPECT_EQ(k, same);
  auto wider = ex.keys(load({"atlas.width=128"}));
  EXPECT_EQ(k.at("pn"), wider.at("pn"));
  EXPECT_NE(k.at("atlas"), wider.at("atlas"));
  EXPECT_NE(k.at("apply"), wider.at("apply"));
  EXPECT_NE(k.at("am"), wider.at("am"));
  auto relax = ex.keys(load({"atlas.relax=none"}));
  EXPECT_NE(k.at("atlas"), relax.at("atlas"));
  auto thr = ex.keys(load({"apply.threshold=0.1"}));
  EXPECT_EQ(k.at("atlas"), thr.at("atlas"));
  EXPECT_NE(k.at("apply"), thr.at("apply"));
  auto nob = ex.keys(load({"am.baseline=false"}));
  EXPECT_NE(k.at("am"), nob.at("am"));
  // out-of-range parameters are refused with the range
  try {
    load({"atlas.padding=100"});
    FAIL() << "no throw";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("padding"), std::string::npos) << e.what();
  }
}

TEST_F(AtlasGraph, RunsEndToEndAndExports) {
  Cache cache(dir / "cache_run");
  Executor ex(reg, cache);
  ExecOptions o;
  o.progress = false;
  o.summary = false;
  o.targets = {"atlas", "apply", "am"};  // values are kept for targets
  auto r = ex.run(load(), o);
  ASSERT_TRUE(r.ok());
  const auto& atlas = value_as<Atlas>(*r.values.at("atlas").at("atlas"));
  EXPECT_EQ(atlas.width(), 64);
  const auto& changes = value_as<Metrics>(*r.values.at("apply").at("changes"));
  EXPECT_GT(changes.data["charts_changed"].get<int>(), 0);  // a flat grey image differs from the bake
  const auto& m = value_as<Metrics>(*r.values.at("am").at("metrics"));
  EXPECT_TRUE(m.data.contains("baseline"));
  // a second run is all cache hits (the Atlas type round-trips through the cache)
  auto again = ex.run(load(), o);
  EXPECT_EQ(again.node("atlas")->status, NodeStatus::Hit);
  const auto& cached = value_as<Atlas>(*again.values.at("atlas").at("atlas"));
  EXPECT_EQ(cached.corner_uvs, atlas.corner_uvs);
  // the registered .obj exporter writes the bundle
  const Exporter* e = reg.exporter("Atlas", ".obj");
  ASSERT_NE(e, nullptr);
  (*e)(atlas, dir / "bundle.obj");
  EXPECT_TRUE(std::filesystem::exists(dir / "bundle.mtl"));
  EXPECT_TRUE(std::filesystem::exists(dir / "bundle.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "bundle_charts.png"));
}
