#include "nodes/resample.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <Eigen/SparseCholesky>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"
#include "framework/node.h"

namespace patina {

namespace {

using EdgeKey = std::pair<int, int>;
EdgeKey key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

}  // namespace

std::vector<std::array<Vec2, 4>> layout_quads_in_charts(const PolyMesh& c, const QuadMesh& q) {
  const int nf = int(q.faces.size());
  if (int(q.face_coarse.size()) != nf)
    throw InvalidInput("resample: M_H0 has " + std::to_string(nf) + " quads but " +
                       std::to_string(q.face_coarse.size()) + " face_coarse entries");
  std::map<EdgeKey, std::vector<int>> edge_faces;
  for (int f = 0; f < nf; ++f) {
    const int cf = q.face_coarse[f];
    if (cf < 0 || cf >= int(c.faces.size()))
      throw InvalidInput("resample: M_H0 quad " + std::to_string(f) + " lies in coarse face " + std::to_string(cf) +
                         ", outside [0, " + std::to_string(c.faces.size()) + ")");
    for (int j = 0; j < 4; ++j) {
      const int v = q.faces[f][j];
      if (v < 0 || v >= int(q.points.size()))
        throw InvalidInput("resample: M_H0 quad " + std::to_string(f) + " has vertex id " + std::to_string(v) +
                           " outside [0, " + std::to_string(q.points.size()) + ")");
      edge_faces[key(v, q.faces[f][(j + 1) % 4])].push_back(f);
    }
  }
  // coarse edge -> coarse faces
  std::vector<std::vector<int>> coarse_edge_faces(c.edges.size());
  for (int cf = 0; cf < int(c.faces.size()); ++cf)
    for (int e : c.face_edges[cf])
      if (e >= 0 && e < int(c.edges.size())) coarse_edge_faces[e].push_back(cf);
  std::vector<std::vector<int>> patch(c.faces.size());
  for (int f = 0; f < nf; ++f) patch[q.face_coarse[f]].push_back(f);

  std::vector<std::array<Vec2, 4>> out(nf);
  std::vector<Vec2> uv(q.points.size());
  std::vector<int> local(q.points.size(), -1);
  for (int cf = 0; cf < int(c.faces.size()); ++cf) {
    const int k = int(c.faces[cf].size());
    const std::string where = "resample: the M_H0 quads of coarse face " + std::to_string(cf);
    if (patch[cf].empty()) throw InvalidInput(where + ": there are none (face_coarse never names it)");
    // directed boundary edges of the patch (the patch on the left)
    std::map<int, int> next;
    std::map<int, int> across;  // start vertex -> coarse face on the other side (-1: mesh boundary)
    for (int f : patch[cf])
      for (int j = 0; j < 4; ++j) {
        const int a = q.faces[f][j], b = q.faces[f][(j + 1) % 4];
        const auto& ef = edge_faces[key(a, b)];
        int other = -1;
        bool inside = false;
        for (int g : ef)
          if (g != f) {
            if (q.face_coarse[g] == cf) inside = true;
            else other = q.face_coarse[g];
          }
        if (inside) continue;
        if (!next.emplace(a, b).second)
          throw InvalidInput(where + " do not form a disk: vertex " + std::to_string(a) +
                             " appears twice on their boundary");
        across[a] = other;
      }
    if (int(next.size()) != 2 * k)
      throw InvalidInput(where + " have " + std::to_string(next.size()) + " boundary edges; a " + std::to_string(k) +
                         "-sided coarse face needs " + std::to_string(2 * k) + " (two per side)");
    std::vector<int> loop{next.begin()->first};
    while (int(loop.size()) < 2 * k) {
      auto it = next.find(loop.back());
      if (it == next.end() || it->second == loop.front())
        throw InvalidInput(where + ": their boundary is not a single loop");
      loop.push_back(it->second);
    }
    if (next[loop.back()] != loop.front()) throw InvalidInput(where + ": their boundary is not a single loop");
    // what each coarse side borders
    std::vector<int> side_other(k, -1);
    for (int i = 0; i < k; ++i) {
      const int e = c.face_edges[cf][i];
      if (e < 0 || e >= int(c.edges.size())) throw InvalidInput(where + ": side edge id out of range");
      int other = -1;
      int self = 0;
      for (int g : coarse_edge_faces[e]) {
        if (g == cf) ++self;
        else other = g;
      }
      if (self > 1 && other < 0) other = cf;
      side_other[i] = other;
    }
    // the cyclic shift that puts corner 0 on the loop: neighbours must match side by side;
    // among matching shifts, the one whose corners are nearest M_B's corners
    int best = -1;
    double best_cost = 1e300;
    for (int s = 0; s < 2 * k; ++s) {
      bool ok = true;
      double cost = 0;
      for (int i = 0; i < k && ok; ++i) {
        const int v0 = loop[(s + 2 * i) % (2 * k)], v1 = loop[(s + 2 * i + 1) % (2 * k)];
        ok = across[v0] == side_other[i] && across[v1] == side_other[i];
        cost += (q.points[v0] - c.points[c.faces[cf][i]]).sqrnorm();
      }
      if (ok && cost < best_cost) best_cost = cost, best = s;
    }
    if (best < 0)
      throw InvalidInput(where + ": their boundary does not follow the coarse face's sides (neighbouring coarse "
                         "faces do not match); check face_coarse and the orientation of M_H0");
    // boundary on the k-gon, interior by a uniform (Tutte) embedding
    std::vector<int> verts;
    for (int f : patch[cf])
      for (int v : q.faces[f])
        if (local[v] < 0) local[v] = int(verts.size()), verts.push_back(v);
    std::vector<char> fixed(verts.size(), 0);
    for (int i = 0; i < k; ++i) {
      const int v0 = loop[(best + 2 * i) % (2 * k)], v1 = loop[(best + 2 * i + 1) % (2 * k)];
      uv[v0] = polygon_corner(k, i);
      uv[v1] = (polygon_corner(k, i) + polygon_corner(k, i + 1)) * 0.5;
      fixed[local[v0]] = fixed[local[v1]] = 1;
    }
    std::vector<int> unknown(verts.size(), -1);
    int nu = 0;
    for (std::size_t i = 0; i < verts.size(); ++i)
      if (!fixed[i]) unknown[i] = nu++;
    if (nu > 0) {
      std::map<EdgeKey, int> pe;
      for (int f : patch[cf])
        for (int j = 0; j < 4; ++j) pe[key(local[q.faces[f][j]], local[q.faces[f][(j + 1) % 4]])] = 1;
      std::vector<Eigen::Triplet<double>> trip;
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nu, 2);
      std::vector<double> deg(nu, 0);
      auto add = [&](int i, int j) {
        if (unknown[i] < 0) return;
        deg[unknown[i]] += 1;
        if (unknown[j] >= 0) trip.emplace_back(unknown[i], unknown[j], -1.0);
        else rhs(unknown[i], 0) += uv[verts[j]][0], rhs(unknown[i], 1) += uv[verts[j]][1];
      };
      for (const auto& [e, one] : pe) add(e.first, e.second), add(e.second, e.first);
      for (int i = 0; i < nu; ++i) trip.emplace_back(i, i, deg[i] > 0 ? deg[i] : 1.0);
      Eigen::SparseMatrix<double> a(nu, nu);
      a.setFromTriplets(trip.begin(), trip.end());
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(a);
      const Eigen::MatrixXd x = solver.solve(rhs);
      if (solver.info() != Eigen::Success || !x.allFinite())
        throw SolverError(where + ": the layout of their interior vertices failed");
      for (std::size_t i = 0; i < verts.size(); ++i)
        if (unknown[i] >= 0) uv[verts[i]] = Vec2(x(unknown[i], 0), x(unknown[i], 1));
    }
    for (int f : patch[cf])
      for (int j = 0; j < 4; ++j) out[f][j] = uv[q.faces[f][j]];
    for (int v : verts) local[v] = -1;
    // where quadrangulate recorded each M_H0 vertex on M_B, use that layout instead (the
    // straight-edged split of the k-gon); the Tutte layout above stays as the check of the
    // patch structure and as the fallback for a face whose locations do not resolve
    if (q.vertex_location.size() == q.points.size()) {
      bool ok = true;
      std::vector<std::array<Vec2, 4>> loc(patch[cf].size());
      for (std::size_t pf = 0; pf < patch[cf].size() && ok; ++pf)
        for (int j = 0; j < 4 && ok; ++j) {
          const auto& L = q.vertex_location[q.faces[patch[cf][pf]][j]];
          const auto& corners = c.faces[cf];
          if (L.kind == QuadVertexLocation::Kind::Corner) {
            const auto it = std::find(corners.begin(), corners.end(), L.id);
            ok = it != corners.end() && std::count(corners.begin(), corners.end(), L.id) == 1;
            if (ok) loc[pf][j] = polygon_corner(k, int(it - corners.begin()));
          } else if (L.kind == QuadVertexLocation::Kind::Edge) {
            const auto& fe = c.face_edges[cf];
            const auto it = std::find(fe.begin(), fe.end(), L.id);
            ok = it != fe.end() && std::count(fe.begin(), fe.end(), L.id) == 1 && L.id < int(c.edges.size());
            if (ok) {
              const int i = int(it - fe.begin());
              const bool fwd = c.edges[L.id].v0 == corners[i];
              const double t = fwd ? L.weight[0] : 1.0 - L.weight[0];
              loc[pf][j] = polygon_corner(k, i) * (1.0 - t) + polygon_corner(k, i + 1) * t;
            }
          } else {
            ok = L.id == cf;
            Vec2 u(0, 0);
            double wsum = 0;
            for (int m = 0; m < 4 && ok; ++m) {
              if (L.corner[m] < 0) continue;
              ok = L.corner[m] < k;
              u += polygon_corner(k, L.corner[m]) * L.weight[m];
              wsum += L.weight[m];
            }
            ok = ok && std::fabs(wsum - 1.0) < 1e-9;
            loc[pf][j] = u;
          }
        }
      if (ok)
        for (std::size_t pf = 0; pf < patch[cf].size(); ++pf) out[patch[cf][pf]] = loc[pf];
    }
  }
  return out;
}

