#include "nodes/multires/edit_variational.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina {

std::vector<Vec3> level_vertex_normals(const MultiresSurface::Level& lv) {
  std::vector<Vec3> n(lv.points.size(), Vec3(0, 0, 0));
  for (const auto& q : lv.faces) {
    const Vec3 fn = OpenMesh::cross(lv.points[q[2]] - lv.points[q[0]], lv.points[q[3]] - lv.points[q[1]]);
    for (int v : q) n[v] += fn;
  }
  for (auto& x : n) {
    const double l = x.norm();
    if (l > 0) x /= l;
  }
  return n;
}

namespace {

std::string ids_hint(int n) { return " (ids are in [0, " + std::to_string(n) + "))"; }

void check_ids(const std::vector<int>& ids, int n, int level, const char* what) {
  for (int v : ids)
    if (v < 0 || v >= n)
      throw InvalidInput(std::string("edit: ") + what + " id " + std::to_string(v) + " is not a control point" +
                         (level >= 0 ? " of level " + std::to_string(level) : std::string()) + ids_hint(n));
}

// neighbours of each point along the quads' edges, sorted
std::vector<std::vector<int>> neighbours(const MultiresSurface::Level& lv) {
  std::vector<std::vector<int>> nb(lv.points.size());
  for (const auto& q : lv.faces)
    for (int i = 0; i < 4; ++i) {
      nb[q[i]].push_back(q[(i + 1) % 4]);
      nb[q[(i + 1) % 4]].push_back(q[i]);
    }
  for (auto& x : nb) {
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end()), x.end());
  }
  return nb;
}

}  // namespace

std::vector<Vec3> handle_displacements(const MultiresSurface::Level& lv, const std::vector<int>& handles,
                                       const EditTransform& t) {
  const int n = int(lv.points.size());
  check_ids(handles, n, -1, "handle");
  if (!(t.scale > 0) || !std::isfinite(t.scale))
    throw InvalidInput("edit: scale must be a finite number > 0, got " + std::to_string(t.scale));
  std::vector<Vec3> out(handles.size(), Vec3(0, 0, 0));
  if (handles.empty()) return out;
  Vec3 c(0, 0, 0);
  for (int h : handles) c += lv.points[h];
  c /= double(handles.size());
  Vec3 normal(0, 0, 0);
  if (t.normal_offset != 0) {
    const auto vn = level_vertex_normals(lv);
    for (int h : handles) normal += vn[h];
    const double l = normal.norm();
    if (!(l > 0)) throw InvalidInput("edit: the handles' average normal is zero (they face opposite ways); use 'displacement'");
    normal /= l;
  }
  // rotation matrix (Rodrigues) rows
  Vec3 r0(1, 0, 0), r1(0, 1, 0), r2(0, 0, 1);
  if (t.rotate_deg != 0) {
    const double al = t.rotate_axis.norm();
    if (!(al > 0) || !std::isfinite(al))
      throw InvalidInput("edit: rotate_axis must be a non-zero vector when rotate_deg is set, got [" +
                         std::to_string(t.rotate_axis[0]) + ", " + std::to_string(t.rotate_axis[1]) + ", " +
                         std::to_string(t.rotate_axis[2]) + "]");
    const Vec3 k = t.rotate_axis / al;
    const double a = t.rotate_deg * M_PI / 180.0, cs = std::cos(a), sn = std::sin(a), oc = 1 - cs;
    r0 = Vec3(cs + k[0] * k[0] * oc, k[0] * k[1] * oc - k[2] * sn, k[0] * k[2] * oc + k[1] * sn);
    r1 = Vec3(k[1] * k[0] * oc + k[2] * sn, cs + k[1] * k[1] * oc, k[1] * k[2] * oc - k[0] * sn);
    r2 = Vec3(k[2] * k[0] * oc - k[1] * sn, k[2] * k[1] * oc + k[0] * sn, cs + k[2] * k[2] * oc);
  }
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const Vec3 p = lv.points[handles[i]];
    Vec3 q = p - c;
    if (t.rotate_deg != 0) q = Vec3(OpenMesh::dot(r0, q), OpenMesh::dot(r1, q), OpenMesh::dot(r2, q));
    q = c + q * t.scale + t.translate + normal * t.normal_offset;
    out[i] = q - p;
  }
  return out;
}

