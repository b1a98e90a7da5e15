#include <gtest/gtest.h>

#include <cmath>

#include "nodes/atlas.h"
#include "nodes/bake.h"
#include "nodes/chart_flatten.h"
#include "tests/nodes/atlas_testing.h"

using namespace patina;
using namespace patina::testing;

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
  auto mesh = load_obj(data_path("spot_triangulated.obj"), data_path("spot_texture.png"));
  Partition part = standin_partition(mesh);
  AtlasParams p;
  Atlas a = make_atlas(mesh, part, p);
  EXPECT_GT(a.charts.size(), 0u);
  EXPECT_GE(a.charts.size(), std::size_t(part.num_regions));
  expect_valid_layout(a, 2);
  const double psnr = bake_psnr(mesh, a, 100000, 7);
  std::printf("spot: %zu regions -> %zu charts, %.2f texels/unit, PSNR %.2f dB\n", std::size_t(part.num_regions),
              a.charts.size(), a.texels_per_unit, psnr);
  EXPECT_GE(psnr, 35.0);
}

TEST(Atlas, BlubBakesFaithfully) {
  auto mesh = load_obj(data_path("blub_triangulated.obj"), data_path("blub_texture.png"));
  Partition part = standin_partition(mesh);
  Atlas a = make_atlas(mesh, part, {});
  expect_valid_layout(a, 1);
  const double psnr = bake_psnr(mesh, a, 100000, 11);
  std::printf("blub: %zu charts, %.2f texels/unit, PSNR %.2f dB\n", a.charts.size(), a.texels_per_unit, psnr);
  EXPECT_GE(psnr, 35.0);
}
