#pragma once
//! Atlas quality (report Fig 5): chart count, L2 and L-infinity texture stretch (Sander,
//! Snyder, Gortler, Hoppe 2001, "Texture mapping progressive meshes"; normalized so 1 is an
//! isometry up to the global scale), area distortion, packing efficiency, and the same for a
//! naive baseline atlas: charts from the 26-direction clustering of the RAW face normals
//! (no normal smoothing, no constraints, no k-means), flattened and packed the same way.
//! Node `atlas-metrics` (mesh: TriMesh, atlas: Atlas -> metrics: Metrics).
#include <nlohmann/json.hpp>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/paint/atlas.h"

namespace patina {

struct AtlasStats {
  int charts = 0;
  int relaxed_charts = 0;        //!< charts whose LSCM layout was kept
  double l2_stretch = 0;         //!< Sander L2, area-weighted, normalized (>= 1, 1 = ideal)
  double linf_stretch = 0;       //!< Sander L-infinity (max over faces), normalized
  double area_distortion = 0;    //!< area-weighted mean of max(r, 1/r), r = normalized area ratio
  double area_distortion_max = 0;
  double scale_ratio = 0;        //!< layout area through the common scale / surface area (1 = exact)
  double packing_efficiency = 0; //!< chart texels / image texels
  double texels_per_unit = 0;
  int width = 0, height = 0;     //!< image size (the baseline's grows if its charts do not fit)
};

//! Sander's stretch of one face mapped from layout (p1, p2, p3) to surface (q1, q2, q3), not
//! normalized: l2_squared = (G^2 + g^2) / 2, linf = G (largest singular value of the map's
//! Jacobian, surface length per layout length). Infinite when the layout face is not positive.
struct FaceStretch {
  double l2_squared = 0, linf = 0;
};
FaceStretch face_stretch(const Vec3& q1, const Vec3& q2, const Vec3& q3, const Vec2& p1, const Vec2& p2,
                         const Vec2& p3);

AtlasStats atlas_stats(const Atlas& atlas);
nlohmann::json to_json(const AtlasStats& s);

//! Defaults of `AtlasMetricsParams`; names and docs are its ParamBinding (atlas_metrics_params() below).
struct AtlasMetricsParams {
  bool baseline = true;  //!< also build and measure the naive baseline atlas
  int threads = 0;       //!< 0 = all cores; does not change results
};

//! {"atlas": stats, "baseline": stats (if asked)}
nlohmann::json atlas_metrics(const TriMesh& mesh, const Atlas& atlas, const AtlasMetricsParams& p = {});

//! The naive baseline's atlas layout for `mesh`, with the sizes and settings of `like` (the
//! image doubles until its charts fit).
Atlas naive_atlas(const MeshArrays& mesh, const Atlas& like);

//! The parameters of `atlas-metrics`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet.
const ParamBinding<AtlasMetricsParams>& atlas_metrics_params();
NodeSpec make_atlas_metrics_spec();

}  // namespace patina