VariationalRegion::VariationalRegion(const MultiresSurface::Level& lv, int level, std::vector<int> handles,
                                     const RoiSpec& spec)
    : handles_(std::move(handles)) {
  const int n = int(lv.points.size());
  if (handles_.empty())
    throw InvalidInput("edit: a variational edit needs handles: list control points of level " + std::to_string(level) +
                       " in 'vertices'");
  check_ids(handles_, n, level, "handle");
  check_ids(spec.vertices, n, level, "ROI point");
  check_ids(spec.fixed, n, level, "fixed point");
  if (spec.rings < 0) throw InvalidInput("edit: roi_rings must be >= 0, got " + std::to_string(spec.rings));
  std::vector<char> is_handle(n, 0), in_roi(n, 0);
  for (int v : handles_) {
    if (is_handle[v]) throw InvalidInput("edit: handle " + std::to_string(v) + " is listed twice in 'vertices'");
    is_handle[v] = 1;
  }
  const auto nb = neighbours(lv);
  if (!spec.vertices.empty()) {
    for (int v : spec.vertices) in_roi[v] = 1;
    for (int v : handles_)
      if (!in_roi[v])
        throw InvalidInput("edit: handle " + std::to_string(v) + " of level " + std::to_string(level) +
                           " is outside the ROI, so it is fixed and cannot be moved; add it to 'roi'");
  } else {
    std::vector<int> front = handles_;
    for (int v : front) in_roi[v] = 1;
    for (int r = 0; r < spec.rings && !front.empty(); ++r) {
      std::vector<int> next;
      for (int v : front)
        for (int u : nb[v])
          if (!in_roi[u]) in_roi[u] = 1, next.push_back(u);
      front = std::move(next);
    }
  }
  for (int v : spec.fixed) {
    if (is_handle[v])
      throw InvalidInput("edit: handle " + std::to_string(v) + " of level " + std::to_string(level) +
                         " is a fixed point (listed in 'fixed'); a fixed point cannot be moved: remove it from "
                         "'fixed' or from 'vertices'");
    in_roi[v] = 0;
  }
  std::vector<int> free_index(n, -1), handle_index(n, -1);
  for (int v = 0; v < n; ++v) {
    if (!in_roi[v]) continue;
    roi_.push_back(v);
    if (!is_handle[v]) free_index[v] = int(free_.size()), free_.push_back(v);
  }
  for (std::size_t i = 0; i < handles_.size(); ++i) handle_index[handles_[i]] = int(i);
  anchored_ = int(roi_.size()) < n;
  // every free point must be tied to a handle or a fixed point through the net, else the
  // energy has a flat direction (a free part translating rigidly)
  std::vector<char> reached(n, 0);
  std::deque<int> queue;
  for (int v = 0; v < n; ++v)
    if (free_index[v] < 0) reached[v] = 1, queue.push_back(v);
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (int u : nb[v])
      if (!reached[u]) reached[u] = 1, queue.push_back(u);
  }
  for (int v : free_)
    if (!reached[v])
      throw InvalidInput("edit: ROI point " + std::to_string(v) + " of level " + std::to_string(level) +
                         " lies in a part of the control net with no handle and no fixed point: the thin-plate "
                         "energy does not determine it; add a handle there or leave that part out of the ROI");
  if (free_.empty()) return;
  // energy rows: the free points and their neighbours; (L d)_i = d_i - mean of the neighbours
  std::vector<char> is_row(n, 0);
  for (int v : free_) {
    is_row[v] = 1;
    for (int u : nb[v]) is_row[u] = 1;
  }
  std::vector<Eigen::Triplet<double>> tf, th;
  int row = 0;
  for (int i = 0; i < n; ++i) {
    if (!is_row[i]) continue;
    if (nb[i].empty()) {
      ++row;
      continue;
    }
    const double w = -1.0 / double(nb[i].size());
    auto put = [&](int j, double c) {
      if (free_index[j] >= 0) tf.emplace_back(row, free_index[j], c);
      else if (handle_index[j] >= 0) th.emplace_back(row, handle_index[j], c);
    };
    put(i, 1.0);
    for (int j : nb[i]) put(j, w);
    ++row;
  }
  Eigen::SparseMatrix<double> lf(row, int(free_.size())), lh(row, int(handles_.size()));
  lf.setFromTriplets(tf.begin(), tf.end());
  lh.setFromTriplets(th.begin(), th.end());
  const Eigen::SparseMatrix<double> lft = lf.transpose();
  const Eigen::SparseMatrix<double> a = lft * lf;
  coupling_ = lft * lh;
  ldlt_.compute(a);
  if (ldlt_.info() != Eigen::Success)
    throw SolverError("edit: the thin-plate system of " + std::to_string(free_.size()) + " free points on level " +
                      std::to_string(level) + " could not be factorised");
}

