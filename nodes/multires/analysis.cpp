#include "nodes/multires/analysis.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

// The normal-equations operator R^T R of a refinement matrix R, applied without forming it
// (Eigen's documented matrix-free solver interface: the operator as an EigenBase with a
// GEMV product), so conjugate gradients need neither the sparse product nor R as a second
// matrix: R^T is R's compressed rows read as compressed columns.
namespace patina {
class NormalOperator;
}
namespace Eigen {
namespace internal {
template <>
struct traits<patina::NormalOperator> : public traits<SparseMatrix<double>> {};
}  // namespace internal
}  // namespace Eigen

namespace patina {
class NormalOperator : public Eigen::EigenBase<NormalOperator> {
 public:
  using Scalar = double;
  using RealScalar = double;
  using StorageIndex = int;
  using Map = Eigen::Map<const Eigen::SparseMatrix<double>>;
  enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic, IsRowMajor = false };
  using Rows = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  //! rt: R^T (coarse x fine, compressed columns); rt_rows: the same matrix by rows
  NormalOperator(const Map& rt, const Rows& rt_rows) : rt_(&rt), rows_(&rt_rows) {}
  Eigen::Index rows() const { return rt_->rows(); }
  Eigen::Index cols() const { return rt_->rows(); }
  template <typename Rhs>
  Eigen::Product<NormalOperator, Rhs, Eigen::AliasFreeProduct> operator*(const Eigen::MatrixBase<Rhs>& x) const {
    return Eigen::Product<NormalOperator, Rhs, Eigen::AliasFreeProduct>(*this, x.derived());
  }
  const Map& rt() const { return *rt_; }
  //! dst += alpha R^T (R x): both products as row gathers in parallel (each output is one
  //! sequential sum in the stored order, so the result does not depend on the thread count),
  //! R x into this operator's own buffer (one operator per concurrent solve)
  template <typename X, typename Dest>
  void apply(const X& x, Dest& dst, double alpha) const {
    const Map& rt = *rt_;
    buf_.resize(rt.cols());
    const int* outer = rt.outerIndexPtr();
    const int* inner = rt.innerIndexPtr();
    const double* val = rt.valuePtr();
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, rt.cols(), 8192), [&](const auto& r) {
      for (Eigen::Index j = r.begin(); j < r.end(); ++j) {
        double s = 0;
        for (int k = outer[j]; k < outer[j + 1]; ++k) s += val[k] * x.coeff(inner[k]);
        buf_[j] = s;
      }
    });
    const int* router = rows_->outerIndexPtr();
    const int* rinner = rows_->innerIndexPtr();
    const double* rval = rows_->valuePtr();
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, rows_->rows(), 8192), [&](const auto& r) {
      for (Eigen::Index i = r.begin(); i < r.end(); ++i) {
        double s = 0;
        for (int k = router[i]; k < router[i + 1]; ++k) s += rval[k] * buf_[rinner[k]];
        dst.coeffRef(i) += alpha * s;
      }
    });
  }

 private:
  const Map* rt_;
  const Rows* rows_;
  mutable Eigen::VectorXd buf_;
};

//! Jacobi preconditioner of R^T R: the squared norms of R's columns.
class NormalDiagonal {
 public:
  NormalDiagonal() = default;
  template <typename M>
  explicit NormalDiagonal(const M& op) { compute(op); }
  NormalDiagonal& analyzePattern(const NormalOperator&) { return *this; }
  NormalDiagonal& factorize(const NormalOperator& op) { return compute(op); }
  NormalDiagonal& compute(const NormalOperator& op) {
    const auto& rt = op.rt();
    inv_ = Eigen::VectorXd::Zero(rt.rows());
    for (int j = 0; j < rt.outerSize(); ++j)
      for (NormalOperator::Map::InnerIterator it(rt, j); it; ++it) inv_[it.row()] += it.value() * it.value();
    for (Eigen::Index i = 0; i < inv_.size(); ++i) inv_[i] = inv_[i] > 0 ? 1.0 / inv_[i] : 1.0;
    return *this;
  }
  template <typename Rhs>
  Eigen::VectorXd solve(const Eigen::MatrixBase<Rhs>& b) const { return inv_.cwiseProduct(b); }
  Eigen::ComputationInfo info() const { return Eigen::Success; }

 private:
  Eigen::VectorXd inv_;
};
}  // namespace patina

