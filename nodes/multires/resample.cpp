#include "nodes/multires/resample.h"
#include "nodes/multires/resample_internal.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <Eigen/SparseCholesky>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"
#include "framework/node.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/metrics/mesh_measures.h"

namespace patina {

namespace {

using namespace resample_detail;

// The point of chart segment a-b halfway along its image on the input surface, by arc length
// of the image sampled at `steps` + 1 points (docs/resample.md, "Surface midpoints").
Vec2 surface_midpoint(const TriMesh& mesh, const ChartLocator& loc, const Vec2& a, const Vec2& b, int steps) {
  std::vector<double> len(steps + 1, 0.0);
  Vec3 prev = loc.locate(mesh, a).position(mesh);
  int hint = -1;
  for (int i = 1; i <= steps; ++i) {
    const Vec2 u = a + (b - a) * (double(i) / steps);
    const SurfacePoint sp = hint >= 0 ? loc.locate_hinted(mesh, u, hint) : loc.locate(mesh, u);
    hint = sp.tri;
    const Vec3 q = sp.position(mesh);
    len[i] = len[i - 1] + (q - prev).norm();
    prev = q;
  }
  const double half = 0.5 * len[steps];
  if (!(half > 0)) return (a + b) * 0.5;
  int i = 1;
  while (i < steps && len[i] < half) ++i;
  const double seg = len[i] - len[i - 1];
  const double t = (double(i - 1) + (seg > 0 ? (half - len[i - 1]) / seg : 0.5)) / steps;
  return a + (b - a) * t;
}

// where chart segments a-c and b-d cross; false when they do not (strictly inside both)
bool segments_cross(const Vec2& a, const Vec2& c, const Vec2& b, const Vec2& d, Vec2& x) {
  const Vec2 r = c - a, s = d - b;
  const double den = cross2(r, s);
  if (!(std::abs(den) > 0)) return false;
  const double t = cross2(b - a, s) / den, w = cross2(b - a, r) / den;
  if (!(t > 0 && t < 1 && w > 0 && w < 1)) return false;
  x = a + r * t;
  return true;
}

// One level of the bilinear subdivision of the chart layout: corner_uv and face_chart of level
// l's quads become those of level l + 1's (edge children at the edges' surface midpoints when
// `midpoints` > 0, resample.h).
void subdivide_chart_layout(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                            const std::vector<std::unique_ptr<ChartLocator>>& locators, const CatmarkHierarchy& h,
                            int l, int midpoints, std::vector<std::array<Vec2, 4>>& corner_uv,
                            std::vector<int>& face_chart) {
  const auto fv = h.faces(l);
  const auto fe = h.face_edges(l);
  const auto children = h.face_children(l);
  const auto parents = h.vertex_parents(l);
  const auto child_faces = h.quads(l + 1);
  std::vector<std::array<Vec2, 4>> next(child_faces.size());
  std::vector<int> next_chart(child_faces.size());
  // surface midpoints of the chart-interior edges, computed once per edge from its first face
  std::vector<Vec2> emid;
  std::vector<char> ehas;
  if (midpoints > 0) {
    const int ne = int(h.edges(l).size());
    std::vector<std::array<int, 2>> first(ne, {-1, -1});
    for (int f = 0; f < int(fe.size()); ++f)
      for (int s = 0; s < 4; ++s)
        if (first[fe[f][s]][0] < 0) first[fe[f][s]] = {f, s};
    emid.resize(ne);
    ehas.assign(ne, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, ne, 256), [&](const auto& range) {
      for (int e = range.begin(); e < range.end(); ++e) {
        const auto [f, s] = first[e];
        if (f < 0) continue;
        const int c = face_chart[f];
        const Vec2 a = corner_uv[f][s], b = corner_uv[f][(s + 1) % 4];
        if (on_one_side(charts[c], a, b)) continue;
        emid[e] = surface_midpoint(mesh, *locators[c], a, b, midpoints);
        ehas[e] = 1;
      }
    });
  }
  for (std::size_t f = 0; f < fv.size(); ++f) {
    const auto& c = corner_uv[f];
    std::array<Vec2, 4> ep;
    for (int s = 0; s < 4; ++s) ep[s] = ehas.empty() || !ehas[fe[f][s]] ? (c[s] + c[(s + 1) % 4]) * 0.5 : emid[fe[f][s]];
    Vec2 fp = (c[0] + c[1] + c[2] + c[3]) * 0.25;  // the face centre, unless the edge children's segments cross
    if (!ehas.empty()) segments_cross(ep[0], ep[2], ep[1], ep[3], fp);
    for (int g : children[f]) {
      next_chart[g] = face_chart[f];
      for (int j = 0; j < 4; ++j) {
        const auto [kind, idx] = parents[child_faces[g][j]];
        Vec2 u(0, 0);
        if (kind == ParentKind::Face) {
          u = fp;
        } else if (kind == ParentKind::Edge) {
          const int s = int(std::find(fe[f].begin(), fe[f].end(), idx) - fe[f].begin());
          u = ep[s % 4];
        } else {
          const int s = int(std::find(fv[f].begin(), fv[f].end(), idx) - fv[f].begin());
          u = c[s % 4];
        }
        next[g][j] = u;
      }
    }
  }
  corner_uv = std::move(next);
  face_chart = std::move(next_chart);
}

// The finest level while resample places it: the input and its charts, the finest quads with
// the chart position of each corner, and per finest vertex its chart, its position there, where
// it lands on the input and its 3D position.
struct FinestLevel {
  const TriMesh& mesh;
  const std::vector<RegionChart>& charts;
  const std::vector<std::unique_ptr<ChartLocator>>& locators;
  std::vector<std::array<int, 4>> finest_faces;
  std::vector<int> face_chart;                 // chart of each finest quad
  std::vector<std::array<Vec2, 4>> corner_uv;  // chart position of each finest quad corner
  std::vector<int> vchart;                     // per finest vertex: its chart (its first face corner's)
  std::vector<Vec2> vuv;                       // its position in that chart
  std::vector<SurfacePoint> where;             // where it lands on the input
  std::vector<char> on_border;                 // on a side chain (seams, creases) of its chart
  std::vector<Vec3> finest;                    // its 3D position
};

// one chart position per finest vertex (its first face corner's), and where it lands on the
// input: on a side chain (seams, creases) or inside a chart
void place_finest_vertices(FinestLevel& fl, int nv) {
  const TriMesh& mesh = fl.mesh;
  const auto& charts = fl.charts;
  const auto& locators = fl.locators;
  const auto& finest_faces = fl.finest_faces;
  const auto& face_chart = fl.face_chart;
  const auto& corner_uv = fl.corner_uv;
  const int nff = int(finest_faces.size());
  auto& vchart = fl.vchart;
  auto& vuv = fl.vuv;
  auto& where = fl.where;
  auto& on_border = fl.on_border;
  auto& finest = fl.finest;
  vchart.assign(nv, -1);
  vuv.resize(nv);
  for (int f = 0; f < nff; ++f)
    for (int j = 0; j < 4; ++j) {
      const int v = finest_faces[f][j];
      if (vchart[v] < 0) vchart[v] = face_chart[f], vuv[v] = corner_uv[f][j];
    }
  for (int v = 0; v < nv; ++v)
    if (vchart[v] < 0) throw InvalidInput("resample: finest vertex " + std::to_string(v) + " has no face");
  // where each finest vertex lands on the input: on a side chain (seams, creases) or inside a chart
  where.resize(nv);
  on_border.assign(nv, 0);
  finest.resize(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      const RegionChart& ch = charts[vchart[v]];
      const Vec2 u = vuv[v];
      bool on_side = false;
      for (int i = 0; i < ch.sides && !on_side; ++i) {
        const Vec2 a = ch.corners[i], b = ch.corners[(i + 1) % ch.sides];
        const Vec2 ab = b - a;
        const double t = OpenMesh::dot(u - a, ab) / ab.sqrnorm();
        if (t < -1e-9 || t > 1 + 1e-9) continue;
        if ((u - (a + ab * t)).norm() > 1e-9) continue;
        where[v] = chain_point(ch, i, std::clamp(t, 0.0, 1.0));
        on_side = true;
      }
      on_border[v] = on_side;
      if (!on_side) where[v] = locators[vchart[v]]->locate(mesh, u);
      finest[v] = where[v].position(mesh);
    }
  });
}

