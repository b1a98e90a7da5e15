#include "nodes/metrics/mesh_measures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "framework/errors.h"

namespace patina {
namespace {

void check_ids(const TriangleSoup& soup, const char* where) {
  const auto n = static_cast<long long>(soup.points.size());
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    for (int v : soup.triangles[t]) {
      if (v < 0 || v >= n) {
        throw InvalidInput(std::string(where) + ": triangle " + std::to_string(t) +
                           " refers to vertex " + std::to_string(v) + " but there are only " +
                           std::to_string(n) + " points; fix the mesh's face indices");
      }
    }
  }
}

double sq_length(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// Undirected edge key with the direction in the lowest bit: (min << 33) | (max << 1) | dir.
std::uint64_t edge_key(int u, int v) {
  const auto a = static_cast<std::uint64_t>(std::min(u, v));
  const auto b = static_cast<std::uint64_t>(std::max(u, v));
  return (a << 33) | (b << 1) | (u < v ? 0u : 1u);
}

}  // namespace

TriangleSoup soup_from_mesh(const OMesh& mesh) {
  TriangleSoup s;
  s.points.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) s.points.push_back(mesh.point(v));
  s.triangles.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::array<int, 3> t{-1, -1, -1};
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k < 3) t[k] = v.idx();
      ++k;
    }
    if (k != 3) {
      throw InvalidInput("metrics: face " + std::to_string(f.idx()) + " has " +
                         std::to_string(k) + " vertices, expected a triangle mesh");
    }
    s.triangles.push_back(t);
  }
  return s;
}

std::array<std::array<int, 3>, 2> split_quad(const std::array<int, 4>& q,
                                              const std::vector<Vec3>& points) {
  const auto n = static_cast<long long>(points.size());
  for (int v : q) {
    if (v < 0 || v >= n) {
      throw InvalidInput("split_quad: vertex id " + std::to_string(v) + " out of range [0, " +
                         std::to_string(n) + ")");
    }
  }
  auto diag_sq = [&](int u, int v) {
    return sq_length(points[std::min(u, v)], points[std::max(u, v)]);
  };
  // normal of the oriented triangle (a, b, c), computed from its smallest vertex id (a
  // rotation keeps the orientation; the reversed triangle gives exactly the negated normal)
  auto normal = [&](int a, int b, int c) {
    if (b < a && b < c) std::tie(a, b, c) = std::make_tuple(b, c, a);
    else if (c < a && c < b) std::tie(a, b, c) = std::make_tuple(c, a, b);
    return OpenMesh::cross(points[b] - points[a], points[c] - points[a]);
  };
  // a diagonal is valid when its two triangles face the same way (a non-convex quad has one)
  const bool ok02 = OpenMesh::dot(normal(q[0], q[1], q[2]), normal(q[0], q[2], q[3])) > 0;
  const bool ok13 = OpenMesh::dot(normal(q[0], q[1], q[3]), normal(q[1], q[2], q[3])) > 0;
  const double d02 = diag_sq(q[0], q[2]);
  const double d13 = diag_sq(q[1], q[3]);
  bool use02;
  if (ok02 != ok13) {
    use02 = ok02;
  } else if (d02 != d13) {
    use02 = d02 < d13;
  } else {
    const int smallest = std::min(std::min(q[0], q[1]), std::min(q[2], q[3]));
    use02 = (q[0] == smallest || q[2] == smallest);
  }
  if (use02) return {{{q[0], q[1], q[2]}, {q[0], q[2], q[3]}}};
  return {{{q[0], q[1], q[3]}, {q[1], q[2], q[3]}}};
}

std::vector<std::array<int, 3>> split_quads(const std::vector<std::array<int, 4>>& quads,
                                            const std::vector<Vec3>& points) {
  // interior valence-2 vertices: two quads and two distinct neighbours
  std::vector<int> nq(points.size(), 0);
  std::vector<std::array<int, 2>> nb(points.size(), {-1, -1});
  std::vector<char> many(points.size(), 0);
  for (const auto& q : quads)
    for (int j = 0; j < 4; ++j) {
      const int v = q[j];
      if (v < 0 || v >= int(points.size())) continue;  // split_quad reports it
      ++nq[v];
      for (int u : {q[(j + 1) % 4], q[(j + 3) % 4]}) {
        auto& b = nb[v];
        if (b[0] == u || b[1] == u) continue;
        if (b[0] < 0) b[0] = u;
        else if (b[1] < 0) b[1] = u;
        else many[v] = 1;
      }
    }
  auto v2 = [&](int v) { return v >= 0 && v < int(points.size()) && nq[v] == 2 && !many[v] && nb[v][1] >= 0; };
  std::vector<std::array<int, 3>> t(2 * quads.size());
  for (std::size_t i = 0; i < quads.size(); ++i) {
    const auto& q = quads[i];
    const bool through02 = v2(q[0]) || v2(q[2]), through13 = v2(q[1]) || v2(q[3]);
    std::array<std::array<int, 3>, 2> tt;
    if (through02 && !through13) {
      tt = {{{q[0], q[1], q[2]}, {q[0], q[2], q[3]}}};
    } else if (through13 && !through02) {
      tt = {{{q[0], q[1], q[3]}, {q[1], q[2], q[3]}}};
    } else {
      tt = split_quad(q, points);
    }
    t[2 * i] = tt[0];
    t[2 * i + 1] = tt[1];
  }
  return t;
}