namespace Eigen {
namespace internal {
template <typename Rhs>
struct generic_product_impl<patina::NormalOperator, Rhs, SparseShape, DenseShape, GemvProduct>
    : generic_product_impl_base<patina::NormalOperator, Rhs,
                                generic_product_impl<patina::NormalOperator, Rhs>> {
  using Scalar = typename Product<patina::NormalOperator, Rhs>::Scalar;
  template <typename Dest>
  static void scaleAndAddTo(Dest& dst, const patina::NormalOperator& op, const Rhs& rhs, const Scalar& alpha) {
    op.apply(rhs, dst, alpha);
  }
};
}  // namespace internal
}  // namespace Eigen

namespace patina {

namespace osd = OpenSubdiv::Far;
namespace sdc = OpenSubdiv::Sdc;

namespace {

// Primvar types for OpenSubdiv's PrimvarRefiner (Clear + AddWithWeight).
struct OsdPoint {
  double x[3] = {0, 0, 0};
  void Clear() { x[0] = x[1] = x[2] = 0; }
  void AddWithWeight(const OsdPoint& s, double w) {
    x[0] += w * s.x[0];
    x[1] += w * s.x[1];
    x[2] += w * s.x[2];
  }
};
static_assert(sizeof(OsdPoint) == sizeof(Vec3));

// A row of the refinement matrix: the weights of the coarse vertices.
// Records the refinement matrix: a level-l vertex is a column (`src`), a level-(l+1) vertex
// appends its (row, column, weight) triplets, contiguously (OpenSubdiv fills one child at a
// time: Clear, then its weights). Edge and vertex children also read the face children of
// the same level; their recorded rows are expanded. Duplicates are summed by setFromTriplets.
struct OsdRowRecorder {
  int row = -1;
  bool src = false;
  std::size_t begin = 0, end = 0;
  std::vector<Eigen::Triplet<double>>* out = nullptr;
  void Clear() { begin = end = out->size(); }
  void AddWithWeight(const OsdRowRecorder& s, double weight) {
    if (s.src) {
      out->emplace_back(row, s.row, weight);
    } else {
      for (std::size_t i = s.begin; i < s.end; ++i) {
        const Eigen::Triplet<double> t = (*out)[i];
        out->emplace_back(row, t.col(), t.value() * weight);
      }
    }
    end = out->size();
  }
};

struct OsdFaceId {
  int id = -1;
  void Clear() { id = -1; }
  void AddWithWeight(const OsdFaceId& s, double) { id = s.id; }
};

Vec3 newell(const std::vector<Vec3>& p, osd::ConstIndexArray fv) {
  Vec3 n(0, 0, 0);
  const int k = fv.size();
  if (k == 4) return OpenMesh::cross(p[fv[2]] - p[fv[0]], p[fv[3]] - p[fv[1]]);
  for (int i = 0; i < k; ++i) n += OpenMesh::cross(p[fv[i]], p[fv[(i + 1) % k]]);
  return n;
}

// An orthonormal frame from a normal and a tangent hint; falls back to world axes when
// either is degenerate (the same rule in analysis and synthesis keeps the round trip exact).
Frame make_frame(Vec3 n, Vec3 t) {
  Frame f;
  const double nl = n.norm();
  if (!(nl > 1e-300) || !std::isfinite(nl)) return f;
  n /= nl;
  t -= n * OpenMesh::dot(t, n);
  double tl = t.norm();
  if (!(tl > 1e-12 * std::max(1.0, nl)) || !std::isfinite(tl)) {
    // the world axis least aligned with n
    const int a = std::fabs(n[0]) <= std::fabs(n[1]) && std::fabs(n[0]) <= std::fabs(n[2]) ? 0
                  : std::fabs(n[1]) <= std::fabs(n[2])                                 ? 1
                                                                                        : 2;
    t = Vec3(0, 0, 0);
    t[a] = 1;
    t -= n * OpenMesh::dot(t, n);
    tl = t.norm();
  }
  f.n = n;
  f.u = t / tl;
  f.v = OpenMesh::cross(f.n, f.u);
  return f;
}

}  // namespace

struct CatmarkHierarchy::Impl {
  std::unique_ptr<osd::TopologyRefiner> refiner;
  int levels = 1;
  std::vector<std::vector<std::pair<ParentKind, int>>> parents;  // per level l: parents of l+1
};

CatmarkHierarchy::CatmarkHierarchy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CatmarkHierarchy::~CatmarkHierarchy() = default;
CatmarkHierarchy::CatmarkHierarchy(CatmarkHierarchy&&) noexcept = default;
CatmarkHierarchy& CatmarkHierarchy::operator=(CatmarkHierarchy&&) noexcept = default;

CatmarkHierarchy::CatmarkHierarchy(int num_vertices, const std::vector<std::vector<int>>& faces,
                                   const std::vector<std::array<int, 2>>& creases, int num_levels) {
  if (num_levels < 1 || num_levels > 10)
    throw InvalidInput("multires: levels must be in [1, 10], got " + std::to_string(num_levels));
  if (faces.empty()) throw InvalidInput("multires: the control mesh has no faces");
  std::vector<int> counts, indices;
  counts.reserve(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (faces[f].size() < 3)
      throw InvalidInput("multires: control face " + std::to_string(f) + " has " +
                         std::to_string(faces[f].size()) + " vertices (need >= 3)");
    counts.push_back(int(faces[f].size()));
    for (int v : faces[f]) {
      if (v < 0 || v >= num_vertices)
        throw InvalidInput("multires: control face " + std::to_string(f) + " has vertex id " +
                           std::to_string(v) + " outside [0, " + std::to_string(num_vertices) + ")");
      indices.push_back(v);
    }
  }
  std::vector<int> crease_idx;
  std::vector<float> crease_w;
  for (const auto& c : creases) {
    if (c[0] < 0 || c[0] >= num_vertices || c[1] < 0 || c[1] >= num_vertices)
      throw InvalidInput("multires: crease (" + std::to_string(c[0]) + ", " + std::to_string(c[1]) +
                         ") has a vertex id outside [0, " + std::to_string(num_vertices) + ")");
    crease_idx.push_back(c[0]);
    crease_idx.push_back(c[1]);
    crease_w.push_back(sdc::Crease::SHARPNESS_INFINITE);
  }
  osd::TopologyDescriptor desc;
  desc.numVertices = num_vertices;
  desc.numFaces = int(faces.size());
  desc.numVertsPerFace = counts.data();
  desc.vertIndicesPerFace = indices.data();
  desc.numCreases = int(creases.size());
  desc.creaseVertexIndexPairs = crease_idx.data();
  desc.creaseWeights = crease_w.data();
  sdc::Options opts;
  opts.SetVtxBoundaryInterpolation(sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = osd::TopologyRefinerFactory<osd::TopologyDescriptor>;
  auto impl = std::make_unique<Impl>();
  impl->refiner.reset(Factory::Create(desc, Factory::Options(sdc::SCHEME_CATMARK, opts)));
  if (!impl->refiner)
    throw InvalidInput("multires: OpenSubdiv rejected the control mesh (" + std::to_string(num_vertices) +
                       " vertices, " + std::to_string(faces.size()) +
                       " faces): check for non-manifold or inconsistently oriented faces");
  // a crease pair that is not an edge is silently ignored by OpenSubdiv: reject it instead
  const auto& base = impl->refiner->GetLevel(0);
  for (const auto& c : creases)
    if (base.FindEdge(c[0], c[1]) < 0)
      throw InvalidInput("multires: crease (" + std::to_string(c[0]) + ", " + std::to_string(c[1]) +
                         ") is not an edge of the control mesh");
  impl->levels = num_levels;
  if (num_levels > 1) {
    osd::TopologyRefiner::UniformOptions uo(num_levels - 1);
    uo.fullTopologyInLastLevel = true;
    impl->refiner->RefineUniform(uo);
  }
  for (int l = 0; l + 1 < num_levels; ++l) {
    const auto& lev = impl->refiner->GetLevel(l);
    std::vector<std::pair<ParentKind, int>> par(impl->refiner->GetLevel(l + 1).GetNumVertices(),
                                                {ParentKind::Vertex, -1});
    for (int f = 0; f < lev.GetNumFaces(); ++f) par[lev.GetFaceChildVertex(f)] = {ParentKind::Face, f};
    for (int e = 0; e < lev.GetNumEdges(); ++e) par[lev.GetEdgeChildVertex(e)] = {ParentKind::Edge, e};
    for (int v = 0; v < lev.GetNumVertices(); ++v) {
      const int c = lev.GetVertexChildVertex(v);
      if (c >= 0) par[c] = {ParentKind::Vertex, v};
    }
    impl->parents.push_back(std::move(par));
  }
  impl_ = std::move(impl);
}

CatmarkHierarchy CatmarkHierarchy::from_quads(int num_vertices, const std::vector<std::array<int, 4>>& faces,
                                              const std::vector<std::array<int, 2>>& creases, int num_levels) {
  std::vector<std::vector<int>> polys(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) polys[f].assign(faces[f].begin(), faces[f].end());
  return CatmarkHierarchy(num_vertices, polys, creases, num_levels);
}

int CatmarkHierarchy::num_levels() const { return impl_->levels; }
int CatmarkHierarchy::num_vertices(int level) const { return impl_->refiner->GetLevel(level).GetNumVertices(); }
int CatmarkHierarchy::num_faces(int level) const { return impl_->refiner->GetLevel(level).GetNumFaces(); }

std::vector<std::vector<int>> CatmarkHierarchy::faces(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<std::vector<int>> out(lev.GetNumFaces());
  for (int f = 0; f < lev.GetNumFaces(); ++f) {
    auto fv = lev.GetFaceVertices(f);
    out[f].assign(fv.begin(), fv.end());
  }
  return out;
}

std::vector<std::array<int, 4>> CatmarkHierarchy::quads(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<std::array<int, 4>> out(lev.GetNumFaces());
  for (int f = 0; f < lev.GetNumFaces(); ++f) {
    auto fv = lev.GetFaceVertices(f);
    if (fv.size() != 4)
      throw InvalidInput("multires: face " + std::to_string(f) + " of level " + std::to_string(level) +
                         " has " + std::to_string(fv.size()) + " vertices, expected a quad");
    out[f] = {fv[0], fv[1], fv[2], fv[3]};
  }
  return out;
}

std::vector<std::array<int, 2>> CatmarkHierarchy::edges(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<std::array<int, 2>> out(lev.GetNumEdges());
  for (int e = 0; e < lev.GetNumEdges(); ++e) {
    auto ev = lev.GetEdgeVertices(e);
    out[e] = {ev[0], ev[1]};
  }
  return out;
}

std::vector<std::array<int, 2>> CatmarkHierarchy::creases(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<std::array<int, 2>> out;
  for (int e = 0; e < lev.GetNumEdges(); ++e) {
    if (lev.GetEdgeSharpness(e) >= sdc::Crease::SHARPNESS_INFINITE) {
      auto ev = lev.GetEdgeVertices(e);
      out.push_back({std::min(ev[0], ev[1]), std::max(ev[0], ev[1])});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> CatmarkHierarchy::face_ancestors(int level) const {
  std::vector<OsdFaceId> ids(num_faces(0));
  for (std::size_t f = 0; f < ids.size(); ++f) ids[f].id = int(f);
  osd::PrimvarRefinerReal<double> pr(*impl_->refiner);
  for (int l = 1; l <= level; ++l) {
    std::vector<OsdFaceId> next(num_faces(l));
    OsdFaceId* dst = next.data();
    pr.InterpolateFaceUniform(l, ids.data(), dst);
    ids = std::move(next);
  }
  std::vector<int> out(ids.size());
  for (std::size_t f = 0; f < ids.size(); ++f) out[f] = ids[f].id;
  return out;
}

std::vector<std::pair<ParentKind, int>> CatmarkHierarchy::vertex_parents(int level) const {
  return impl_->parents.at(level);
}

std::vector<int> CatmarkHierarchy::vertex_children(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<int> out(lev.GetNumVertices());
  for (int v = 0; v < lev.GetNumVertices(); ++v) out[v] = lev.GetVertexChildVertex(v);
  return out;
}

std::vector<std::vector<int>> CatmarkHierarchy::face_children(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<std::vector<int>> out(lev.GetNumFaces());
  for (int f = 0; f < lev.GetNumFaces(); ++f) {
    auto c = lev.GetFaceChildFaces(f);
    out[f].assign(c.begin(), c.end());
  }
  return out;
}

std::vector<std::vector<int>> CatmarkHierarchy::face_edges(int level) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  std::vector<std::vector<int>> out(lev.GetNumFaces());
  for (int f = 0; f < lev.GetNumFaces(); ++f) {
    auto c = lev.GetFaceEdges(f);
    out[f].assign(c.begin(), c.end());
  }
  return out;
}

std::vector<Vec3> CatmarkHierarchy::subdivide(int level, const std::vector<Vec3>& points) const {
  if (level < 0 || level + 1 >= impl_->levels)
    throw InvalidInput("multires: cannot subdivide level " + std::to_string(level) + " of a " +
                       std::to_string(impl_->levels) + "-level hierarchy");
  if (int(points.size()) != num_vertices(level))
    throw InvalidInput("multires: level " + std::to_string(level) + " has " + std::to_string(num_vertices(level)) +
                       " vertices, got " + std::to_string(points.size()) + " points");
  std::vector<Vec3> out(num_vertices(level + 1));
  osd::PrimvarRefinerReal<double> pr(*impl_->refiner);
  const OsdPoint* src = reinterpret_cast<const OsdPoint*>(points.data());
  OsdPoint* dst = reinterpret_cast<OsdPoint*>(out.data());
  pr.Interpolate(level + 1, src, dst);
  return out;
}

Eigen::SparseMatrix<double> CatmarkHierarchy::refinement_matrix(int level) const {
  std::vector<int> offs, cols;
  std::vector<double> vals;
  refinement_rows(level, offs, cols, vals);
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> m(
      num_vertices(level + 1), num_vertices(level), int(cols.size()), offs.data(), cols.data(), vals.data());
  return Eigen::SparseMatrix<double>(m);
}

void CatmarkHierarchy::refinement_rows(int level, std::vector<int>& offs, std::vector<int>& cols,
                                       std::vector<double>& vals) const {
  const int n0 = num_vertices(level), n1 = num_vertices(level + 1);
  std::vector<OsdRowRecorder> src(n0), dst(n1);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(std::size_t(n1) * 16);  // face rows 4, edge rows ~10, vertex rows ~25 entries
  for (int i = 0; i < n0; ++i) src[i].row = i, src[i].src = true, src[i].out = &trip;
  for (int r = 0; r < n1; ++r) dst[r].row = r, dst[r].out = &trip;
  osd::PrimvarRefinerReal<double> pr(*impl_->refiner);
  OsdRowRecorder* d = dst.data();
  pr.Interpolate(level + 1, src.data(), d);
  // compressed rows straight from each child's recorded range (columns sorted, duplicates
  // summed in recording order): rows are independent, so sort and count them in parallel,
  // then fill at the prefix-summed offsets (the same result on any number of threads)
  std::vector<int> count(n1, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, n1, 4096), [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r < range.end(); ++r) {
      auto* b = trip.data() + dst[r].begin;
      auto* e = trip.data() + dst[r].end;
      std::stable_sort(b, e, [](const auto& x, const auto& y) { return x.col() < y.col(); });
      int n = 0;
      for (auto* t = b; t < e; ++t) n += (t == b || t->col() != (t - 1)->col());
      count[r] = n;
    }
  });
  offs.assign(n1 + 1, 0);
  for (int r = 0; r < n1; ++r) offs[r + 1] = offs[r] + count[r];
  cols.assign(offs[n1], 0);
  vals.assign(offs[n1], 0.0);
  tbb::parallel_for(tbb::blocked_range<int>(0, n1, 4096), [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r < range.end(); ++r) {
      int k = offs[r] - 1;
      for (std::size_t i = dst[r].begin; i < dst[r].end; ++i) {
        if (i == dst[r].begin || trip[i].col() != trip[i - 1].col()) cols[++k] = trip[i].col(), vals[k] = 0.0;
        vals[k] += trip[i].value();
      }
    }
  });
}

std::vector<Vec3> CatmarkHierarchy::limit(const std::vector<Vec3>& finest) const {
  const int last = impl_->levels - 1;
  if (int(finest.size()) != num_vertices(last))
    throw InvalidInput("multires: limit needs " + std::to_string(num_vertices(last)) + " finest points, got " +
                       std::to_string(finest.size()));
  std::vector<Vec3> out(finest.size());
  osd::PrimvarRefinerReal<double> pr(*impl_->refiner);
  const OsdPoint* src = reinterpret_cast<const OsdPoint*>(finest.data());
  OsdPoint* dst = reinterpret_cast<OsdPoint*>(out.data());
  pr.Limit(src, dst);
  return out;
}

Frame CatmarkHierarchy::frame(int level, int w, const std::vector<Vec3>& p) const {
  const auto& lev = impl_->refiner->GetLevel(level);
  const auto [kind, idx] = impl_->parents.at(level)[w];
  Vec3 n(0, 0, 0), t(0, 0, 0);
  if (kind == ParentKind::Face) {
    auto fv = lev.GetFaceVertices(idx);
    n = newell(p, fv);
    t = p[fv[1]] - p[fv[0]];
  } else if (kind == ParentKind::Edge) {
    for (int f : lev.GetEdgeFaces(idx)) {
      Vec3 fn = newell(p, lev.GetFaceVertices(f));
      const double l = fn.norm();
      if (l > 0) n += fn / l;
    }
    auto ev = lev.GetEdgeVertices(idx);
    t = p[ev[1]] - p[ev[0]];
  } else {
    for (int f : lev.GetVertexFaces(idx)) {
      Vec3 fn = newell(p, lev.GetFaceVertices(f));
      const double l = fn.norm();
      if (l > 0) n += fn / l;
    }
    auto ve = lev.GetVertexEdges(idx);
    if (ve.size() > 0) {
      auto ev = lev.GetEdgeVertices(ve[0]);
      const int o = ev[0] == idx ? ev[1] : ev[0];
      t = p[o] - p[idx];
    }
  }
  return make_frame(n, t);
}

std::vector<Frame> CatmarkHierarchy::frames(int level, const std::vector<Vec3>& p) const {
  const std::size_t count = impl_->parents.at(level).size();
  std::vector<Frame> out(count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096), [&](const auto& range) {
    for (std::size_t w = range.begin(); w < range.end(); ++w) out[w] = frame(level, int(w), p);
  });
  return out;
}

