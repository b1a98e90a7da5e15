#include "nodes/paint/bake.h"

#include <algorithm>
#include <limits>
#include <string>

#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina {

namespace {

std::array<Vec2, 3> pixel_triangle(const Atlas& atlas, int f) {
  return {atlas.to_pixel(atlas.corner_uvs[3 * f]), atlas.to_pixel(atlas.corner_uvs[3 * f + 1]),
          atlas.to_pixel(atlas.corner_uvs[3 * f + 2])};
}

// barycentrics of p in triangle t (unclamped)
std::array<double, 3> barycentric(const std::array<Vec2, 3>& t, const Vec2& p) {
  const Vec2 e1 = t[1] - t[0], e2 = t[2] - t[0], d = p - t[0];
  const double det = e1[0] * e2[1] - e1[1] * e2[0];
  if (det == 0) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double b1 = (d[0] * e2[1] - d[1] * e2[0]) / det;
  const double b2 = (e1[0] * d[1] - e1[1] * d[0]) / det;
  return {1 - b1 - b2, b1, b2};
}

// closest point of triangle t to p, as barycentrics, and its squared distance
std::array<double, 3> closest_barycentric(const std::array<Vec2, 3>& t, const Vec2& p, double& d2) {
  auto b = barycentric(t, p);
  if (b[0] >= 0 && b[1] >= 0 && b[2] >= 0) {
    d2 = 0;
    return b;
  }
  d2 = std::numeric_limits<double>::max();
  std::array<double, 3> best{1, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const Vec2& a = t[k];
    const Vec2& c = t[(k + 1) % 3];
    const Vec2 e = c - a;
    const double l2 = e.sqrnorm();
    double s = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, e) / l2, 0.0, 1.0) : 0.0;
    const double dd = (a + e * s - p).sqrnorm();
    if (dd < d2) {
      d2 = dd;
      best = {0, 0, 0};
      best[k] = 1 - s;
      best[(k + 1) % 3] = s;
    }
  }
  return best;
}

}  // namespace

std::vector<int> texel_faces(const Atlas& atlas) {
  const int w = atlas.image.width, h = atlas.image.height;
  std::vector<int> owner(std::size_t(w) * h, -1);
  for (int f = 0; f < int(atlas.faces.size()); ++f) {
    auto t = pixel_triangle(atlas, f);
    rasterize_triangle(t[0], t[1], t[2], w, h, [&](int x, int y, double, double, double) {
      int& o = owner[std::size_t(y) * w + x];
      if (o < 0) o = f;  // lowest face wins on exact ties: deterministic
    });
  }
  return owner;
}

void dilate_image(Image& img, std::vector<char> covered, int passes) {
  const int w = img.width, h = img.height, nc = img.channels;
  // frontier rings: only texels next to covered ones are touched, no image copies
  std::vector<std::size_t> frontier;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      if (covered[i]) continue;
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) {
          const int xx = x + dx, yy = y + dy;
          near = xx >= 0 && yy >= 0 && xx < w && yy < h && covered[std::size_t(yy) * w + xx] == 1;
        }
      if (near) frontier.push_back(i), covered[i] = 2;  // 2 = queued
    }
  std::vector<float> values;
  for (int pass = 0; pass < passes && !frontier.empty(); ++pass) {
    values.assign(frontier.size() * nc, 0.0f);
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      const int x = int(frontier[k] % w), y = int(frontier[k] / w);
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h || covered[std::size_t(yy) * w + xx] != 1) continue;
          for (int c = 0; c < nc; ++c) values[k * nc + c] += img.at(xx, yy, c);
          ++n;
        }
      for (int c = 0; c < nc; ++c) values[k * nc + c] /= float(std::max(n, 1));
    }
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      for (int c = 0; c < nc; ++c) img.pixels[frontier[k] * nc + c] = values[k * nc + c];
      covered[frontier[k]] = 1;
    }
    std::vector<std::size_t> next;
    for (std::size_t i : frontier) {
      const int x = int(i % w), y = int(i / w);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const std::size_t j = std::size_t(yy) * w + xx;
          if (covered[j] == 0) covered[j] = 2, next.push_back(j);
        }
    }
    frontier.swap(next);
  }
}

