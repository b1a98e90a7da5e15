#include "nodes/paint/atlas_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/errors.h"

namespace patina {

FaceStretch face_stretch(const Vec3& q1, const Vec3& q2, const Vec3& q3, const Vec2& p1, const Vec2& p2,
                         const Vec2& p3) {
  const double s1 = p1[0], t1 = p1[1], s2 = p2[0], t2 = p2[1], s3 = p3[0], t3 = p3[1];
  const double A = 0.5 * ((s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1));
  if (!(A > 0)) return {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const Vec3 Ss = (q1 * (t2 - t3) + q2 * (t3 - t1) + q3 * (t1 - t2)) / (2 * A);
  const Vec3 St = (q1 * (s3 - s2) + q2 * (s1 - s3) + q3 * (s2 - s1)) / (2 * A);
  const double aa = OpenMesh::dot(Ss, Ss), bb = OpenMesh::dot(Ss, St), cc = OpenMesh::dot(St, St);
  return {0.5 * (aa + cc), std::sqrt(0.5 * ((aa + cc) + std::sqrt((aa - cc) * (aa - cc) + 4 * bb * bb)))};
}

AtlasStats atlas_stats(const Atlas& a) {
  AtlasStats s;
  s.charts = int(a.charts.size());
  for (const auto& c : a.charts) s.relaxed_charts += c.relaxed ? 1 : 0;
  s.texels_per_unit = a.texels_per_unit;
  s.width = a.image.width;
  s.height = a.image.height;
  const std::size_t nf = a.faces.size();
  std::vector<double> a3(nf), auv(nf), l2sq(nf), linf(nf);
  double sum3 = 0, sumuv = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = a.faces[f];
    const Vec3 &q1 = a.points[t[0]], &q2 = a.points[t[1]], &q3 = a.points[t[2]];
    // layout in model units through the common scale
    Vec2 p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = Vec2(a.corner_uvs[3 * f + k][0] * a.image.width, a.corner_uvs[3 * f + k][1] * a.image.height) /
             a.texels_per_unit;
    const double s1 = p[0][0], t1 = p[0][1], s2 = p[1][0], t2 = p[1][1], s3 = p[2][0], t3 = p[2][1];
    const double A = 0.5 * ((s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1));
    a3[f] = 0.5 * OpenMesh::cross(q2 - q1, q3 - q1).norm();
    auv[f] = std::abs(A);
    sum3 += a3[f];
    sumuv += auv[f];
    const FaceStretch st = face_stretch(q1, q2, q3, p[0], p[1], p[2]);
    l2sq[f] = st.l2_squared;
    linf[f] = st.linf;
  }
  double l2 = 0, lmax = 0, dist = 0, dmax = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    l2 += l2sq[f] * a3[f];
    lmax = std::max(lmax, linf[f]);
    if (a3[f] > 0 && auv[f] > 0) {
      const double r = (auv[f] / sumuv) / (a3[f] / sum3);
      const double d = std::max(r, 1 / r);
      dist += d * a3[f];
      dmax = std::max(dmax, d);
    } else {
      dmax = std::numeric_limits<double>::infinity();
    }
  }
  const double norm = std::sqrt(sumuv / std::max(sum3, 1e-300));  // Sander's normalization
  s.l2_stretch = std::sqrt(l2 / std::max(sum3, 1e-300)) * norm;
  s.linf_stretch = lmax * norm;
  s.area_distortion = dist / std::max(sum3, 1e-300);
  s.area_distortion_max = dmax;
  s.scale_ratio = sumuv / std::max(sum3, 1e-300);
  const double texels = sumuv * a.texels_per_unit * a.texels_per_unit;
  s.packing_efficiency = texels / (double(a.image.width) * a.image.height);
  return s;
}

nlohmann::json to_json(const AtlasStats& s) {
  return {{"charts", s.charts},
          {"relaxed_charts", s.relaxed_charts},
          {"l2_stretch", s.l2_stretch},
          {"linf_stretch", s.linf_stretch},
          {"area_distortion", s.area_distortion},
          {"area_distortion_max", s.area_distortion_max},
          {"scale_ratio", s.scale_ratio},
          {"packing_efficiency", s.packing_efficiency},
          {"texels_per_unit", s.texels_per_unit},
          {"width", s.width},
          {"height", s.height}};
}

Atlas naive_atlas(const MeshArrays& m, const Atlas& like) {
  Partition naive = direction_partition(m);
  AtlasParams p;
  p.width = like.image.width;
  p.height = like.image.height;
  p.padding = like.padding;
  p.min_cos = like.min_cos;
  p.relax = like.relax ? ChartRelax::Lscm : ChartRelax::None;
  // the baseline has more charts: if they do not fit the atlas' size, grow its image (its
  // stretch does not depend on the size; its packing efficiency is then the one at that size)
  for (;;) {
    try {
      return make_atlas_layout(m, naive.labels, p);
    } catch (const InvalidInput&) {
      if (p.width >= 16384 || p.height >= 16384) throw;
      p.width = std::min(2 * p.width, 16384);
      p.height = std::min(2 * p.height, 16384);
    }
  }
}

nlohmann::json atlas_metrics(const TriMesh& mesh, const Atlas& atlas, const AtlasMetricsParams& p) {
  if (mesh.num_faces() != atlas.faces.size())
    throw InvalidInput("atlas-metrics: mesh has " + std::to_string(mesh.num_faces()) + " faces, the atlas " +
                       std::to_string(atlas.faces.size()) + "; wire the mesh the atlas was made from");
  nlohmann::json out;
  out["atlas"] = to_json(atlas_stats(atlas));
  if (p.baseline) out["baseline"] = to_json(atlas_stats(naive_atlas(MeshArrays::from(mesh), atlas)));
  return out;
}

const ParamBinding<AtlasMetricsParams>& atlas_metrics_params() {
  using P = AtlasMetricsParams;
  static const auto b = ParamBinding<P>("atlas-metrics")
      .boolean("baseline", &P::baseline, "also measure the naive baseline (raw normals, no constraints)")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_atlas_metrics_spec() {
  NodeSpec s;
  s.type = "atlas-metrics";
  s.version = 1;
  s.doc = "atlas quality: charts, Sander L2/Linf stretch, area distortion, packing; vs a naive baseline";
  s.inputs = {{"mesh", "TriMesh", "the mesh the atlas was made from"}, {"atlas", "Atlas", "the atlas to measure"}};
  s.outputs = {{"metrics", "Metrics", "{atlas: {...}, baseline: {...}}"}};
  s.params = atlas_metrics_params().specs();
  s.bound_params = atlas_metrics_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context&) {
    const auto p = atlas_metrics_params().read(ps);
    auto m = std::make_shared<Metrics>();
    m->data = atlas_metrics(in.get<TriMesh>("mesh"), in.get<Atlas>("atlas"), p);
    NodeOutputs out;
    out["metrics"] = m;
    return out;
  };
  return s;
}

}  // namespace patina