// exact closest points on the input, built when first needed
struct LazyClosestPoints {
  const TriangleSoup& input_soup;
  std::unique_ptr<ClosestPointIndex> cpi_index;
  const ClosestPointIndex& operator()() {
    if (!cpi_index) cpi_index = std::make_unique<ClosestPointIndex>(input_soup);
    return *cpi_index;
  }
};

// the moves after placement (relaxation, untangling, crease and chain snapping), with the quads
// around each finest vertex and the input normals built once
void move_finest_vertices(FinestLevel& fl, const ResampleParams& p, LazyClosestPoints& cpi) {
  const TriMesh& mesh = fl.mesh;
  const auto& charts = fl.charts;
  const auto& locators = fl.locators;
  const auto& finest_faces = fl.finest_faces;
  const auto& face_chart = fl.face_chart;
  auto& corner_uv = fl.corner_uv;
  auto& vuv = fl.vuv;
  auto& where = fl.where;
  auto& finest = fl.finest;
  const auto& vchart = fl.vchart;
  const auto& on_border = fl.on_border;
  const int nv = int(vuv.size());
  const VertexQuads vq(nv, finest_faces);
  const InputNormals normals(mesh);
  if (p.relax > 0)
    relax_in_charts(mesh, charts, locators, finest_faces, face_chart, corner_uv, vchart, on_border, vq, p.relax, vuv,
                    where, finest);
  if (p.untangle > 0)
    untangle_in_charts(mesh, charts, locators, finest_faces, face_chart, corner_uv, on_border, vq, normals, p.untangle,
                       p.untangle_reach, vuv, where, finest);
  if (p.snap_creases > 0)
    snap_to_creases(mesh, charts, locators, finest_faces, face_chart, corner_uv, on_border, vq, normals, cpi(),
                    p.snap_creases, vuv, where, finest);
  if (p.snap_creases > 0 && p.snap_chains)
    snap_chain_vertices(mesh, charts, finest_faces, face_chart, corner_uv, on_border, vq, cpi(), p.snap_creases, vuv,
                        where, finest);
}

