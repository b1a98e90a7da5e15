#include "nodes/metrics/metrics.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "framework/errors.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/metrics/mesh_measures.h"
#include "nodes/metrics/shape_number.h"

namespace patina {

using nlohmann::json;

// ---------------------------------------------------------------------------------------
// ErrorField: serialization and export

void write_error_field(const ErrorField& f, BinaryWriter& w) {
  w.u64(f.points.size());
  for (const auto& p : f.points) {
    w.f64(p[0]);
    w.f64(p[1]);
    w.f64(p[2]);
  }
  w.vec(f.triangles);
  w.vec(f.error);
  w.f64(f.normalizer);
}

std::shared_ptr<const ErrorField> read_error_field(BinaryReader& r) {
  auto f = std::make_shared<ErrorField>();
  const std::uint64_t n = r.u64();
  f->points.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(n, 1u << 20)));
  for (std::uint64_t i = 0; i < n; ++i) {
    const double x = r.f64(), y = r.f64(), z = r.f64();
    f->points.emplace_back(x, y, z);
  }
  f->triangles = r.vec<std::array<int, 3>>();
  f->error = r.vec<double>();
  f->normalizer = r.f64();
  if (f->error.size() != f->points.size()) {
    throw IoError("ErrorField: " + std::to_string(f->error.size()) + " error values for " +
                  std::to_string(f->points.size()) + " points (corrupt cache entry)");
  }
  return f;
}

ValueType error_field_type() {
  ValueType t;
  t.name = ErrorField::kTypeName;
  t.version = 1;
  t.doc = "triangulated output surface with each vertex's two-sided error (heat map)";
  t.write = [](const Value& v, BinaryWriter& w) { write_error_field(value_as<ErrorField>(v), w); };
  t.read = [](BinaryReader& r) -> ValuePtr { return read_error_field(r); };
  return t;
}

void write_error_field_ply(const ErrorField& f, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path.string() + ": cannot open for writing; check the folder exists");
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment patina ErrorField: error = largest Hausdorff sample distance (either direction) around each vertex\n"
      << "comment normalizer (input bbox diagonal) " << f.normalizer << "\n"
      << "element vertex " << f.points.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\nproperty double error\n"
      << "element face " << f.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const double v[4] = {f.points[i][0], f.points[i][1], f.points[i][2],
                         i < f.error.size() ? f.error[i] : 0.0};
    out.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  for (const auto& t : f.triangles) {
    const unsigned char n = 3;
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(t.data()), sizeof(int) * 3);
  }
  if (!out) throw IoError(path.string() + ": write failed (disk full?)");
}

// ---------------------------------------------------------------------------------------
// the measures

