#include <gtest/gtest.h>

#include <cmath>

#include "nodes/paint/bake.h"
#include "tests/fixtures/meshes.h"
#include "tests/nodes/atlas_testing.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

Partition one_region(const TriMesh& t) {
  Partition p;
  p.labels.assign(t.num_faces(), 0);
  p.num_regions = 1;
  return p;
}

}  // namespace

TEST(Bake, VertexColorsLinearFieldIsReproduced) {
  TriMesh t = bumpy_grid(8);
  for (auto v : t.mesh.vertices()) {
    auto q = t.mesh.point(v);
    t.vertex_colors.push_back(Vec3(q[0], q[1], 0.5));
  }
  AtlasParams p;
  p.width = p.height = 128;
  Atlas a = make_atlas(t, one_region(t), p);
  MeshArrays m = MeshArrays::from(t);
  auto samples = sample_surface(m, 5000, 1);
  double worst = 0;
  for (const auto& s : samples) {
    float c[3];
    sample_through(a.corner_uvs, a.image, s, c);
    const auto& f = m.faces[s.face];
    Vec3 q = m.points[f[0]] * s.b[0] + m.points[f[1]] * s.b[1] + m.points[f[2]] * s.b[2];
    worst = std::max({worst, std::abs(c[0] - q[0]), std::abs(c[1] - q[1]), std::abs(c[2] - 0.5)});
  }
  // the field is linear in space; in the texture it is only piecewise linear, so bilinear
  // filtering errs by a fraction of a texel's color change
  EXPECT_LT(worst, 0.03);
}

TEST(Bake, TextureThroughUvsAndGutterDilation) {
  TriMesh t = bumpy_grid(10);
  // source texture: a smooth color field, source UVs = (x, y)
  Image tex;
  tex.width = tex.height = 64;
  tex.channels = 3;
  tex.pixels.resize(64 * 64 * 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      double u = (x + 0.5) / 64, v = 1 - (y + 0.5) / 64;
      tex.at(x, y, 0) = float(0.5 + 0.4 * std::sin(4 * u));
      tex.at(x, y, 1) = float(0.5 + 0.4 * std::cos(3 * v));
      tex.at(x, y, 2) = float(u * v);
    }
  t.texture = tex;
  for (auto f : t.mesh.faces())
    for (auto v : t.mesh.fv_range(f)) {
      auto q = t.mesh.point(v);
      t.corner_uvs.push_back(Vec2(q[0], q[1]));
    }
  AtlasParams p;
  p.width = p.height = 256;
  p.padding = 6;
  Atlas a = make_atlas(t, one_region(t), p);
  MeshArrays m = MeshArrays::from(t);
  auto samples = sample_surface(m, 20000, 5);
  double se = 0;
  for (const auto& s : samples) {
    float c0[3], c1[3];
    sample_through(t.corner_uvs, t.texture, s, c0);
    sample_through(a.corner_uvs, a.image, s, c1);
    for (int c = 0; c < 3; ++c) se += (c0[c] - c1[c]) * (c0[c] - c1[c]);
  }
  const double psnr = 10 * std::log10(1.0 / (se / (3.0 * samples.size())));
  EXPECT_GT(psnr, 45.0);
  // gutter: every texel within `padding` of a chart texel carries a chart color (not the
  // untouched black background), so filtering does not bleed
  const auto owner = texel_faces(a);
  const int w = a.width(), h = a.height();
  int checked = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (owner[std::size_t(y) * w + x] >= 0) continue;
      bool near = false;
      for (int dy = -3; dy <= 3 && !near; ++dy)
        for (int dx = -3; dx <= 3 && !near; ++dx) {
          int xx = x + dx, yy = y + dy;
          near = xx >= 0 && yy >= 0 && xx < w && yy < h && owner[std::size_t(yy) * w + xx] >= 0;
        }
      if (!near) continue;
      ++checked;
      ASSERT_GT(a.image.at(x, y, 0) + a.image.at(x, y, 1), 0.05) << x << "," << y;
    }
  EXPECT_GT(checked, 100);
}

TEST(Bake, RejectsMissingSource) {
  TriMesh t = bumpy_grid(2);
  t.source_name = "plain.obj";
  AtlasParams p;
  p.width = p.height = 32;
  p.source = AtlasSource::Texture;
  try {
    make_atlas(t, one_region(t), p);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("plain.obj has no texture"), std::string::npos) << e.what();
  }
  p.source = AtlasSource::VertexColors;
  EXPECT_THROW(make_atlas(t, one_region(t), p), InvalidInput);
}

TEST(Bake, RasterizerCoversSharedEdgesOnce) {
  // a fan of triangles around a texel corner and a texel center: every texel once
  const int w = 16, h = 16;
  std::vector<int> count(w * h, 0);
  Vec2 c(8.5, 8.5);  // exactly a texel center
  Vec2 ring[6] = {{2, 2}, {14, 2.5}, {15, 9}, {13.5, 15}, {2.5, 14}, {1, 8.5}};
  for (int k = 0; k < 6; ++k)
    rasterize_triangle(c, ring[k], ring[(k + 1) % 6], w, h,
                       [&](int x, int y, double, double, double) { ++count[y * w + x]; });
  for (int v : count) EXPECT_LE(v, 1);
  EXPECT_EQ(count[8 * w + 8], 1);
}