// the diagonal each finest quad is split along (choose_diagonals)
std::vector<std::uint8_t> finest_diagonals(const FinestLevel& fl, LazyClosestPoints& cpi) {
  const TriMesh& mesh = fl.mesh;
  const auto& charts = fl.charts;
  const auto& where = fl.where;
  const auto& vchart = fl.vchart;
  const int nv = int(where.size());
  std::vector<int> near(nv, -1);  // an input triangle at each finest vertex (a hint)
  for (int v = 0; v < nv; ++v) {
    const SurfacePoint& sp = where[v];
    if (sp.tri >= 0) near[v] = charts[vchart[v]].faces[sp.tri];
    else if (sp.v[0] >= 0)
      for (auto fh : mesh.mesh.vf_range(OMesh::VertexHandle(sp.v[0]))) near[v] = fh.idx();
  }
  return choose_diagonals(fl.finest_faces, fl.finest, near, cpi(), 1e-5 * referenced_bbox(cpi.input_soup).diagonal());
}

// the input's vertex colors at each finest vertex (barycentric at where it lands)
std::vector<Vec3> finest_vertex_colors(const TriMesh& mesh, const std::vector<SurfacePoint>& where) {
  const int nv = int(where.size());
  std::vector<Vec3> finest_colors(nv);
  for (int v = 0; v < nv; ++v) {
    Vec3 col(0, 0, 0);
    for (int j = 0; j < 3; ++j) col += mesh.vertex_colors[where[v].v[j]] * where[v].b[j];
    finest_colors[v] = col;
  }
  return finest_colors;
}

