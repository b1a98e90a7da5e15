#include "nodes/metrics/hausdorff.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <string>

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include "framework/allocator.h"
#include "framework/errors.h"

namespace patina {

// ---------------------------------------------------------------------------------------
// exact point-triangle distance

namespace {

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = OpenMesh::dot(ab, ab);
  if (len2 <= 0) return a;
  double t = OpenMesh::dot(p - a, ab) / len2;
  t = std::clamp(t, 0.0, 1.0);
  return a + ab * t;
}

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5 (Voronoi regions of the triangle).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    if (den > 0) return a + ab * (d1 / den);
  }
  const Vec3 cp = p - c;
  const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    if (den > 0) return a + ac * (d2 / den);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    if (den > 0) return b + (c - b) * ((d4 - d3) / den);
  }
  const double sum = va + vb + vc;
  if (!(sum > 0) || !std::isfinite(sum)) {
    // degenerate (zero-area) triangle: the closest of its three edges
    const Vec3 q0 = closest_on_segment(p, a, b), q1 = closest_on_segment(p, b, c),
               q2 = closest_on_segment(p, c, a);
    const double e0 = (p - q0).sqrnorm(), e1 = (p - q1).sqrnorm(), e2 = (p - q2).sqrnorm();
    if (e0 <= e1 && e0 <= e2) return q0;
    return e1 <= e2 ? q1 : q2;
  }
  const double denom = 1.0 / sum;
  const double v = vb * denom, w = vc * denom;
  return a + ab * v + ac * w;
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - closest_point_on_triangle(p, a, b, c)).norm();
}

// ---------------------------------------------------------------------------------------
// sampling

namespace {

constexpr std::size_t kSampleChunk = 65536;

double uniform01(std::mt19937_64& g) {
  // 53 random bits; std::uniform_real_distribution is implementation-defined
  return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

void check_soup(const TriangleSoup& s, const char* what) {
  if (s.triangles.empty()) {
    throw InvalidInput(std::string("hausdorff: the ") + what +
                       " has no faces; connect a non-empty mesh");
  }
  const auto n = static_cast<long long>(s.points.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    for (int v : s.triangles[t]) {
      if (v < 0 || v >= n) {
        throw InvalidInput(std::string("hausdorff: ") + what + " triangle " + std::to_string(t) +
                           " refers to vertex " + std::to_string(v) + " but there are only " +
                           std::to_string(n) + " points");
      }
    }
    for (int v : s.triangles[t]) {
      const Vec3& p = s.points[v];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        throw InvalidInput(std::string("hausdorff: ") + what + " vertex " + std::to_string(v) +
                           " has a non-finite coordinate; repair the mesh");
      }
    }
  }
}

}  // namespace