std::vector<Vec3> VariationalRegion::solve(const std::vector<Vec3>& dh) const {
  if (dh.size() != handles_.size())
    throw InvalidInput("edit: " + std::to_string(dh.size()) + " handle displacements for " +
                       std::to_string(handles_.size()) + " handles");
  // without a fixed point the energy ignores a common translation: solve for the handles'
  // deviation from their mean, so a rigid translation is reproduced exactly
  Vec3 m(0, 0, 0);
  if (!anchored_) {
    for (const auto& d : dh) m += d;
    m /= double(dh.size());
  }
  Eigen::MatrixXd b(handles_.size(), 3);
  for (std::size_t i = 0; i < dh.size(); ++i)
    for (int c = 0; c < 3; ++c) b(Eigen::Index(i), c) = dh[i][c] - m[c];
  Eigen::MatrixXd x;
  if (!free_.empty()) {
    const Eigen::MatrixXd rhs = -(coupling_ * b);
    x = ldlt_.solve(rhs);
    if (ldlt_.info() != Eigen::Success || !x.allFinite())
      throw SolverError("edit: the thin-plate solve failed (" + std::to_string(free_.size()) + " free points)");
  }
  std::vector<Vec3> out(roi_.size());
  std::size_t fi = 0;
  std::vector<int> hpos(roi_.size(), -1);
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    const auto it = std::lower_bound(roi_.begin(), roi_.end(), handles_[i]);
    hpos[it - roi_.begin()] = int(i);
  }
  for (std::size_t k = 0; k < roi_.size(); ++k) {
    if (hpos[k] >= 0) {
      out[k] = dh[hpos[k]];
    } else {
      const auto r = Eigen::Index(fi++);
      out[k] = Vec3(x(r, 0), x(r, 1), x(r, 2)) + m;
    }
  }
  return out;
}

SupportSynthesis::SupportSynthesis(const MultiresSurface& s) : h_(hierarchy_of(s)) {
  const int nl = int(s.levels.size());
  if (int(s.details.size()) != nl)
    throw InvalidInput("edit: the surface has " + std::to_string(nl) + " levels and " + std::to_string(s.details.size()) +
                       " detail levels");
  for (int l = 0; l < nl; ++l) {
    if (int(s.levels[l].points.size()) != h_.num_vertices(l))
      throw InvalidInput("edit: level " + std::to_string(l) + " has " + std::to_string(s.levels[l].points.size()) +
                         " points, its topology " + std::to_string(h_.num_vertices(l)));
    if (l > 0 && s.details[l].size() != s.levels[l].points.size())
      throw InvalidInput("edit: level " + std::to_string(l) + " has " + std::to_string(s.details[l].size()) +
                         " details for " + std::to_string(s.levels[l].points.size()) + " points");
  }
  topo_.resize(std::max(0, nl - 1));
  for (int l = 0; l + 1 < nl; ++l) {
    auto& t = topo_[l];
    h_.refinement_rows(l, t.offs, t.cols, t.vals);
    t.faces = h_.faces(l);
    t.face_edges = h_.face_edges(l);
    t.vertex_faces.assign(h_.num_vertices(l), {});
    for (std::size_t f = 0; f < t.faces.size(); ++f)
      for (int v : t.faces[f]) t.vertex_faces[v].push_back(int(f));
    t.face_child.assign(t.faces.size(), -1);
    t.edge_child.assign(h_.edges(l).size(), -1);
    t.vertex_child.assign(h_.num_vertices(l), -1);
    const auto par = h_.vertex_parents(l);
    for (std::size_t w = 0; w < par.size(); ++w) {
      const auto [kind, idx] = par[w];
      (kind == ParentKind::Face ? t.face_child : kind == ParentKind::Edge ? t.edge_child : t.vertex_child)[idx] = int(w);
    }
  }
}