// texture coordinates: barycentric in the input face the vertex lands in (for a vertex on a
// side chain, the face of its chart's region along that chain edge / at that corner)
std::vector<Vec2> finest_texture_uvs(const FinestLevel& fl, const Partition& part) {
  const TriMesh& mesh = fl.mesh;
  const auto& charts = fl.charts;
  const auto& where = fl.where;
  const auto& vchart = fl.vchart;
  const int nv = int(where.size());
  std::vector<Vec2> finest_uvs(nv);
  auto corner_uv_of = [&](int f, int v) {
    const auto fv = mesh.face_vertices(f);
    for (int k = 0; k < 3; ++k)
      if (fv[k] == v) return mesh.corner_uvs[3 * std::size_t(f) + k];
    return mesh.corner_uvs[3 * std::size_t(f)];
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      const SurfacePoint& sp = where[v];
      const RegionChart& ch = charts[vchart[v]];
      int f = -1;
      if (sp.tri >= 0) {
        f = ch.faces[sp.tri];
      } else {
        const auto a = OMesh::VertexHandle(sp.v[0]), b = OMesh::VertexHandle(sp.v[1]);
        if (sp.v[0] != sp.v[1] && sp.b[1] > 0) {
          const auto he = mesh.mesh.find_halfedge(a, b);
          for (auto hh : {he, he.is_valid() ? mesh.mesh.opposite_halfedge_handle(he) : he})
            if (hh.is_valid() && f < 0) {
              const auto fh = mesh.mesh.face_handle(hh);
              if (fh.is_valid() && part.labels[fh.idx()] == ch.region) f = fh.idx();
            }
        }
        if (f < 0)
          for (auto fh : mesh.mesh.vf_range(a))
            if (part.labels[fh.idx()] == ch.region && (f < 0 || fh.idx() < f)) f = fh.idx();
      }
      Vec2 u(0, 0);
      if (f >= 0)
        for (int j = 0; j < 3; ++j)
          if (sp.b[j] != 0) u += corner_uv_of(f, sp.v[j]) * sp.b[j];
      finest_uvs[v] = u;
    }
  });
  return finest_uvs;
}

// per-vertex values of every level from the finest one's: a coarser vertex takes the value of
// the vertex it becomes one level finer
template <class T>
void coarser_levels(const CatmarkHierarchy& h, int levels, const std::vector<T>& finest, std::vector<std::vector<T>>& out) {
  const int last = levels - 1;
  out.resize(levels);
  out[last] = finest;
  for (int l = last - 1; l >= 0; --l) {
    const auto child = h.vertex_children(l);
    out[l].resize(child.size());
    for (std::size_t v = 0; v < child.size(); ++v) out[l][v] = out[l + 1][child[v]];
  }
}


}  // namespace

TriMesh level_trimesh(const MultiresSurface& s, int level) {
  TriMesh t;  // returned without a copy (an OpenMesh mesh has no move: assignment copies it)
  level_trimesh(s, level, t);
  return t;
}

void level_trimesh(const MultiresSurface& s, int level, TriMesh& t) {
  const auto& lv = s.levels.at(level);
  t.mesh.clear();
  t.vertex_colors.clear();
  t.corner_uvs.clear();
  t.mesh.reserve(lv.points.size(), 3 * lv.faces.size() + lv.points.size(), 2 * lv.faces.size());
  for (const auto& p : lv.points) t.mesh.add_vertex(p);
  for (const auto& tri : level_triangles(s, level, lv.points)) {
    const auto fh = t.mesh.add_face(OMesh::VertexHandle(tri[0]), OMesh::VertexHandle(tri[1]),
                                    OMesh::VertexHandle(tri[2]));
    if (!fh.is_valid())
      throw InvalidInput("resample: level " + std::to_string(level) + " is not a manifold quad mesh (triangle " +
                         std::to_string(tri[0]) + " " + std::to_string(tri[1]) + " " + std::to_string(tri[2]) +
                         " could not be added); report this with the graph");
  }
  t.mesh.update_face_normals();
  if (level < int(s.level_colors.size()) && s.level_colors[level].size() == lv.points.size())
    t.vertex_colors = s.level_colors[level];
  if (level < int(s.level_uvs.size()) && s.level_uvs[level].size() == lv.points.size()) {
    t.corner_uvs.reserve(3 * t.mesh.n_faces());
    for (int f = 0; f < int(t.mesh.n_faces()); ++f)
      for (int v : t.face_vertices(f)) t.corner_uvs.push_back(s.level_uvs[level][v]);
  }
  t.source_name = "multires level " + std::to_string(level);
}