SampleSet metro_samples(const TriangleSoup& soup, std::size_t samples, std::uint64_t seed,
                        std::uint64_t stream, bool with_sources) {
  check_soup(soup, "mesh");
  SampleSet s;
  // 1. vertices
  std::vector<char> used(soup.points.size(), 0);
  for (const auto& t : soup.triangles)
    for (int v : t) used[v] = 1;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) s.vertex_ids.push_back(static_cast<int>(v));
  s.vertex_samples = s.vertex_ids.size();
  // edges and faces get what the vertices leave of the budget, but at least half of it: a
  // surface denser than the budget (whose vertices lie on the other one, as resample's finest
  // level does) would otherwise be measured at its vertices only
  const std::size_t remaining = std::max(samples > s.vertex_samples ? samples - s.vertex_samples : 0,
                                         samples / 2);

  // 2. edges (unique, undirected, in key order)
  std::vector<std::uint64_t> keys;
  keys.reserve(soup.triangles.size() * 3);
  for (const auto& t : soup.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int u = t[k], v = t[(k + 1) % 3];
      if (u == v) continue;
      keys.push_back((std::uint64_t(std::min(u, v)) << 32) | std::uint64_t(std::max(u, v)));
    }
  }
  tbb::parallel_sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<double> edge_end(keys.size());
  double total_length = 0;
  for (std::size_t e = 0; e < keys.size(); ++e) {
    const Vec3& p = soup.points[keys[e] >> 32];
    const Vec3& q = soup.points[keys[e] & 0xffffffffu];
    total_length += (q - p).norm();
    edge_end[e] = total_length;
  }
  // face areas, prefix sums in face order
  std::vector<double> area_end(soup.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& f = soup.triangles[t];
    total += triangle_area(soup.points[f[0]], soup.points[f[1]], soup.points[f[2]]);
    area_end[t] = total;
  }

  std::size_t n_edge = 0, n_face = 0;
  if (remaining > 0) {
    if (total > 0) {
      const double lambda = std::sqrt(double(remaining) / total);  // Metro: sqrt(rho)
      const double want = std::floor(total_length * lambda);
      n_edge = std::min<std::size_t>(remaining / 2, static_cast<std::size_t>(want));
      n_face = remaining - n_edge;
    } else if (total_length > 0) {
      n_edge = remaining;  // all faces degenerate: only edges carry surface
    }
  }
  s.edge_samples = n_edge;
  s.face_samples = n_face;
  s.points.resize(s.vertex_samples + n_edge + n_face);
  for (std::size_t i = 0; i < s.vertex_samples; ++i) s.points[i] = soup.points[s.vertex_ids[i]];
  if (with_sources) {
    s.sources.assign(s.points.size(), {-1, -1, -1});
    for (std::size_t i = 0; i < s.vertex_samples; ++i) s.sources[i][0] = s.vertex_ids[i];
  }

  if (n_edge > 0) {
    const double step = total_length / double(n_edge);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_edge, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t j = r.begin(); j < r.end(); ++j) {
        const double t = (double(j) + 0.5) * step;
        std::size_t e = static_cast<std::size_t>(
            std::upper_bound(edge_end.begin(), edge_end.end(), t) - edge_end.begin());
        if (e >= keys.size()) e = keys.size() - 1;
        const double start = e ? edge_end[e - 1] : 0.0;
        const double len = edge_end[e] - start;
        const double u = len > 0 ? std::clamp((t - start) / len, 0.0, 1.0) : 0.5;
        const Vec3& p = soup.points[keys[e] >> 32];
        const Vec3& q = soup.points[keys[e] & 0xffffffffu];
        s.points[s.vertex_samples + j] = p + (q - p) * u;
        if (with_sources)
          s.sources[s.vertex_samples + j] = {int(keys[e] >> 32), int(keys[e] & 0xffffffffu), -1};
      }
    });
  }

  if (n_face > 0) {
    const std::size_t base = s.vertex_samples + n_edge;
    const std::size_t chunks = (n_face + kSampleChunk - 1) / kSampleChunk;
    const double cell = total / double(n_face);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
      std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(stream),
                        std::uint32_t(c), std::uint32_t(c >> 32)};
      std::mt19937_64 gen(seq);
      const std::size_t end = std::min(n_face, (c + 1) * kSampleChunk);
      for (std::size_t j = c * kSampleChunk; j < end; ++j) {
        const double u = uniform01(gen), r1 = uniform01(gen), r2 = uniform01(gen);
        const double a = (double(j) + u) * cell;
        std::size_t t = static_cast<std::size_t>(
            std::upper_bound(area_end.begin(), area_end.end(), a) - area_end.begin());
        if (t >= area_end.size()) t = area_end.size() - 1;
        // skip to a face with area (upper_bound already does unless at the end)
        while (t > 0 && area_end[t] == (t ? area_end[t - 1] : 0.0)) --t;
        const auto& f = soup.triangles[t];
        const double sq = std::sqrt(r1);
        s.points[base + j] = soup.points[f[0]] * (1 - sq) + soup.points[f[1]] * (sq * (1 - r2)) +
                             soup.points[f[2]] * (sq * r2);
        if (with_sources) s.sources[base + j] = f;
      }
    });
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// Embree closest-point index

namespace {

RTCDevice shared_device() {
  // One device for the process. No "threads=" config: with TBB, Embree would install a
  // process-wide global_control. Builds and queries run in the caller's task arena.
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice("verbose=0");
    if (!d) {
      // Embree allocates its device's memory pools up front: under a small `ulimit -v` this is
      // where memory runs out first, and it should say so like any allocation.
      if (rtcGetDeviceError(nullptr) == RTC_ERROR_OUT_OF_MEMORY) throw OutOfMemory("Embree's device");
      throw SolverError("hausdorff: could not create an Embree device (error " +
                        std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    }
    return d;
  }();
  return device;
}

float round_down(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float round_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

struct Query {
  Vec3 p;
  double best = std::numeric_limits<double>::infinity();
  int best_triangle = -1;
  double slack = 0;  // absolute margin on the float radius
  const TriangleSoup* soup = nullptr;
};

bool query_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<Query*>(args->userPtr);
  const int t = static_cast<int>(args->primID);
  const auto& f = q->soup->triangles[t];
  const auto& P = q->soup->points;
  const double d = point_triangle_distance(q->p, P[f[0]], P[f[1]], P[f[2]]);
  if (d < q->best || (d == q->best && t < q->best_triangle)) {
    q->best = d;
    q->best_triangle = t;
    const float r = round_up(d + q->slack);
    if (r < args->query->radius) {
      args->query->radius = r;
      return true;
    }
  }
  return false;
}

void bounds_callback(const RTCBoundsFunctionArguments* args) {
  const auto* soup = static_cast<const TriangleSoup*>(args->geometryUserPtr);
  const auto& f = soup->triangles[args->primID];
  Vec3 lo = soup->points[f[0]], hi = lo;
  for (int k = 1; k < 3; ++k) {
    const Vec3& p = soup->points[f[k]];
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  }
  RTCBounds* b = args->bounds_o;
  b->lower_x = round_down(lo[0]);
  b->lower_y = round_down(lo[1]);
  b->lower_z = round_down(lo[2]);
  b->upper_x = round_up(hi[0]);
  b->upper_y = round_up(hi[1]);
  b->upper_z = round_up(hi[2]);
}

}  // namespace