TriangleSoup soup_from_quads(const std::vector<Vec3>& points,
                             const std::vector<std::array<int, 4>>& quads) {
  TriangleSoup s;
  s.points = points;
  s.triangles = split_quads(quads, points);
  return s;
}

double BBox::diagonal() const {
  if (empty) return 0;
  return std::sqrt(sq_length(min, max));
}

BBox referenced_bbox(const TriangleSoup& soup) {
  check_ids(soup, "bbox");
  BBox b;
  for (const auto& t : soup.triangles) {
    for (int v : t) {
      const Vec3& p = soup.points[v];
      if (b.empty) {
        b.min = b.max = p;
        b.empty = false;
      }
      for (int k = 0; k < 3; ++k) {
        b.min[k] = std::min(b.min[k], p[k]);
        b.max[k] = std::max(b.max[k], p[k]);
      }
    }
  }
  return b;
}

double metro_diagonal(const TriangleSoup& a, const TriangleSoup& b) {
  BBox ba = referenced_bbox(a), bb = referenced_bbox(b);
  if (ba.empty) ba = bb;
  if (bb.empty) bb = ba;
  if (ba.empty) return 0;
  BBox u = ba;
  for (int k = 0; k < 3; ++k) {
    u.min[k] = std::min(ba.min[k], bb.min[k]);
    u.max[k] = std::max(ba.max[k], bb.max[k]);
  }
  const double grow = 0.02 * u.diagonal();
  for (int k = 0; k < 3; ++k) {
    u.min[k] -= grow;
    u.max[k] += grow;
  }
  return u.diagonal();
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * OpenMesh::cross(b - a, c - a).norm();
}

double total_area(const TriangleSoup& soup) {
  check_ids(soup, "area");
  double sum = 0;  // sequential: fixed order
  for (const auto& t : soup.triangles)
    sum += triangle_area(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]]);
  return sum;
}

ClosedCheck check_closed(const TriangleSoup& soup) {
  check_ids(soup, "closedness check");
  ClosedCheck c;
  std::vector<std::uint64_t> keys;
  keys.reserve(soup.triangles.size() * 3);
  for (const auto& t : soup.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++c.degenerate_triangles;
      continue;
    }
    for (int k = 0; k < 3; ++k) keys.push_back(edge_key(t[k], t[(k + 1) % 3]));
  }
  tbb::parallel_sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    std::size_t forward = 0;
    while (j < keys.size() && (keys[j] >> 1) == (keys[i] >> 1)) {
      forward += (keys[j] & 1u) == 0 ? 1 : 0;
      ++j;
    }
    const std::size_t uses = j - i;
    if (uses == 1) ++c.boundary_edges;
    else if (uses > 2) ++c.nonmanifold_edges;
    else if (forward != 1) ++c.misoriented_edges;
    i = j;
  }
  std::vector<std::string> why;
  if (soup.triangles.empty()) why.push_back("no faces");
  if (c.boundary_edges) why.push_back(std::to_string(c.boundary_edges) + " boundary edges");
  if (c.nonmanifold_edges)
    why.push_back(std::to_string(c.nonmanifold_edges) + " non-manifold edges");
  if (c.misoriented_edges)
    why.push_back(std::to_string(c.misoriented_edges) + " inconsistently oriented edges");
  if (c.degenerate_triangles)
    why.push_back(std::to_string(c.degenerate_triangles) + " faces with a repeated vertex");
  c.closed = why.empty();
  if (!c.closed) {
    c.reason = "not closed:";
    for (std::size_t i = 0; i < why.size(); ++i) c.reason += (i ? ", " : " ") + why[i];
  }
  return c;
}

double signed_volume(const TriangleSoup& soup) {
  check_ids(soup, "signed volume");
  if (soup.triangles.empty()) return 0;
  // Relative to the bbox center: the same value for a closed surface, less cancellation.
  const BBox b = referenced_bbox(soup);
  const Vec3 c = (b.min + b.max) * 0.5;
  constexpr std::size_t kChunk = 8192;
  const std::size_t n = soup.triangles.size();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> part(chunks, 0.0);
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t ci) {
    double s = 0;
    const std::size_t end = std::min(n, (ci + 1) * kChunk);
    for (std::size_t i = ci * kChunk; i < end; ++i) {
      const auto& t = soup.triangles[i];
      const Vec3 p0 = soup.points[t[0]] - c, p1 = soup.points[t[1]] - c,
                 p2 = soup.points[t[2]] - c;
      s += OpenMesh::dot(p0, OpenMesh::cross(p1, p2));
    }
    part[ci] = s;
  });
  double sum = 0;
  for (double s : part) sum += s;
  return sum / 6.0;
}