namespace {

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json vec_json(const Vec3& p) { return json::array({p[0], p[1], p[2]}); }

// name_abs, name_pct_diag, name_pct_metro of a distance x into j
void put_distance(json& j, const std::string& name, double x, double diag, double metro) {
  auto pct = [](double v, double d) { return d > 0 ? num_or_null(100.0 * v / d) : json(nullptr); };
  j[name + "_abs"] = num_or_null(x);
  j[name + "_pct_diag"] = pct(x, diag);
  j[name + "_pct_metro"] = pct(x, metro);
}

void put_null_distance(json& j, const std::string& name) {
  j[name + "_abs"] = nullptr;
  j[name + "_pct_diag"] = nullptr;
  j[name + "_pct_metro"] = nullptr;
}

json sampled_json(double max, double mean, double rms, double diag, double metro) {
  json j;
  put_distance(j, "max_sampled", max, diag, metro);
  put_distance(j, "mean", mean, diag, metro);
  put_distance(j, "rms", rms, diag, metro);
  return j;
}

json direction_json(const DistanceStats& s, const DirectedBound* b, double diag, double metro) {
  json j = sampled_json(s.max, s.mean, s.rms, diag, metro);
  j["samples"] = s.samples;
  j["vertex_samples"] = s.vertex_samples;
  j["edge_samples"] = s.edge_samples;
  j["face_samples"] = s.face_samples;
  j["max_sampled_at"] = vec_json(s.max_at);
  if (b) {
    put_distance(j, "max_lower", b->lower, diag, metro);
    put_distance(j, "max_upper", b->upper, diag, metro);
    j["max_lower_at"] = vec_json(b->lower_at);
    j["max_lower_triangle"] = b->lower_triangle;
    j["max_lower_closest"] = b->lower_closest;
    j["max_upper_triangle"] = b->upper_triangle >= 0 ? json(b->upper_triangle) : json(nullptr);
    j["certified"] = json{{"converged", b->converged}, {"triangles", b->triangles},
                          {"splits", b->splits},       {"cuts", b->cuts},
                          {"queries", b->queries},     {"rounds", b->rounds}};
  } else {
    put_null_distance(j, "max_lower");
    put_null_distance(j, "max_upper");
  }
  return j;
}

json volume_json(const VolumeResult& v) {
  json j;
  j["volume"] = v.volume ? json(*v.volume) : json(nullptr);
  j["closed"] = v.check.closed;
  j["reason"] = v.check.closed ? json(nullptr) : json(v.check.reason);
  return j;
}

void check_quads(const std::vector<Vec3>& points, const std::vector<std::array<int, 4>>& faces,
                 const char* what) {
  const auto n = static_cast<long long>(points.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int v : faces[f])
      if (v < 0 || v >= n)
        throw InvalidInput(std::string("metrics: ") + what + " quad " + std::to_string(f) +
                           " refers to vertex " + std::to_string(v) + " but there are only " +
                           std::to_string(n) + " points; the producing node is broken");
}

// the Hausdorff distances between the input and the output surface, and the per-vertex error
// field of the output
void hausdorff_metrics(const TriangleSoup& in, const TriangleSoup& out, const MetricsParams& p, json& m,
                       MetricsResult& res) {
  HausdorffParams hp;
  hp.samples = p.samples;
  hp.seed = static_cast<std::uint64_t>(p.seed);
  hp.threads = p.threads;
  hp.certified = p.certified;
  hp.tolerance = p.tolerance;
  hp.per_direction = p.per_direction;
  const HausdorffResult h = hausdorff(in, out, hp);
  json hj = sampled_json(h.max, h.mean, h.rms, h.diag_a, h.diag_metro);
  if (h.certified) {
    put_distance(hj, "max_lower", h.max_lower, h.diag_a, h.diag_metro);
    put_distance(hj, "max_upper", h.max_upper, h.diag_a, h.diag_metro);
    // where the two-sided maximum sits: the direction whose lower bound is the largest
    const bool fwd = h.forward_bound.lower >= h.backward_bound.lower;
    const DirectedBound& b = fwd ? h.forward_bound : h.backward_bound;
    const bool up_fwd = h.forward_bound.upper >= h.backward_bound.upper;
    const DirectedBound& u = up_fwd ? h.forward_bound : h.backward_bound;
    hj["max_at"] = json{{"direction", fwd ? "forward" : "backward"},
                        {"point", vec_json(b.lower_at)},
                        {"triangle", b.lower_triangle},
                        {"surface", fwd ? "input" : "output"},
                        {"closest_triangle", b.lower_closest}};
    hj["max_upper_at"] = json{{"direction", up_fwd ? "forward" : "backward"},
                              {"triangle", u.upper_triangle >= 0 ? json(u.upper_triangle) : json(b.lower_triangle)},
                              {"surface", up_fwd ? "input" : "output"}};
    hj["certified"] = json{{"tolerance", p.tolerance},
                           {"per_direction", p.per_direction},
                           {"tolerance_diag", hp.tolerance_diag},
                           {"max_depth", hp.max_depth},
                           {"converged", h.forward_bound.converged && h.backward_bound.converged}};
  } else {
    put_null_distance(hj, "max_lower");
    put_null_distance(hj, "max_upper");
    hj["max_at"] = nullptr;
    hj["max_upper_at"] = nullptr;
    hj["certified"] = nullptr;
  }
  hj["diag"] = h.diag_a;
  hj["metro_diag"] = h.diag_metro;
  hj["samples"] = p.samples;
  hj["seed"] = p.seed;
  hj["forward"] = direction_json(h.forward, h.certified ? &h.forward_bound : nullptr, h.diag_a, h.diag_metro);
  hj["backward"] = direction_json(h.backward, h.certified ? &h.backward_bound : nullptr, h.diag_a, h.diag_metro);
  m["hausdorff"] = hj;
  // the figures a report shows first (framework/report.cpp prints `headline` before the table)
  json head = json::object();
  if (h.certified) {
    head["HD certified upper bound (% of input diagonal)"] = hj["max_upper_pct_diag"];
    head["HD lower bound (% of input diagonal)"] = hj["max_lower_pct_diag"];
  }
  head["HD sampled max, Metro-style (% of input diagonal, " + std::to_string(p.samples) +
       " samples per direction)"] = hj["max_sampled_pct_diag"];
  head["HD sampled max, Metro-style (% of Metro's diagonal)"] = hj["max_sampled_pct_metro"];
  m["headline"] = head;
  res.error.points = out.points;
  res.error.triangles = out.triangles;
  res.error.error = h.b_vertex_error;
  res.error.normalizer = h.diag_a;
}

// the enclosed volumes of the input and the output surface, and their ratio
void volume_metrics(const TriangleSoup& in, const TriangleSoup& out, bool have_out, json& m) {
  const VolumeResult vin = closed_volume(in);
  json vol;
  vol["input"] = volume_json(vin);
  std::string ratio_reason;
  if (have_out) {
    const VolumeResult vout = closed_volume(out);
    vol["output"] = volume_json(vout);
    if (!vin.volume) ratio_reason = "input " + vin.check.reason;
    else if (!vout.volume) ratio_reason = "output " + vout.check.reason;
    else if (*vin.volume == 0) ratio_reason = "input volume is 0";
    if (ratio_reason.empty()) m["volume_ratio"] = *vout.volume / *vin.volume;
  } else {
    vol["output"] = nullptr;
    ratio_reason = "no output surface connected";
  }
  if (!ratio_reason.empty()) m["volume_ratio"] = nullptr;
  m["volume_ratio_reason"] = ratio_reason.empty() ? json(nullptr) : json(ratio_reason);
  m["volume"] = vol;
}

// the shape-number and valence histograms of M_H0 (from `quads`, else the surface's level 0)
void quad_metrics(const MultiresSurface* surface, const QuadMesh* quads, json& m) {
  const std::vector<Vec3>* h0_points = nullptr;
  const std::vector<std::array<int, 4>>* h0_faces = nullptr;
  std::string h0_source;
  if (quads) {
    h0_points = &quads->points;
    h0_faces = &quads->faces;
    h0_source = "quads";
  } else if (surface && !surface->levels.empty()) {
    h0_points = &surface->levels.front().points;
    h0_faces = &surface->levels.front().faces;
    h0_source = "surface.levels[0]";
  }
  if (h0_faces) {
    check_quads(*h0_points, *h0_faces, "M_H0");
    std::vector<double> shape;
    if (quads && quads->shape_numbers.size() == quads->faces.size()) {
      shape = quads->shape_numbers;
    } else {
      shape.resize(h0_faces->size());
      for (std::size_t f = 0; f < h0_faces->size(); ++f) {
        const auto& q = (*h0_faces)[f];
        const auto& P = *h0_points;
        shape[f] = quad_shape_number(P[q[0]], P[q[1]], P[q[2]], P[q[3]]);
      }
    }
    m["h0_source"] = h0_source;
    m["shape_histogram"] = shape_number_histogram(shape).to_json();
    m["shape_stats"] = shape_number_stats(shape);
    const ValenceHistogram vh = valence_histogram(h0_points->size(), *h0_faces);
    m["valence_histogram"] = vh.to_json();
    long long interior = 0, regular = 0, boundary = 0;
    for (std::size_t i = 0; i < vh.valences.size(); ++i) {
      interior += vh.interior[i];
      boundary += vh.boundary[i];
      if (vh.valences[i] == 4) regular += vh.interior[i];
    }
    m["valence_stats"] = json{
        {"vertices", h0_points->size()},
        {"interior", interior},
        {"boundary", boundary},
        {"regular_interior", regular},
        {"regular_interior_fraction",
         interior ? json(double(regular) / double(interior)) : json(nullptr)}};
  } else {
    m["h0_source"] = nullptr;
    m["shape_histogram"] = nullptr;
    m["shape_stats"] = nullptr;
    m["valence_histogram"] = nullptr;
    m["valence_stats"] = nullptr;
  }
}

}  // namespace