struct ClosestPointIndex::Impl {
  const TriangleSoup* soup = nullptr;
  RTCScene scene = nullptr;
  double scale = 0;  // max |coordinate| of the soup
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

ClosestPointIndex::ClosestPointIndex(const TriangleSoup& soup) : impl_(std::make_unique<Impl>()) {
  check_soup(soup, "mesh");
  impl_->soup = &soup;
  for (const auto& t : soup.triangles)
    for (int v : t)
      for (int c = 0; c < 3; ++c) impl_->scale = std::max(impl_->scale, std::abs(soup.points[v][c]));
  RTCDevice device = shared_device();
  impl_->scene = rtcNewScene(device);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(soup.triangles.size()));
  rtcSetGeometryUserData(geom, const_cast<TriangleSoup*>(&soup));
  rtcSetGeometryBoundsFunction(geom, bounds_callback, nullptr);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  const RTCError err = rtcGetDeviceError(device);
  if (err != RTC_ERROR_NONE) {
    throw SolverError("hausdorff: Embree failed to build the closest-point BVH (error " +
                      std::to_string(int(err)) + ") over " +
                      std::to_string(soup.triangles.size()) + " triangles");
  }
}

ClosestPointIndex::~ClosestPointIndex() = default;

double ClosestPointIndex::distance(const Vec3& p, int* triangle) const {
  return distance_hinted(p, -1, triangle);
}

double ClosestPointIndex::distance_hinted(const Vec3& p, int hint, int* triangle) const {
  Query q;
  q.p = p;
  q.soup = impl_->soup;
  // The float query centre is off by up to half an ulp per coordinate, and Embree's
  // sphere-box tests run in float: a margin of ~16 ulps keeps the culling conservative.
  const double mag = std::max({impl_->scale, std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
  q.slack = mag * 1e-6;
  RTCPointQuery pq;
  pq.x = static_cast<float>(p[0]);
  pq.y = static_cast<float>(p[1]);
  pq.z = static_cast<float>(p[2]);
  pq.time = 0.f;
  pq.radius = std::numeric_limits<float>::infinity();
  const auto& P = impl_->soup->points;
  const auto& T = impl_->soup->triangles;
  if (hint >= 0 && static_cast<std::size_t>(hint) < T.size()) {
    // An upper bound from a nearby sample's closest triangle shrinks the search at once;
    // the minimum found is the same (exact and order-independent).
    const auto& f = T[hint];
    q.best = point_triangle_distance(p, P[f[0]], P[f[1]], P[f[2]]);
    q.best_triangle = hint;
    pq.radius = round_up(q.best + q.slack);
  }
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &pq, &ctx, query_callback, &q);
  if (q.best_triangle < 0) {
    // cannot happen for a non-empty soup; keep the result exact regardless
    for (std::size_t t = 0; t < T.size(); ++t) {
      const auto& f = T[t];
      const double d = point_triangle_distance(p, P[f[0]], P[f[1]], P[f[2]]);
      if (d < q.best) {
        q.best = d;
        q.best_triangle = static_cast<int>(t);
      }
    }
  }
  if (triangle) *triangle = q.best_triangle;
  return q.best;
}

std::vector<double> ClosestPointIndex::distances(const std::vector<Vec3>& points,
                                                 std::vector<int>* triangles) const {
  std::vector<double> d(points.size());
  if (triangles) triangles->assign(points.size(), -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
    int hint = -1;  // consecutive samples are close: reuse the last closest triangle
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      d[i] = distance_hinted(points[i], hint, &hint);
      if (triangles) (*triangles)[i] = hint;
    }
  });
  return d;
}

// ---------------------------------------------------------------------------------------
// Hausdorff