CatmarkHierarchy hierarchy_of(const MultiresSurface& s) {
  if (s.levels.empty()) throw InvalidInput("multires: the surface has no levels");
  return CatmarkHierarchy::from_quads(int(s.levels[0].points.size()), s.levels[0].faces, s.creases,
                                      int(s.levels.size()));
}

namespace {

std::vector<Vec3> least_squares_coarsen(const CatmarkHierarchy& h, int level, const std::vector<Vec3>& fine) {
  // R's compressed rows are R^T's compressed columns: R^T is a free view, R one conversion
  std::vector<int> offs, cols;
  std::vector<double> vals;
  h.refinement_rows(level, offs, cols, vals);
  const int n0 = h.num_vertices(level), n1 = h.num_vertices(level + 1);
  const Eigen::Map<const Eigen::SparseMatrix<double>> rt(n0, n1, int(cols.size()), offs.data(), cols.data(),
                                                         vals.data());
  const NormalOperator::Rows rt_rows = rt;
  Eigen::MatrixXd b(fine.size(), 3);
  for (std::size_t i = 0; i < fine.size(); ++i)
    for (int c = 0; c < 3; ++c) b(i, c) = fine[i][c];
  const Eigen::MatrixXd rhs = rt * b;
  // R^T R is well conditioned (Catmull-Clark basis functions overlap little): conjugate
  // gradients from the vertex children (the restriction) converge in a few dozen steps,
  // far cheaper than a sparse Cholesky with its fill-in; the sparse Cholesky stays as the
  // fallback. Either way the details store the whole residual, so the round trip is exact.
  const auto child = h.vertex_children(level);
  Eigen::MatrixXd x0(n0, 3);
  for (Eigen::Index i = 0; i < n0; ++i)
    for (int c = 0; c < 3; ++c) x0(i, c) = fine[child[i]][c];
  // the three coordinates are independent solves: run them concurrently (same result on any
  // number of threads, each column's arithmetic is sequential)
  Eigen::MatrixXd x(n0, 3);
  std::array<char, 3> col_ok{0, 0, 0};
  tbb::parallel_for(0, 3, [&](int c) {
    const NormalOperator a(rt, rt_rows);
    Eigen::ConjugateGradient<NormalOperator, Eigen::Lower | Eigen::Upper, NormalDiagonal> cg;
    cg.setTolerance(1e-6);
    cg.setMaxIterations(2000);
    cg.compute(a);
    if (cg.info() != Eigen::Success) return;
    const Eigen::VectorXd xc = cg.solveWithGuess(rhs.col(c), x0.col(c));
    col_ok[c] = cg.info() == Eigen::Success && xc.allFinite();
    x.col(c) = xc;
  });
  bool ok = col_ok[0] && col_ok[1] && col_ok[2];
  if (!ok) {
    const Eigen::SparseMatrix<double> r = rt.transpose();
    const Eigen::SparseMatrix<double> ata = rt * r;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(ata);
    if (solver.info() != Eigen::Success)
      throw SolverError("multires analysis: the normal equations of level " + std::to_string(level) +
                        " are singular (" + std::to_string(ata.rows()) + " unknowns); try analysis: restriction");
    x = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !x.allFinite())
      throw SolverError("multires analysis: least-squares solve of level " + std::to_string(level) + " failed");
  }
  std::vector<Vec3> out(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) out[i] = Vec3(x(i, 0), x(i, 1), x(i, 2));
  return out;
}

}  // namespace

