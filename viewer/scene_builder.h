#pragma once
// The builder of a Scene (viewer/scene.h): the drawings of each value type (scene_types.cpp) on
// the surfaces, overlays and dressing they share (scene_builder.cpp). Internal to viewer/.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkColorTransferFunction.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkLightKit.h>
#include <vtkPlaneSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRendererCollection.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTexture.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include "framework/errors.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/palette.h"
#include "viewer/scene.h"
#include "viewer/vtk_data.h"

namespace patina::viewer::scene_detail {

inline constexpr double kSurfaceGray[3] = {0.80, 0.80, 0.78};
inline constexpr double kUnderlayGray[3] = {0.88, 0.88, 0.86};
inline constexpr double kEdgeColor[3] = {0.12, 0.12, 0.14};
inline constexpr double kTextColor[3] = {0.10, 0.10, 0.12};

inline double diagonal(const std::vector<Vec3>& pts) {
  if (pts.empty()) return 1;
  Vec3 lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo.minimize(p);
    hi.maximize(p);
  }
  double d = (hi - lo).norm();
  return d > 0 ? d : 1;
}

inline std::vector<Vec3> mesh_points(const OMesh& m) {
  std::vector<Vec3> pts(m.n_vertices());
  for (auto vh : m.vertices()) pts[vh.idx()] = m.point(vh);
  return pts;
}

inline vtkSmartPointer<vtkUnsignedCharArray> colors_array(const std::vector<Rgb>& c) {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName("colors");
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (int k = 0; k < 3; ++k) a->SetTypedComponent(static_cast<vtkIdType>(i), k, c[i][k]);
  }
  return a;
}

inline vtkSmartPointer<vtkDoubleArray> scalar_array(const std::vector<double>& v) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName("scalar");
  a->SetNumberOfTuples(static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    a->SetValue(static_cast<vtkIdType>(i), std::isfinite(v[i]) ? v[i] : 1e30);
  }
  return a;
}

inline vtkSmartPointer<vtkColorTransferFunction> transfer(const std::vector<std::array<double, 4>>& map) {
  auto ctf = vtkSmartPointer<vtkColorTransferFunction>::New();
  for (const auto& p : map) ctf->AddRGBPoint(p[0], p[1], p[2], p[3]);
  ctf->ClampingOn();
  return ctf;
}

inline Rgb rgb01(const Vec3& c) {
  Rgb o;
  for (int k = 0; k < 3; ++k) {
    double v = std::isfinite(c[k]) ? std::clamp(c[k], 0.0, 1.0) : 0.0;
    o[k] = static_cast<std::uint8_t>(std::lround(v * 255));
  }
  return o;
}

inline Rgb mix_white(const Rgb& c, double t) {
  Rgb o;
  for (int k = 0; k < 3; ++k) o[k] = static_cast<std::uint8_t>(std::lround(c[k] + (255 - c[k]) * t));
  return o;
}

// Adjacency of labelled faces given as vertex loops (faces sharing an edge, different labels).
inline std::vector<std::vector<int>> loop_adjacency(const std::vector<std::vector<int>>& loops,
                                             const std::vector<int>& labels, int n) {
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (std::size_t f = 0; f < loops.size(); ++f) {
    const auto& l = loops[f];
    for (std::size_t i = 0; i < l.size(); ++i) {
      int a = l[i], b = l[(i + 1) % l.size()];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
    }
  }
  std::vector<std::set<int>> adj(n);
  for (const auto& [e, fs] : edge_faces) {
    for (int a : fs) {
      for (int b : fs) {
        int la = labels[a], lb = labels[b];
        if (la != lb && la >= 0 && lb >= 0 && la < n && lb < n) adj[la].insert(lb);
      }
    }
  }
  std::vector<std::vector<int>> out(n);
  for (int i = 0; i < n; ++i) out[i].assign(adj[i].begin(), adj[i].end());
  return out;
}

class Builder {
 public:
  Builder(const ViewItem& item, const ViewOptions& o) : item_(item), o_(o) {
    scene_.main = vtkSmartPointer<vtkRenderer>::New();
  }

  Scene build();

 private:
  // --- surfaces -----------------------------------------------------------------------------
  bool edges_for(std::size_t faces) const;
  vtkSmartPointer<vtkActor> surface_actor(vtkPolyData* pd, bool edges, vtkRenderer* ren = nullptr);
  void lighting(vtkActor* a) const;
  static void direct_colors(vtkActor* a, vtkPolyData* pd, const std::vector<Rgb>& c, bool cells);
  void mapped_colors(vtkActor* a, vtkPolyData* pd, const std::vector<double>& v, bool cells,
                     const std::vector<std::array<double, 4>>& map, const std::string& bar_title);
  void main_surface(vtkPolyData* pd, std::size_t faces);

  // --- overlays -----------------------------------------------------------------------------
  void tubes(const std::vector<Vec3>& pts, const std::vector<std::vector<int>>& lines, double radius,
             const double color[3], vtkRenderer* ren = nullptr);
  void spheres(const std::vector<Vec3>& centers, const std::vector<Rgb>& colors, double radius);
  void label_boundaries(const OMesh& m, const std::vector<int>& labels);
  std::vector<Rgb> partition_colors(const OMesh& m, const Partition& p);

  // --- the types ----------------------------------------------------------------------------
  void trimesh(const TriMesh& tm);
  vtkSmartPointer<vtkPolyData> textured_polydata(const TriMesh& tm);
  static vtkSmartPointer<vtkPolyData> textured_polydata(const std::vector<Vec3>& pts,
                                                        const std::vector<std::array<int, 3>>& tris,
                                                        const std::vector<Vec2>& uvs);
  void texture_on(vtkActor* a, const Image& img);
  void error_field(const ErrorField& e);
  void atlas(const Atlas& a);
  std::string type_of_companion() const { return std::string(item_.companion->type_name()); }
  void side_layout(double split, bool side_left);
  void side_title(const std::string& text);
  void side_image(const Image& img, const std::string& title);
  void facefield(const FaceField& field);
  void partition(const Partition& p);
  void underlay(const OMesh& m);
  void generators(const Generators& g);
  void constraints(const Constraints& c);
  void polymesh(const PolyMesh& pm);
  void quads(const std::vector<Vec3>& pts, const std::vector<std::array<int, 4>>& faces,
             const std::vector<double>& shape, const std::vector<int>* valences,
             const std::vector<int>* coarse, const std::vector<Vec3>* colors, const std::string& what);
  void quadmesh(const QuadMesh& q);
  void multires(const MultiresSurface& s);
  void image(const Image& img);

  // --- dressing -----------------------------------------------------------------------------
  void style_text(vtkTextActor* t, double x, double y) const;
  void background(vtkRenderer* r) const;
  void decorate();

  const ViewItem& item_;
  const ViewOptions& o_;
  Scene scene_;
  std::string main_title_suffix_;
  bool share_camera_ = false, side_is_image_ = false, flat_main_ = false;
};

}  // namespace patina::viewer::scene_detail