TriMesh level_trimesh(const MultiresSurface& s, int level) {
  const auto& lv = s.levels.at(level);
  TriMesh t;
  for (const auto& p : lv.points) t.mesh.add_vertex(p);
  for (const auto& f : lv.faces) {
    std::array<OMesh::VertexHandle, 4> h;
    for (int j = 0; j < 4; ++j) h[j] = OMesh::VertexHandle(f[j]);
    const double d02 = (lv.points[f[0]] - lv.points[f[2]]).sqrnorm();
    const double d13 = (lv.points[f[1]] - lv.points[f[3]]).sqrnorm();
    if (d02 <= d13) {
      t.mesh.add_face(h[0], h[1], h[2]);
      t.mesh.add_face(h[0], h[2], h[3]);
    } else {
      t.mesh.add_face(h[0], h[1], h[3]);
      t.mesh.add_face(h[1], h[2], h[3]);
    }
  }
  t.mesh.update_face_normals();
  if (level < int(s.level_colors.size()) && s.level_colors[level].size() == lv.points.size())
    t.vertex_colors = s.level_colors[level];
  t.source_name = "multires level " + std::to_string(level);
  return t;
}

ResampleResult resample(const TriMesh& mesh, const Partition& part, const PolyMesh& coarse, const QuadMesh& quads,
                        const ResampleParams& p) {
  if (p.levels < 1 || p.levels > 8)
    throw InvalidInput("resample: levels must be in [1, 8], got " + std::to_string(p.levels));
  if (quads.faces.empty()) throw InvalidInput("resample: M_H0 has no quads");
  std::unique_ptr<tbb::global_control> gc;
  if (p.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, p.threads);

  ParameterizeParams pp;
  pp.weights = p.weights;
  const std::vector<RegionChart> charts = parameterize(mesh, part, coarse, pp);
  std::vector<std::unique_ptr<ChartLocator>> locators(charts.size());
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t i) { locators[i] = std::make_unique<ChartLocator>(charts[i]); });

  const CatmarkHierarchy h = CatmarkHierarchy::from_quads(int(quads.points.size()), quads.faces, quads.creases, p.levels);
  // chart position of every face corner, level by level (bilinear subdivision of the layout)
  std::vector<std::array<Vec2, 4>> corner_uv = layout_quads_in_charts(coarse, quads);
  std::vector<int> face_chart = quads.face_coarse;
  for (int l = 0; l + 1 < p.levels; ++l) {
    const auto fv = h.faces(l);
    const auto fe = h.face_edges(l);
    const auto children = h.face_children(l);
    const auto parents = h.vertex_parents(l);
    const auto child_faces = h.quads(l + 1);
    std::vector<std::array<Vec2, 4>> next(child_faces.size());
    std::vector<int> next_chart(child_faces.size());
    for (std::size_t f = 0; f < fv.size(); ++f) {
      const auto& c = corner_uv[f];
      for (int g : children[f]) {
        next_chart[g] = face_chart[f];
        for (int j = 0; j < 4; ++j) {
          const auto [kind, idx] = parents[child_faces[g][j]];
          Vec2 u(0, 0);
          if (kind == ParentKind::Face) {
            u = (c[0] + c[1] + c[2] + c[3]) * 0.25;
          } else if (kind == ParentKind::Edge) {
            const int s = int(std::find(fe[f].begin(), fe[f].end(), idx) - fe[f].begin());
            u = (c[s % 4] + c[(s + 1) % 4]) * 0.5;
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
  // one chart position per finest vertex: its first face corner
  const int last = p.levels - 1;
  const auto finest_faces = h.quads(last);
  const int nv = h.num_vertices(last);
  std::vector<int> vchart(nv, -1);
  std::vector<Vec2> vuv(nv);
  for (std::size_t f = 0; f < finest_faces.size(); ++f)
    for (int j = 0; j < 4; ++j) {
      const int v = finest_faces[f][j];
      if (vchart[v] < 0) vchart[v] = face_chart[f], vuv[v] = corner_uv[f][j];
    }
  std::vector<Vec3> finest(nv);
  const bool colors = !mesh.vertex_colors.empty();
  std::vector<Vec3> finest_colors(colors ? nv : 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      if (vchart[v] < 0) throw InvalidInput("resample: finest vertex " + std::to_string(v) + " has no face");
      const RegionChart& ch = charts[vchart[v]];
      const Vec2 u = vuv[v];
      SurfacePoint sp;
      bool on_side = false;
      for (int i = 0; i < ch.sides && !on_side; ++i) {
        const Vec2 a = polygon_corner(ch.sides, i), b = polygon_corner(ch.sides, i + 1);
        const Vec2 ab = b - a;
        const double t = OpenMesh::dot(u - a, ab) / ab.sqrnorm();
        if (t < -1e-9 || t > 1 + 1e-9) continue;
        if ((u - (a + ab * t)).norm() > 1e-9) continue;
        sp = chain_point(ch, i, std::clamp(t, 0.0, 1.0));
        on_side = true;
      }
      if (!on_side) sp = locators[vchart[v]]->locate(mesh, u);
      finest[v] = sp.position(mesh);
      if (colors) {
        Vec3 col(0, 0, 0);
        for (int j = 0; j < 3; ++j) col += mesh.vertex_colors[sp.v[j]] * sp.b[j];
        finest_colors[v] = col;
      }
    }
  });

  ResampleResult r;
  r.surface = analyze(h, finest, quads.faces, quads.creases, p.analysis);
  if (colors) {
    r.surface.level_colors.resize(p.levels);
    r.surface.level_colors[last] = finest_colors;
    for (int l = last - 1; l >= 0; --l) {
      const auto child = h.vertex_children(l);
      r.surface.level_colors[l].resize(child.size());
      for (std::size_t v = 0; v < child.size(); ++v) r.surface.level_colors[l][v] = r.surface.level_colors[l + 1][child[v]];
    }
    r.surface.finest_colors = finest_colors;
  }
  r.finest = level_trimesh(r.surface, last);
  r.finest.source_name = mesh.source_name;
  return r;
}

}  // namespace patina

namespace patina {

NodeSpec make_resample_spec() {
  const ResampleParams d;
  NodeSpec s;
  s.type = "resample";
  s.version = 1;
  s.doc = "Catmull-Clark multiresolution surface over M_H0: regions parameterized over their coarse polygons, "
          "finest level placed on the input, analysis into levels + detail vectors";
  s.inputs = {{"mesh", "TriMesh", "the input surface (its vertex colors are carried to every level)"},
              {"partition", "Partition", "P_S, the regions of the coarse faces"},
              {"coarse", "PolyMesh", "M_B with its edge chains"},
              {"quads", "QuadMesh", "M_H0 with face_coarse (and creases)"}};
  s.outputs = {{"surface", "MultiresSurface", "levels M_H0..M_H(L-1), details, creases, colors"},
               {"finest", "TriMesh", "the finest level, quads split along the shorter diagonal"}};
  s.params = {ParamSpec::integer("levels", d.levels, 1, 8, "L, the number of levels M_H0..M_H(L-1)"),
              ParamSpec::choice("analysis", "least-squares", {"least-squares", "restriction"},
                                "coarser levels: least-squares fit of the refinement, or the vertex children"),
              ParamSpec::choice("weights", "mean-value", {"mean-value", "harmonic"},
                                "interior parameterization weights (harmonic = cotangent clamped >= 0)"),
              ParamSpec::integer("threads", d.threads, 0, 256, "0 = all cores; does not change results").no_effect()};
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    ResampleParams p;
    p.levels = int(ps.get_int("levels"));
    p.analysis = ps.get_string("analysis") == "restriction" ? AnalysisMethod::Restriction : AnalysisMethod::LeastSquares;
    p.weights = ps.get_string("weights") == "harmonic" ? ParamWeights::Harmonic : ParamWeights::MeanValue;
    p.threads = int(ps.get_int("threads"));
    auto r = resample(in.get<TriMesh>("mesh"), in.get<Partition>("partition"), in.get<PolyMesh>("coarse"),
                      in.get<QuadMesh>("quads"), p);
    ctx.log(std::to_string(r.surface.levels.size()) + " levels, finest " +
            std::to_string(r.surface.levels.back().points.size()) + " vertices / " +
            std::to_string(r.surface.levels.back().faces.size()) + " quads");
    auto surface = std::make_shared<MultiresSurface>(std::move(r.surface));
    auto finest = std::make_shared<TriMesh>(std::move(r.finest));
    return {{"surface", surface}, {"finest", finest}};
  };
  return s;
}

}  // namespace patina