MetricsResult compute_metrics(const TriMesh& mesh, const MultiresSurface* surface,
                              const QuadMesh* quads, const PolyMesh* coarse,
                              const TriMesh* output, const MetricsParams& p) {
  if (mesh.mesh.n_faces() == 0) {
    throw InvalidInput("metrics: the input mesh" +
                       (mesh.source_name.empty() ? std::string() : " '" + mesh.source_name + "'") +
                       " has no faces; connect a non-empty mesh");
  }
  metrics_params().check(p);
  if (surface && !output && (surface->levels.empty() || surface->levels.back().faces.empty())) {
    throw InvalidInput("metrics: the MultiresSurface on 'surface' has no levels or an empty "
                       "finest level; check the resample node");
  }
  MetricsResult res;
  json& m = res.metrics;
  const TriangleSoup in = soup_from_mesh(mesh.mesh);
  m["input_faces"] = in.triangles.size();
  m["input_vertices"] = in.points.size();

  // the output surface
  TriangleSoup out;
  std::string out_source;
  if (output) {
    out = soup_from_mesh(output->mesh);
    out_source = "output";
  } else if (surface) {
    const auto& fine = surface->levels.back();
    check_quads(fine.points, fine.faces, "surface finest level");
    out.points = fine.points;
    out.triangles = level_triangles(*surface, int(surface->levels.size()) - 1, fine.points);
    out_source = "surface";
  }
  // which triangulation is measured: the finest level's own split (the triangles its .ply
  // export and resample's `finest` carry), or the shorter diagonal of split_quads
  m["output_triangulation"] =
      output ? json("output mesh as given")
             : surface ? json(surface->finest_split.size() == surface->levels.back().faces.size()
                                  ? "finest_split: quad i gives triangles 2i, 2i+1 along its stored diagonal"
                                  : "split_quads: quad i gives triangles 2i, 2i+1 along its shorter diagonal")
                       : json(nullptr);
  const bool have_out = !out_source.empty();
  if (have_out && out.triangles.empty()) {
    throw InvalidInput("metrics: the output mesh has no faces; check the node feeding 'output'");
  }
  m["output_source"] = have_out ? json(out_source) : json(nullptr);
  m["output_faces"] = have_out ? json(out.triangles.size()) : json(nullptr);
  m["output_vertices"] = have_out ? json(out.points.size()) : json(nullptr);

  // Hausdorff
  if (have_out) hausdorff_metrics(in, out, p, m, res);
  else m["hausdorff"] = nullptr;

  // volumes
  volume_metrics(in, out, have_out, m);

  // counts
  m["coarse_faces"] = coarse ? json(coarse->faces.size()) : json(nullptr);
  if (surface) {
    json lf = json::array();
    for (const auto& l : surface->levels) lf.push_back(l.faces.size());
    m["level_faces"] = lf;
  } else {
    m["level_faces"] = nullptr;
  }

  // M_H0 histograms
  quad_metrics(surface, quads, m);
  return res;
}