ResampleResult resample(const TriMesh& mesh, const Partition& part, const PolyMesh& coarse, const QuadMesh& quads,
                        const ResampleParams& p) {
  resample_params().check(p);
  if (quads.faces.empty()) throw InvalidInput("resample: M_H0 has no quads");
  std::unique_ptr<tbb::global_control> gc;
  if (p.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, p.threads);

  ParameterizeParams pp;
  pp.weights = p.weights;
  pp.polygon = p.polygon;
  pp.stretch_iterations = p.stretch;
  const std::vector<RegionChart> charts = parameterize(mesh, part, coarse, pp);
  std::vector<std::unique_ptr<ChartLocator>> locators(charts.size());
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t i) { locators[i] = std::make_unique<ChartLocator>(charts[i]); });

  const CatmarkHierarchy h = CatmarkHierarchy::from_quads(int(quads.points.size()), quads.faces, quads.creases, p.levels);
  // chart position of every face corner, level by level (bilinear subdivision of the layout)
  std::vector<std::array<Vec2, 4>> corner_uv = layout_quads_in_charts(coarse, quads, p.polygon);
  if (p.balance > 0) balance_layout(mesh, charts, locators, quads, p.balance, 0.5, corner_uv);
  std::vector<int> face_chart = quads.face_coarse;
  for (int l = 0; l + 1 < p.levels; ++l)
    subdivide_chart_layout(mesh, charts, locators, h, l, p.midpoints, corner_uv, face_chart);
  const int last = p.levels - 1;
  FinestLevel fl{mesh, charts, locators, h.quads(last), std::move(face_chart), std::move(corner_uv), {}, {}, {}, {}, {}};
  const int nv = h.num_vertices(last);
  place_finest_vertices(fl, nv);
  const TriangleSoup input_soup = soup_from_mesh(mesh.mesh);
  LazyClosestPoints cpi{input_soup, nullptr};
  if (p.relax > 0 || p.untangle > 0 || p.snap_creases > 0) move_finest_vertices(fl, p, cpi);
  std::vector<std::uint8_t> finest_split;
  if (p.diagonals) finest_split = finest_diagonals(fl, cpi);
  const bool colors = !mesh.vertex_colors.empty();
  const std::vector<Vec3> finest_colors = colors ? finest_vertex_colors(mesh, fl.where) : std::vector<Vec3>();
  const bool uvs = mesh.num_faces() > 0 && mesh.corner_uvs.size() == 3 * mesh.num_faces();
  const std::vector<Vec2> finest_uvs = uvs ? finest_texture_uvs(fl, part) : std::vector<Vec2>();

  ResampleResult r;
  r.surface = analyze(h, fl.finest, quads.faces, quads.creases, p.analysis);
  r.surface.finest_split = std::move(finest_split);
  if (uvs) coarser_levels(h, p.levels, finest_uvs, r.surface.level_uvs);
  if (colors) {
    coarser_levels(h, p.levels, finest_colors, r.surface.level_colors);
    r.surface.finest_colors = finest_colors;
  }
  level_trimesh(r.surface, last, r.finest);
  r.finest.source_name = mesh.source_name;
  if (uvs) r.finest.texture = mesh.texture, r.finest.texture_name = mesh.texture_name;
  return r;
}

}  // namespace patina