void bake_atlas(const TriMesh& mesh, Atlas& atlas, const BakeParams& p) {
  const std::size_t nf = atlas.faces.size();
  if (mesh.num_faces() != nf)
    throw InvalidInput("bake: mesh has " + std::to_string(mesh.num_faces()) + " faces, the atlas " +
                       std::to_string(nf) + "; bake the mesh the atlas was made from");
  const bool has_texture = mesh.texture.width > 0 && mesh.corner_uvs.size() == 3 * nf;
  const bool has_colors = mesh.vertex_colors.size() == mesh.num_vertices() && !mesh.vertex_colors.empty();
  AtlasSource src = p.source;
  if (src == AtlasSource::Auto)
    src = has_texture ? AtlasSource::Texture : has_colors ? AtlasSource::VertexColors : AtlasSource::None;
  if (src == AtlasSource::Texture && !has_texture)
    throw InvalidInput("bake: " + mesh.source_name + " has no texture with per-corner UVs (UVs: " +
                       std::to_string(mesh.corner_uvs.size()) + ", texture " + std::to_string(mesh.texture.width) +
                       " wide); set source to auto or vertex-colors, or give load-mesh a texture");
  if (src == AtlasSource::VertexColors && !has_colors)
    throw InvalidInput("bake: " + mesh.source_name + " has no vertex colors; set source to auto or texture");

  Image& img = atlas.image;
  const int w = img.width, h = img.height;
  img.channels = 3;
  img.pixels.assign(std::size_t(w) * h * 3, 0.0f);
  auto shade = [&](int f, const std::array<double, 3>& b, float* out) {
    if (src == AtlasSource::Texture) {
      Vec2 uv = mesh.corner_uvs[3 * f] * b[0] + mesh.corner_uvs[3 * f + 1] * b[1] + mesh.corner_uvs[3 * f + 2] * b[2];
      float rgba[4] = {0, 0, 0, 0};
      sample_bilinear(mesh.texture, uv[0], uv[1], p.wrap, rgba);
      if (mesh.texture.channels < 3) rgba[1] = rgba[2] = rgba[0];
      out[0] = rgba[0], out[1] = rgba[1], out[2] = rgba[2];
    } else if (src == AtlasSource::VertexColors) {
      const auto& t = atlas.faces[f];
      Vec3 c = mesh.vertex_colors[t[0]] * b[0] + mesh.vertex_colors[t[1]] * b[1] + mesh.vertex_colors[t[2]] * b[2];
      for (int k = 0; k < 3; ++k) out[k] = float(std::clamp(c[k], 0.0, 1.0));
    } else {
      out[0] = out[1] = out[2] = 0.8f;
    }
  };
  // 1. texels inside charts
  std::vector<int> owner = texel_faces(atlas);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const int f = owner[std::size_t(y) * w + x];
      if (f < 0) continue;
      auto b = barycentric(pixel_triangle(atlas, f), Vec2(x + 0.5, y + 0.5));
      for (auto& v : b) v = std::clamp(v, 0.0, 1.0);
      shade(f, b, &img.pixels[(std::size_t(y) * w + x) * 3]);
    }
  });
  // 2. texels near a chart (within 2 texels of a covered one): the color of the nearest
  // point of the nearest triangle among the owners around it
  std::vector<char> near_row(std::size_t(w) * h, 0), covered(std::size_t(w) * h, 0);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      bool any = false;
      for (int dx = -2; dx <= 2 && !any; ++dx) {
        const int xx = x + dx;
        any = xx >= 0 && xx < w && owner[std::size_t(y) * w + xx] >= 0;
      }
      near_row[std::size_t(y) * w + x] = any;
    }
  });
  const double reach2 = 2.0 * 2.0;
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      if (owner[i] >= 0) {
        covered[i] = 1;
        continue;
      }
      bool any = false;
      for (int dy = -2; dy <= 2 && !any; ++dy) {
        const int yy = y + dy;
        any = yy >= 0 && yy < h && near_row[std::size_t(yy) * w + x];
      }
      if (!any) continue;
      int best = -1;
      double best_d2 = reach2;
      std::array<double, 3> best_b{};
      const Vec2 center(x + 0.5, y + 0.5);
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const int f = owner[std::size_t(yy) * w + xx];
          if (f < 0) continue;
          double d2;
          auto b = closest_barycentric(pixel_triangle(atlas, f), center, d2);
          if (d2 < best_d2 || (d2 == best_d2 && best >= 0 && f < best)) best = f, best_d2 = d2, best_b = b;
        }
      if (best < 0) continue;
      shade(best, best_b, &img.pixels[i * 3]);
      covered[i] = 1;
    }
  });
  // faces too small to own a texel: the texels around them take their color (first face wins)
  std::vector<char> owns(nf, 0);
  for (int f : owner)
    if (f >= 0) owns[f] = 1;
  for (int f = 0; f < int(nf); ++f) {
    if (owns[f]) continue;
    auto t = pixel_triangle(atlas, f);
    const int x0 = std::max(0, int(std::floor(std::min({t[0][0], t[1][0], t[2][0]}) - 2)));
    const int x1 = std::min(w - 1, int(std::ceil(std::max({t[0][0], t[1][0], t[2][0]}) + 2)));
    const int y0 = std::max(0, int(std::floor(std::min({t[0][1], t[1][1], t[2][1]}) - 2)));
    const int y1 = std::min(h - 1, int(std::ceil(std::max({t[0][1], t[1][1], t[2][1]}) + 2)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const std::size_t i = std::size_t(y) * w + x;
        if (covered[i]) continue;
        double d2;
        auto b = closest_barycentric(t, Vec2(x + 0.5, y + 0.5), d2);
        if (d2 > reach2) continue;
        shade(f, b, &img.pixels[i * 3]);
        covered[i] = 1;
      }
  }
  // 3. the rest of the gutter
  const int passes = p.dilate >= 0 ? p.dilate : atlas.padding + 2;
  dilate_image(img, std::move(covered), passes);
}

}  // namespace patina