// ---------------------------------------------------------------------------------------
// the node

const ParamBinding<MetricsParams>& metrics_params() {
  using P = MetricsParams;
  static const auto b = ParamBinding<P>("metrics")
      .integer("samples", &P::samples, 1, 1e8, "Hausdorff samples per direction (all vertices, then edges, then area)")
      .integer("seed", &P::seed, 0, 9007199254740992.0, "random stream of the area-uniform samples")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores; does not change results").no_effect()
      .boolean("certified", &P::certified,
               "prove an upper bound of the Hausdorff distance (max_upper) by branch and bound")
      .real("tolerance", &P::tolerance, 1e-6, 1,
            "certified bracket: upper - lower <= tolerance x lower (or 1e-6 of the diagonal)")
      .boolean("per_direction", &P::per_direction,
               "certified: bracket each direction to the tolerance, not only the two-sided value");
  return b;
}

NodeSpec make_metrics_spec() {
  NodeSpec s;
  s.type = "metrics";
  s.version = 5;  // CHANGELOG.md
  s.doc = "Hausdorff distance (certified bounds and Metro-style samples), volume ratio, face counts, M_H0 shape/valence "
          "histograms of an output surface against the input mesh";
  s.inputs = {
      {"mesh", "TriMesh", "the input (scan)", false},
      {"surface", "MultiresSurface", "output surface: its finest level is measured", true},
      {"quads", "QuadMesh", "M_H0 for the shape and valence histograms", true},
      {"coarse", "PolyMesh", "M_B, for the coarse face count #CF", true},
      {"output", "TriMesh", "output surface as a triangle mesh (takes precedence over surface)",
       true},
  };
  s.outputs = {
      {"metrics", "Metrics", "see docs/metrics.md", false},
      {"error", "ErrorField", "output surface with each vertex's two-sided sampled error (its max is max_sampled)", false},
  };
  s.params = metrics_params().specs();
  s.bound_params = metrics_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = metrics_params().read(ps);
    MetricsResult r = compute_metrics(in.get<TriMesh>("mesh"), in.get_opt<MultiresSurface>("surface"),
                                      in.get_opt<QuadMesh>("quads"), in.get_opt<PolyMesh>("coarse"),
                                      in.get_opt<TriMesh>("output"), p);
    if (r.metrics["hausdorff"].is_object()) {
      const json& h = r.metrics["hausdorff"];
      auto num = [](const json& v) { return v.is_number() ? v.get<double>() : 0.0; };
      char buf[200];
      if (h["max_upper_abs"].is_number())
        std::snprintf(buf, sizeof buf,
                      "Hausdorff <= %.4g (%.4f %% of diag, certified; >= %.4f %%), sampled max %.4f %%, RMS %.4g",
                      num(h["max_upper_abs"]), num(h["max_upper_pct_diag"]), num(h["max_lower_pct_diag"]),
                      num(h["max_sampled_pct_diag"]), num(h["rms_abs"]));
      else
        std::snprintf(buf, sizeof buf, "Hausdorff sampled max %.4g (%.4f %% of diag), RMS %.4g",
                      num(h["max_sampled_abs"]), num(h["max_sampled_pct_diag"]), num(h["rms_abs"]));
      ctx.log(buf);
    }
    auto metrics = std::make_shared<Metrics>();
    metrics->data = std::move(r.metrics);
    auto error = std::make_shared<ErrorField>(std::move(r.error));
    return {{"metrics", metrics}, {"error", error}};
  };
  return s;
}

}  // namespace patina