namespace patina {

const ParamBinding<ResampleParams>& resample_params() {
  using P = ResampleParams;
  static const auto b =
      ParamBinding<P>("resample")
          .integer("levels", &P::levels, 1, 8, "L, the number of levels M_H0..M_H(L-1)")
          .choice("analysis", &P::analysis,
                  {{AnalysisMethod::LeastSquares, "least-squares"}, {AnalysisMethod::Restriction, "restriction"}},
                  "coarser levels: least-squares fit of the refinement, or the vertex children")
          .choice("weights", &P::weights, {{ParamWeights::MeanValue, "mean-value"}, {ParamWeights::Harmonic, "harmonic"}},
                  "interior parameterization weights (harmonic = cotangent clamped >= 0)")
          .choice("polygon", &P::polygon,
                  {{ChartPolygon::Angles, "angles"},
                   {ChartPolygon::Ellipse, "ellipse"},
                   {ChartPolygon::ArcLength, "arc-length"},
                   {ChartPolygon::Regular, "regular"}},
                  "chart polygon of each coarse face: the region's corner angles (clamped to [10, 135] deg) with sides "
                  "close to the chains' arc lengths, else (or with ellipse) corners spaced by arc length on an ellipse "
                  "of the region's shape, on the unit circle, or the regular k-gon")
          .integer("stretch", &P::stretch, 0, 100,
                   "stretch-minimizing reweighting rounds per chart (Yoshizawa et al. 2004; 0 = the plain map)")
          .integer("balance", &P::balance, 0, 1000,
                   "Gauss-Seidel sweeps evening out the surface areas of the M_H0 quads inside each chart (0 = none)")
          .boolean("diagonals", &P::diagonals,
                   "split each bent finest quad into triangles along the diagonal that lies nearer the input "
                   "(kept in the surface; false = the shorter diagonal)")
          .boolean("snap_chains", &P::snap_chains,
                   "with snap_creases: where an input edge bent by that much ends inside a coarse edge chain, "
                   "the nearest finest vertex on the chain moves onto that input vertex")
          .real("snap_creases", &P::snap_creases, 0.0, 90.0,
                "input edges bent by at least this many degrees pull the nearer endpoint of each finest edge "
                "crossing them onto the crossing (0 = off)")
          .integer("midpoints", &P::midpoints, 0, 64,
                   "each level's chart-interior edges split at half their arc length on the input, measured at this "
                   "many samples (0 = at their chart midpoints: the bilinear grid)")
          .integer("relax", &P::relax, 0, 1000,
                   "Gauss-Seidel sweeps relaxing the finest vertices inside their charts (0 = none)")
          .integer("untangle", &P::untangle, 0, 1000,
                   "sweeps moving the free vertices of folded finest quads towards their neighbours, on the input (0 = none)")
          .real("untangle_reach", &P::untangle_reach, 0.0, 100.0,
                "untangled vertices stay within this many of their shortest incident edge of where they were placed (0 = no bound)")
          .integer("threads", &P::threads, 0, 256, "0 = all cores; does not change results")
          .no_effect();
  return b;
}

NodeSpec make_resample_spec() {
  NodeSpec s;
  s.type = "resample";
  s.version = 13;  // CHANGELOG.md
  s.doc = "Catmull-Clark multiresolution surface over M_H0: regions parameterized over their coarse polygons, "
          "finest level placed on the input, analysis into levels + detail vectors";
  s.inputs = {{"mesh", "TriMesh", "the input surface (its vertex colors and texture coordinates are carried to every level)"},
              {"partition", "Partition", "P_S, the regions of the coarse faces"},
              {"coarse", "PolyMesh", "M_B with its edge chains"},
              {"quads", "QuadMesh", "M_H0 with face_coarse (and creases)"}};
  s.outputs = {{"surface", "MultiresSurface", "levels M_H0..M_H(L-1), details, creases, colors"},
               {"finest", "TriMesh", "the finest level as triangles, each bent quad split along the diagonal nearer the input"}};
  s.params = resample_params().specs();
  s.bound_params = resample_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = resample_params().read(ps);
    // the result stays where resample built it: `finest` points into it (an OpenMesh mesh has
    // no move, so moving the TriMesh out would copy it)
    auto r = std::make_shared<ResampleResult>(resample(in.get<TriMesh>("mesh"), in.get<Partition>("partition"),
                                                       in.get<PolyMesh>("coarse"), in.get<QuadMesh>("quads"), p));
    ctx.log(std::to_string(r->surface.levels.size()) + " levels, finest " +
            std::to_string(r->surface.levels.back().points.size()) + " vertices / " +
            std::to_string(r->surface.levels.back().faces.size()) + " quads");
    auto surface = std::make_shared<MultiresSurface>(std::move(r->surface));
    std::shared_ptr<const TriMesh> finest(r, &r->finest);
    return {{"surface", surface}, {"finest", finest}};
  };
  return s;
}

}  // namespace patina