namespace {

DistanceStats stats_of(const SampleSet& s, const std::vector<double>& d) {
  DistanceStats st;
  st.samples = s.points.size();
  st.vertex_samples = s.vertex_samples;
  st.edge_samples = s.edge_samples;
  st.face_samples = s.face_samples;
  std::size_t arg = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i] > st.max) {
      st.max = d[i];
      arg = i;
    }
  }
  if (!d.empty()) st.max_at = s.points[arg];
  const std::size_t first = s.face_samples ? s.vertex_samples + s.edge_samples : 0;
  double sum = 0, sum2 = 0;  // in sample order
  for (std::size_t i = first; i < d.size(); ++i) {
    sum += d[i];
    sum2 += d[i] * d[i];
  }
  const double n = double(d.size() - first);
  if (n > 0) {
    st.mean = sum / n;
    st.rms = std::sqrt(sum2 / n);
  }
  return st;
}

std::size_t mean_count(const DistanceStats& s) {
  return s.face_samples ? s.face_samples : s.samples;
}

}  // namespace

HausdorffResult hausdorff(const TriangleSoup& a, const TriangleSoup& b, const HausdorffParams& p) {
  check_soup(a, "input");
  check_soup(b, "output");
  if (p.samples < 1) {
    throw InvalidInput("hausdorff: samples must be >= 1, got " + std::to_string(p.samples));
  }
  if (p.threads < 0) {
    throw InvalidInput("hausdorff: threads must be >= 0, got " + std::to_string(p.threads));
  }
  HausdorffResult r;
  const int threads = p.threads > 0 ? p.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    const ClosestPointIndex index_a(a), index_b(b);
    const auto n = static_cast<std::size_t>(p.samples);
    // The error field on B splats every sample's distance onto the points of B it touches
    // (max is order-independent: the field does not depend on the thread count).
    r.b_vertex_error.assign(b.points.size(), 0.0);
    auto splat = [&](int v, double d) {
      if (v >= 0 && d > r.b_vertex_error[v]) r.b_vertex_error[v] = d;
    };
    CertifiedInput cf, cb;  // the sampled vertex distances start the certified bounds
    auto seed_input = [&](CertifiedInput& c, const TriangleSoup& s, const ClosestPointIndex& other,
                          const TriangleSoup& other_soup, const SampleSet& ss,
                          const std::vector<double>& d, const std::vector<int>& closest,
                          const DistanceStats& st) {
      c.soup = &s;
      c.other = &other;
      c.other_soup = &other_soup;
      c.vertex_distance.assign(s.points.size(), 0.0);
      c.vertex_closest.assign(s.points.size(), -1);
      for (std::size_t i = 0; i < ss.vertex_samples; ++i) {
        c.vertex_distance[ss.vertex_ids[i]] = d[i];
        c.vertex_closest[ss.vertex_ids[i]] = closest[i];
      }
      std::size_t arg = 0;
      for (std::size_t i = 0; i < d.size(); ++i)
        if (d[i] > d[arg]) arg = i;
      c.seed_lower = st.max;
      c.seed_at = st.max_at;
      c.seed_closest = d.empty() ? -1 : closest[arg];
    };
    {
      const SampleSet sa = metro_samples(a, n, p.seed, 0);
      std::vector<int> closest;
      const std::vector<double> da = index_b.distances(sa.points, &closest);
      r.forward = stats_of(sa, da);
      for (std::size_t i = 0; i < da.size(); ++i)
        if (closest[i] >= 0)
          for (int v : b.triangles[closest[i]]) splat(v, da[i]);
      if (p.certified) seed_input(cf, a, index_b, b, sa, da, closest, r.forward);
    }
    {
      const SampleSet sb = metro_samples(b, n, p.seed, 1, /*with_sources=*/true);
      std::vector<int> closest;
      const std::vector<double> db = index_a.distances(sb.points, &closest);
      r.backward = stats_of(sb, db);
      for (std::size_t i = 0; i < db.size(); ++i)
        for (int v : sb.sources[i]) splat(v, db[i]);
      if (p.certified) seed_input(cb, b, index_a, a, sb, db, closest, r.backward);
    }
    if (p.certified) {
      certified_hausdorff(cf, cb, referenced_bbox(a).diagonal(), p, r.forward_bound, r.backward_bound);
      r.certified = true;
      r.max_lower = std::max(r.forward_bound.lower, r.backward_bound.lower);
      r.max_upper = std::max(r.forward_bound.upper, r.backward_bound.upper);
    }
  });
  r.max = std::max(r.forward.max, r.backward.max);
  const double nf = double(mean_count(r.forward)), nb = double(mean_count(r.backward));
  r.mean = (nf * r.forward.mean + nb * r.backward.mean) / (nf + nb);
  r.rms = std::sqrt((nf * r.forward.rms * r.forward.rms + nb * r.backward.rms * r.backward.rms) /
                    (nf + nb));
  r.diag_a = referenced_bbox(a).diagonal();
  r.diag_metro = metro_diagonal(a, b);
  return r;
}

}  // namespace patina