std::vector<std::vector<int>> SupportSynthesis::support(int level, const std::vector<int>& points) const {
  const int nl = h_.num_levels();
  if (level < 0 || level >= nl)
    throw InvalidInput("edit: level must be in [0, " + std::to_string(nl - 1) + "], got " + std::to_string(level));
  std::vector<std::vector<int>> out(nl);
  out[level] = points;
  std::sort(out[level].begin(), out[level].end());
  out[level].erase(std::unique(out[level].begin(), out[level].end()), out[level].end());
  check_ids(out[level], h_.num_vertices(level), level, "ROI point");
  for (int l = level; l + 1 < nl; ++l) {
    const auto& t = topo_[l];
    std::vector<char> face_seen(t.faces.size(), 0), mark(h_.num_vertices(l + 1), 0);
    for (int v : out[l])
      for (int f : t.vertex_faces[v]) {
        if (face_seen[f]) continue;
        face_seen[f] = 1;
        // a face's child, its edges' children and its corners' children read its corners
        mark[t.face_child[f]] = 1;
        for (int e : t.face_edges[f]) mark[t.edge_child[e]] = 1;
        for (int u : t.faces[f]) mark[t.vertex_child[u]] = 1;
      }
    for (int w = 0; w < int(mark.size()); ++w)
      if (mark[w]) out[l + 1].push_back(w);
  }
  return out;
}

Vec3 SupportSynthesis::refine(int l, int w, const std::vector<Vec3>& p) const {
  const auto& t = topo_[l];
  Vec3 s(0, 0, 0);
  for (int k = t.offs[w]; k < t.offs[w + 1]; ++k) s += p[t.cols[k]] * t.vals[k];
  return s;
}

void SupportSynthesis::apply(MultiresSurface& s, int level, const std::vector<int>& verts,
                             const std::vector<Vec3>& positions, const std::vector<std::vector<int>>& support) const {
  const int nl = h_.num_levels();
  if (verts.size() != positions.size())
    throw InvalidInput("edit: " + std::to_string(positions.size()) + " positions for " + std::to_string(verts.size()) +
                       " points");
  if (int(support.size()) != nl) throw InvalidInput("edit: the support has the wrong number of levels");
  auto& pts = s.levels[level].points;
  for (std::size_t i = 0; i < verts.size(); ++i) pts[verts[i]] = positions[i];
  using Range = tbb::blocked_range<std::size_t>;
  if (level > 0) {
    // keep P_l = S(P_(l-1)) + F d_l: re-express the moved points' details
    const auto& coarse = s.levels[level - 1].points;
    auto& d = s.details[level];
    tbb::parallel_for(Range(0, verts.size(), 256), [&](const Range& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        const int v = verts[i];
        d[v] = h_.frame(level - 1, v, coarse).to_local(pts[v] - refine(level - 1, v, coarse));
      }
    });
  }
  for (int l = level; l + 1 < nl; ++l) {
    const auto& coarse = s.levels[l].points;
    const auto& d = s.details[l + 1];
    auto& next = s.levels[l + 1].points;
    const auto& sup = support[l + 1];
    tbb::parallel_for(Range(0, sup.size(), 1024), [&](const Range& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        const int w = sup[i];
        next[w] = refine(l, w, coarse) + h_.frame(l, w, coarse).to_world(d[w]);
      }
    });
  }
}

void apply_variational(const SupportSynthesis& syn, const VariationalRegion& region,
                       const std::vector<std::vector<int>>& support, const MultiresSurface& start, int level,
                       const EditTransform& t, MultiresSurface& out) {
  const auto& lv = start.levels.at(level);
  const std::vector<Vec3> d = region.solve(handle_displacements(lv, region.handles(), t));
  const auto& roi = region.roi();
  std::vector<Vec3> moved(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) moved[i] = lv.points[roi[i]] + d[i];
  syn.apply(out, level, roi, moved, support);
}

}  // namespace patina
