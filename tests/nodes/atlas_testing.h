#pragma once
// Helpers shared by the atlas module's tests: a small OBJ reader (v, vt, f) that keeps
// per-corner UVs, a stand-in P_N, surface sampling and PSNR.
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "nodes/paint/atlas.h"
#include "nodes/paint/chart_flatten.h"
#include "nodes/io/image_io.h"
#include "tests/fixtures/meshes.h"

namespace patina::fixtures {

inline TriMesh load_obj(const std::string& path, const std::string& texture = "") {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open");
  TriMesh t;
  t.source_name = path;
  std::vector<Vec2> vts;
  std::vector<std::array<int, 3>> fuv;
  std::string line;
  std::vector<OMesh::VertexHandle> vh;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      double x, y, z;
      ss >> x >> y >> z;
      vh.push_back(t.mesh.add_vertex(Vec3(x, y, z)));
    } else if (tag == "vt") {
      double u, v;
      ss >> u >> v;
      vts.emplace_back(u, v);
    } else if (tag == "f") {
      std::vector<int> vi, ti;
      std::string c;
      while (ss >> c) {
        vi.push_back(std::stoi(c) - 1);
        auto s = c.find('/');
        ti.push_back(s != std::string::npos && s + 1 < c.size() && c[s + 1] != '/' ? std::stoi(c.substr(s + 1)) - 1 : -1);
      }
      for (std::size_t k = 1; k + 1 < vi.size(); ++k) {
        auto f = t.mesh.add_face(vh[vi[0]], vh[vi[k]], vh[vi[k + 1]]);
        if (!f.is_valid()) throw InvalidInput(path + ": face rejected");
        fuv.push_back({ti[0], ti[k], ti[k + 1]});
      }
    }
  }
  t.mesh.update_face_normals();
  if (!vts.empty()) {
    for (auto& f : fuv)
      for (int k : f) t.corner_uvs.push_back(k >= 0 ? vts[k] : Vec2(0, 0));
  }
  if (!texture.empty()) {
    t.texture = load_image(texture);
    t.texture_name = texture;
  }
  return t;
}

// Laplacian smoothing of the face normals over edge neighbors (a stand-in for smooth-normals).
inline std::vector<Vec3> smoothed_normals(const MeshArrays& m, int iterations) {
  std::vector<Vec3> n = m.normals, next(n.size());
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t f = 0; f < n.size(); ++f) {
      Vec3 s = n[f] * m.areas[f];
      for (int g : m.adjacent[f])
        if (g >= 0) s += n[g] * m.areas[g];
      const double l = s.norm();
      next[f] = l > 0 ? Vec3(s / l) : n[f];
    }
    n.swap(next);
  }
  return n;
}

// A stand-in for P_N (independent of normal-cvt): 26-direction labels of the smoothed normals,
// split into components that do not cross `cuts` (constraint edges as clip boundaries).
inline Partition standin_partition(const TriMesh& mesh, const std::vector<std::array<int, 2>>& cuts = {}) {
  MeshArrays m = MeshArrays::from(mesh);
  return direction_partition(m, smoothed_normals(m, 10), cuts);
}

struct SurfaceSample {
  int face;
  double b[3];
};

inline std::vector<SurfaceSample> sample_surface(const MeshArrays& m, int n, std::uint64_t seed) {
  std::vector<double> cdf(m.faces.size());
  double acc = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f) cdf[f] = (acc += m.areas[f]);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<SurfaceSample> out(n);
  for (auto& s : out) {
    double r = U(rng) * acc;
    s.face = int(std::lower_bound(cdf.begin(), cdf.end(), r) - cdf.begin());
    if (s.face >= int(cdf.size())) s.face = int(cdf.size()) - 1;
    double r1 = std::sqrt(U(rng)), r2 = U(rng);
    s.b[0] = 1 - r1, s.b[1] = r1 * (1 - r2), s.b[2] = r1 * r2;
  }
  return out;
}

inline void sample_through(const std::vector<Vec2>& uvs, const Image& img, const SurfaceSample& s, float* rgb) {
  Vec2 uv = uvs[3 * s.face] * s.b[0] + uvs[3 * s.face + 1] * s.b[1] + uvs[3 * s.face + 2] * s.b[2];
  float c[4] = {0, 0, 0, 0};
  sample_bilinear(img, uv[0], uv[1], UvWrap::Clamp, c);
  rgb[0] = c[0], rgb[1] = c[1], rgb[2] = c[2];
}

}  // namespace patina::fixtures
