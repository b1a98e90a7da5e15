#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "nodes/paint/apply_atlas.h"
#include "nodes/paint/bake.h"
#include "tests/nodes/atlas_testing.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

struct Disk {
  int chart = -1;
  double cx = 0, cy = 0, r = 0;  // texels (x right, y down)
};

// A disk well inside the largest chart: its center is the chart texel farthest from any
// texel of another chart or the gutter (chamfer distance transform).
Disk pick_disk(const Atlas& a, const std::vector<int>& owner) {
  int chart = 0;
  for (std::size_t c = 0; c < a.charts.size(); ++c)
    if (a.charts[c].area_3d > a.charts[chart].area_3d) chart = int(c);
  const int w = a.width(), h = a.height();
  std::vector<double> d(std::size_t(w) * h, 1e9);
  for (std::size_t i = 0; i < d.size(); ++i)
    if (owner[i] < 0 || a.face_chart[owner[i]] != chart) d[i] = 0;
  const double s2 = std::sqrt(2.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double& v = d[std::size_t(y) * w + x];
      if (x > 0) v = std::min(v, d[std::size_t(y) * w + x - 1] + 1);
      if (y > 0) v = std::min(v, d[std::size_t(y - 1) * w + x] + 1);
      if (x > 0 && y > 0) v = std::min(v, d[std::size_t(y - 1) * w + x - 1] + s2);
      if (x + 1 < w && y > 0) v = std::min(v, d[std::size_t(y - 1) * w + x + 1] + s2);
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      double& v = d[std::size_t(y) * w + x];
      if (x + 1 < w) v = std::min(v, d[std::size_t(y) * w + x + 1] + 1);
      if (y + 1 < h) v = std::min(v, d[std::size_t(y + 1) * w + x] + 1);
      if (x + 1 < w && y + 1 < h) v = std::min(v, d[std::size_t(y + 1) * w + x + 1] + s2);
      if (x > 0 && y + 1 < h) v = std::min(v, d[std::size_t(y + 1) * w + x - 1] + s2);
    }
  std::size_t best = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i] > d[best]) best = i;
  Disk disk;
  disk.chart = chart;
  disk.cx = double(best % w) + 0.5;
  disk.cy = double(best / w) + 0.5;
  disk.r = std::min(0.6 * d[best], 60.0);
  return disk;
}

}  // namespace