MultiresSurface analyze(const CatmarkHierarchy& h, const std::vector<Vec3>& finest,
                        const std::vector<std::array<int, 4>>& level0_faces,
                        const std::vector<std::array<int, 2>>& creases, AnalysisMethod method) {
  const int nl = h.num_levels();
  if (int(finest.size()) != h.num_vertices(nl - 1))
    throw InvalidInput("multires analysis: the finest level has " + std::to_string(h.num_vertices(nl - 1)) +
                       " vertices, got " + std::to_string(finest.size()) + " points");
  std::vector<std::vector<Vec3>> p(nl);
  p[nl - 1] = finest;
  for (int l = nl - 2; l >= 0; --l) {
    if (method == AnalysisMethod::LeastSquares) {
      p[l] = least_squares_coarsen(h, l, p[l + 1]);
    } else {
      const auto child = h.vertex_children(l);
      p[l].resize(child.size());
      for (std::size_t v = 0; v < child.size(); ++v) p[l][v] = p[l + 1][child[v]];
    }
  }
  MultiresSurface s;
  s.levels.resize(nl);
  s.details.resize(nl);
  s.creases = creases;
  s.levels[0].points = p[0];
  s.levels[0].faces = level0_faces;
  // details in synthesis order, against the synthesized coarser level, so that synthesis
  // repeats exactly the same floating-point operations
  for (int l = 0; l + 1 < nl; ++l) {
    const auto& coarse = s.levels[l].points;
    const std::vector<Vec3> smooth = h.subdivide(l, coarse);
    const std::vector<Frame> fr = h.frames(l, coarse);
    auto& d = s.details[l + 1];
    auto& next = s.levels[l + 1].points;
    d.resize(smooth.size());
    next.resize(smooth.size());
    for (std::size_t w = 0; w < smooth.size(); ++w) {
      d[w] = fr[w].to_local(p[l + 1][w] - smooth[w]);
      next[w] = smooth[w] + fr[w].to_world(d[w]);
    }
    s.levels[l + 1].faces = h.quads(l + 1);
  }
  return s;
}

