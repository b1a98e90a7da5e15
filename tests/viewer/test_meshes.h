#pragma once
// Small values built in code for the viewer tests (grid meshes, partitions, quads, levels).
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkSmartPointer.h>

#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/geometry/types.h"
#include "tests/fixtures/meshes.h"

namespace patina::fixtures {

// bumpy_grid(n, n, bump) as the shared value the viewer items hold: n x n squares over
// [0, n]^2, faces 2k, 2k+1 are square k (row-major), counter-clockwise seen from +z.
inline std::shared_ptr<TriMesh> grid_mesh(int n, double bump = 0.0) {
  return std::make_shared<TriMesh>(bumpy_grid(n, n, bump));
}

// regions = blocks of b x b squares of the n x n grid
inline std::shared_ptr<Partition> block_partition(int n, int b) {
  auto p = std::make_shared<Partition>();
  int nb = (n + b - 1) / b;
  p->num_regions = nb * nb;
  p->regions.resize(p->num_regions);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      int r = (j / b) * nb + i / b;
      p->labels.push_back(r);
      p->labels.push_back(r);
      p->regions[r].faces += 2;
      p->regions[r].area += 1.0;
    }
  }
  for (int r = 0; r < p->num_regions; ++r) {
    p->regions[r].normal = Vec3(0, 0, 1);
    p->regions[r].center = Vec3((r % nb + 0.5) * b, (r / nb + 0.5) * b, 0);
    p->regions[r].parent = r / 2;
  }
  return p;
}

// one region per face
inline std::shared_ptr<Partition> face_partition(const TriMesh& m) {
  auto p = std::make_shared<Partition>();
  p->num_regions = static_cast<int>(m.mesh.n_faces());
  for (int f = 0; f < p->num_regions; ++f) p->labels.push_back(f);
  p->regions.resize(p->num_regions);
  return p;
}

// a unit square and, right of it, a parallelogram with a 31 degree corner (shape number 2.25)
inline std::shared_ptr<QuadMesh> square_and_skewed() {
  auto q = std::make_shared<QuadMesh>();
  q->points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
               {1.5, 0, 0}, {2.5, 0, 0}, {4.0, 0.9, 0}, {3.0, 0.9, 0}};
  q->faces = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  q->face_coarse = {0, 1};
  q->valences = {2, 2, 2, 2, 2, 2, 2, 2};
  q->creases = {{0, 1}};
  return q;
}

// an m x m quad grid on a curved sheet over [0, 4]^2
inline MultiresSurface::Level quad_level(int m) {
  MultiresSurface::Level lv;
  for (int j = 0; j <= m; ++j) {
    for (int i = 0; i <= m; ++i) {
      double x = 4.0 * i / m, y = 4.0 * j / m;
      lv.points.push_back(Vec3(x, y, 0.5 * std::sin(x) * std::cos(0.8 * y)));
    }
  }
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < m; ++i) {
      int a = j * (m + 1) + i;
      lv.faces.push_back({a, a + 1, a + m + 2, a + m + 1});
    }
  }
  return lv;
}

inline std::shared_ptr<MultiresSurface> multires(int levels) {
  auto s = std::make_shared<MultiresSurface>();
  for (int l = 0; l < levels; ++l) {
    s->levels.push_back(quad_level(2 << l));
    s->details.emplace_back();
    if (l > 0) {
      for (std::size_t v = 0; v < s->levels.back().points.size(); ++v) s->details.back().push_back(Vec3(0.01 * v, 0, 0.5));
    }
  }
  for (std::size_t v = 0; v < s->levels.back().points.size(); ++v) {
    s->finest_colors.push_back(Vec3(double(v % 7) / 6, 0.5, 1.0 - double(v % 5) / 4));
  }
  s->creases = {{0, 1}};
  return s;
}

// M_B of a grid_mesh(n): coarse faces are b x b blocks, chains run along the grid lines
inline std::shared_ptr<PolyMesh> block_polymesh(const TriMesh& grid, int n, int b) {
  auto pm = std::make_shared<PolyMesh>();
  const int nb = n / b;
  auto input_id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= nb; ++j) {
    for (int i = 0; i <= nb; ++i) {
      pm->points.push_back(grid.point(input_id(i * b, j * b)));
      pm->point_input_vertex.push_back(input_id(i * b, j * b));
    }
  }
  auto cv = [&](int i, int j) { return j * (nb + 1) + i; };
  for (int j = 0; j <= nb; ++j) {
    for (int i = 0; i <= nb; ++i) {
      for (int dir = 0; dir < 2; ++dir) {
        int i1 = i + (dir == 0), j1 = j + (dir == 1);
        if (i1 > nb || j1 > nb) continue;
        PolyMesh::Edge e;
        e.v0 = cv(i, j);
        e.v1 = cv(i1, j1);
        for (int k = 0; k <= b; ++k) {
          e.chain.push_back(dir == 0 ? input_id(i * b + k, j * b) : input_id(i * b, j * b + k));
        }
        e.boundary = (dir == 0 && (j == 0 || j == nb)) || (dir == 1 && (i == 0 || i == nb));
        e.sharp = dir == 0 && j == nb / 2;
        pm->edges.push_back(e);
      }
    }
  }
  for (int j = 0; j < nb; ++j) {
    for (int i = 0; i < nb; ++i) {
      pm->faces.push_back({cv(i, j), cv(i + 1, j), cv(i + 1, j + 1), cv(i, j + 1)});
      pm->face_region.push_back(j * nb + i);
    }
  }
  return pm;
}

inline std::shared_ptr<Image> checker_image(int w, int h) {
  auto img = std::make_shared<Image>();
  img->width = w;
  img->height = h;
  img->channels = 3;
  img->pixels.resize(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      bool on = ((x / 8) + (y / 8)) % 2;
      img->at(x, y, 0) = on ? 0.9f : 0.2f;
      img->at(x, y, 1) = float(x) / w;
      img->at(x, y, 2) = float(y) / h;
    }
  }
  return img;
}

struct Png {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> rgb;  // top row first
  const unsigned char* at(int x, int y) const { return &rgb[(std::size_t(y) * width + x) * channels]; }
};

inline Png read_png(const std::string& path) {
  auto r = vtkSmartPointer<vtkPNGReader>::New();
  r->SetFileName(path.c_str());
  r->Update();
  auto* img = r->GetOutput();
  Png p;
  int dims[3];
  img->GetDimensions(dims);
  p.width = dims[0];
  p.height = dims[1];
  p.channels = img->GetNumberOfScalarComponents();
  p.rgb.resize(std::size_t(p.width) * p.height * p.channels);
  auto* src = static_cast<unsigned char*>(img->GetScalarPointer());
  for (int y = 0; y < p.height; ++y) {
    std::copy(src + std::size_t(p.height - 1 - y) * p.width * p.channels,
              src + std::size_t(p.height - y) * p.width * p.channels,
              p.rgb.begin() + std::size_t(y) * p.width * p.channels);
  }
  return p;
}

}  // namespace patina::fixtures