TEST(ApplyAtlas, PaintedDiskChangesOnlyItsChartAndMatchesItsArea) {
  auto mesh = load_obj(data_path("spot_triangulated.obj"), data_path("spot_texture.png"));
  AtlasParams p;
  p.width = p.height = 1024;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  const auto owner = texel_faces(a);
  Disk disk = pick_disk(a, owner);
  ASSERT_GT(disk.r, 8.0);
  Image edited = a.image;
  long long disk_texels = 0;
  for (int y = 0; y < edited.height; ++y)
    for (int x = 0; x < edited.width; ++x) {
      const double dx = x + 0.5 - disk.cx, dy = y + 0.5 - disk.cy;
      if (dx * dx + dy * dy > disk.r * disk.r) continue;
      edited.at(x, y, 0) = 1, edited.at(x, y, 1) = 0, edited.at(x, y, 2) = 1;
      ++disk_texels;
    }
  // through a file, as a restorer would
  auto path = std::filesystem::temp_directory_path() / "patina_apply_disk.png";
  save_image(edited, path.string());
  Image back = load_image(path.string());
  ApplyAtlasResult r = apply_atlas(a, back, {});
  EXPECT_EQ(r.changes["charts_changed"].get<int>(), 1) << r.changes.dump();
  EXPECT_EQ(r.changes["changed_charts"][0].get<int>(), disk.chart);
  EXPECT_EQ(r.changes["texels_changed"].get<long long>(), disk_texels);
  EXPECT_EQ(r.changes["gutter_texels_changed"].get<long long>(), 0);
  const double s = a.texels_per_unit;
  const double disk_area = disk_texels / (s * s);  // the disk's area through the common scale
  EXPECT_NEAR(r.changes["changed_area_uv"].get<double>(), disk_area, 1e-9 * disk_area);
  const double reported = r.changes["changed_area_surface"].get<double>();
  EXPECT_NEAR(reported / disk_area, 1.0, 0.05) << "reported surface area " << reported << " vs disk " << disk_area;

  // the restored mesh, sampled on the surface: only faces of that chart change color, and
  // the changed surface area matches the disk's
  ASSERT_EQ(r.mesh.corner_uvs.size(), a.corner_uvs.size());
  MeshArrays m = MeshArrays::from(mesh);
  auto samples = sample_surface(m, 200000, 3);
  double chart_area = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    if (a.face_chart[f] == disk.chart) chart_area += m.areas[f];
  long long in_chart = 0, changed_in_chart = 0, changed_elsewhere = 0;
  for (const auto& smp : samples) {
    float c0[3], c1[3];
    sample_through(a.corner_uvs, a.image, smp, c0);
    sample_through(r.mesh.corner_uvs, r.mesh.texture, smp, c1);
    double d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, double(std::abs(c0[c] - c1[c])));
    const bool changed = d > 0.5;  // the disk color is far from spot's
    const bool mine = a.face_chart[smp.face] == disk.chart;
    in_chart += mine;
    if (mine && changed) ++changed_in_chart;
    if (!mine && d > 1.0 / 255) ++changed_elsewhere;
  }
  EXPECT_EQ(changed_elsewhere, 0);
  ASSERT_GT(in_chart, 1000);
  const double sampled_area = chart_area * double(changed_in_chart) / double(in_chart);
  EXPECT_NEAR(sampled_area / disk_area, 1.0, 0.05);
  // vertex colors come from the edited image
  ASSERT_EQ(r.mesh.vertex_colors.size(), mesh.num_vertices());
}

TEST(ApplyAtlas, UneditedImageChangesNothing) {
  auto mesh = load_obj(data_path("bunny_small.obj"));
  AtlasParams p;
  p.width = p.height = 256;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  ApplyAtlasResult r = apply_atlas(a, a.image, {});
  EXPECT_EQ(r.changes["charts_changed"].get<int>(), 0);
  EXPECT_EQ(r.changes["texels_changed"].get<long long>(), 0);
  EXPECT_EQ(r.mesh.num_faces(), mesh.num_faces());
  for (const auto& c : r.mesh.vertex_colors) EXPECT_NEAR(c[0], 0.8, 1e-6);  // grey: nothing to bake
}

TEST(ApplyAtlas, RejectsAResizedImage) {
  auto mesh = load_obj(data_path("bunny_small.obj"));
  AtlasParams p;
  p.width = p.height = 512;
  Atlas a = make_atlas(mesh, standin_partition(mesh), p);
  Image small;
  small.width = small.height = 64;
  small.channels = 3;
  small.pixels.assign(64 * 64 * 3, 0.f);
  try {
    apply_atlas(a, small, {});
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("64x64 but the atlas is 512x512"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_image("/nonexistent/edited.png"), IoError);
}

// structs handed to the kernels directly meet the catalogue's bounds and names
TEST(ApplyAtlas, RejectsParametersOutsideTheirRange) {
  auto mesh = load_obj(data_path("bunny_small.obj"));
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  AtlasParams p;
  p.width = p.height = 256;
  const Partition part = standin_partition(mesh);
  AtlasParams bad = p;
  bad.image_format = "gif";
  EXPECT_EQ(message([&] { make_atlas(mesh, part, bad); }), "atlas: image_format has a value outside one of png|tif|exr");
  bad = p;
  bad.texels_per_unit = -1;
  EXPECT_EQ(message([&] { make_atlas(mesh, part, bad); }), "atlas: texels_per_unit must be >= 0, got -1.0");
  const Atlas a = make_atlas(mesh, part, p);
  ApplyAtlasParams ap;
  ap.threshold = 2;
  EXPECT_EQ(message([&] { apply_atlas(a, a.image, ap); }), "apply-atlas: threshold must be in [0, 1], got 2.0");
}