void synthesize(const CatmarkHierarchy& h, MultiresSurface& s, int from_level) {
  const int nl = h.num_levels();
  if (int(s.levels.size()) != nl || int(s.details.size()) != nl)
    throw InvalidInput("multires synthesis: the surface has " + std::to_string(s.levels.size()) + " levels and " +
                       std::to_string(s.details.size()) + " detail levels, the hierarchy " + std::to_string(nl));
  if (from_level < 0 || from_level >= nl)
    throw InvalidInput("multires synthesis: level " + std::to_string(from_level) + " outside [0, " +
                       std::to_string(nl) + ")");
  for (int l = from_level; l + 1 < nl; ++l) {
    const auto& coarse = s.levels[l].points;
    const std::vector<Vec3> smooth = h.subdivide(l, coarse);
    const std::vector<Frame> fr = h.frames(l, coarse);
    const auto& d = s.details[l + 1];
    if (d.size() != smooth.size())
      throw InvalidInput("multires synthesis: level " + std::to_string(l + 1) + " has " + std::to_string(d.size()) +
                         " details for " + std::to_string(smooth.size()) + " vertices");
    auto& next = s.levels[l + 1].points;
    next.resize(smooth.size());
    for (std::size_t w = 0; w < smooth.size(); ++w) next[w] = smooth[w] + fr[w].to_world(d[w]);
    if (s.levels[l + 1].faces.empty()) s.levels[l + 1].faces = h.quads(l + 1);
  }
}

}  // namespace patina