VolumeResult closed_volume(const TriangleSoup& soup) {
  VolumeResult r;
  r.check = check_closed(soup);
  if (r.check.closed) r.volume = signed_volume(soup);
  return r;
}

nlohmann::json Histogram::to_json() const {
  return nlohmann::json{{"bins", bins}, {"counts", counts}};
}

const std::vector<double>& shape_bin_edges() {
  static const std::vector<double> edges{1.0, 1.1, 1.25, 1.5, 2.0, 3.0};
  return edges;
}

namespace {
std::string num_label(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
}  // namespace

Histogram shape_number_histogram(const std::vector<double>& shape_numbers) {
  const auto& e = shape_bin_edges();
  Histogram h;
  for (std::size_t i = 0; i + 1 < e.size(); ++i)
    h.bins.push_back("[" + num_label(e[i]) + "," + num_label(e[i + 1]) + ")");
  h.bins.push_back("[" + num_label(e.back()) + ",inf]");
  h.counts.assign(h.bins.size(), 0);
  for (double s : shape_numbers) {
    std::size_t bin = e.size() - 1;
    if (std::isfinite(s)) {
      // first edge greater than s, minus one; values below e[0] land in bin 0
      auto it = std::upper_bound(e.begin(), e.end(), s);
      bin = it == e.begin() ? 0 : static_cast<std::size_t>(it - e.begin()) - 1;
    }
    ++h.counts[bin];
  }
  return h;
}

nlohmann::json shape_number_stats(const std::vector<double>& shape_numbers) {
  nlohmann::json j;
  std::vector<double> v;
  v.reserve(shape_numbers.size());
  std::size_t nonfinite = 0;
  double sum = 0;
  for (double s : shape_numbers) {
    if (std::isfinite(s)) {
      sum += s;
      v.push_back(s);
    } else {
      ++nonfinite;
      v.push_back(std::numeric_limits<double>::infinity());
    }
  }
  j["faces"] = shape_numbers.size();
  j["degenerate"] = nonfinite;
  if (v.empty()) {
    j["mean"] = j["median"] = j["p90"] = j["max"] = nullptr;
    return j;
  }
  std::sort(v.begin(), v.end());
  auto finite_or_null = [](double x) -> nlohmann::json {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
  };
  const std::size_t finite = v.size() - nonfinite;
  j["mean"] = finite ? nlohmann::json(sum / double(finite)) : nlohmann::json(nullptr);
  const std::size_t n = v.size();
  j["median"] = finite_or_null(n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
  j["p90"] = finite_or_null(v[static_cast<std::size_t>(std::floor(0.9 * double(n - 1)))]);
  j["max"] = finite_or_null(v.back());
  return j;
}

void polygon_valences(std::size_t num_vertices, const std::vector<std::array<int, 4>>& quads,
                      std::vector<int>& valence, std::vector<char>& on_boundary) {
  valence.assign(num_vertices, 0);
  on_boundary.assign(num_vertices, 0);
  std::vector<std::uint64_t> keys;
  keys.reserve(quads.size() * 4);
  const auto n = static_cast<long long>(num_vertices);
  for (std::size_t f = 0; f < quads.size(); ++f) {
    const auto& q = quads[f];
    for (int k = 0; k < 4; ++k) {
      const int u = q[k], v = q[(k + 1) % 4];
      if (u < 0 || u >= n) {
        throw InvalidInput("valence histogram: quad " + std::to_string(f) + " refers to vertex " +
                           std::to_string(u) + " but there are only " + std::to_string(n) +
                           " vertices");
      }
      if (u != v) keys.push_back(edge_key(u, v) >> 1);
    }
  }
  tbb::parallel_sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    const int a = static_cast<int>(keys[i] >> 32);
    const int b = static_cast<int>(keys[i] & 0xffffffffu);
    ++valence[a];
    ++valence[b];
    if (j - i == 1) on_boundary[a] = on_boundary[b] = 1;
    i = j;
  }
}

ValenceHistogram valence_histogram(std::size_t num_vertices,
                                   const std::vector<std::array<int, 4>>& quads) {
  std::vector<int> val;
  std::vector<char> bnd;
  polygon_valences(num_vertices, quads, val, bnd);
  ValenceHistogram h;
  if (val.empty()) return h;
  const int lo = *std::min_element(val.begin(), val.end());
  const int hi = *std::max_element(val.begin(), val.end());
  for (int v = lo; v <= hi; ++v) h.valences.push_back(v);
  h.counts.assign(h.valences.size(), 0);
  h.interior.assign(h.valences.size(), 0);
  h.boundary.assign(h.valences.size(), 0);
  for (std::size_t i = 0; i < val.size(); ++i) {
    const std::size_t b = static_cast<std::size_t>(val[i] - lo);
    ++h.counts[b];
    ++(bnd[i] ? h.boundary[b] : h.interior[b]);
  }
  return h;
}

nlohmann::json ValenceHistogram::to_json() const {
  std::vector<std::string> labels;
  for (int v : valences) labels.push_back(std::to_string(v));
  return nlohmann::json{
      {"bins", labels}, {"counts", counts}, {"interior", interior}, {"boundary", boundary}};
}

}  // namespace patina
