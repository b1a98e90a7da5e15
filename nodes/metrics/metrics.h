#pragma once
//! The metrics node (report section 5, Table 1): measures an output surface against the
//! input scan. Hausdorff distance (certified bounds and Metro-style samples, see
//! nodes/metrics/hausdorff.h), volume ratio
//! V(output)/V(input) for closed meshes, face counts (#F, #CF, per level), and the M_H0
//! histograms of shape numbers H_S and valences H_V. Every key is documented in
//! docs/metrics.md. Deterministic whatever the thread count.
//! \pre mesh is a non-empty triangle mesh. \throw InvalidInput on empty or malformed inputs.
#include <array>
#include <filesystem>
#include <vector>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/geometry/types.h"

namespace patina {

//! A triangulated surface with one error value per vertex, for the viewer's heat map: the
//! output surface (the finest level's quads split as in split_quad) with, at each vertex,
//! the largest distance of the Hausdorff samples around it, in both directions: samples of
//! the output on its faces, edges and itself, and samples of the input whose closest output
//! triangle is one of its faces (HausdorffResult::b_vertex_error). The field's maximum is
//! the sampled Hausdorff distance (max_sampled). (A vertex's own distance alone would be ~0 everywhere: the
//! resampled vertices lie on the input.)
struct ErrorField : TypedValue<ErrorField> {
  static constexpr const char* kTypeName = "ErrorField";
  std::vector<Vec3> points;                  //!< #V
  std::vector<std::array<int, 3>> triangles;  //!< #T
  std::vector<double> error;                 //!< #V, absolute distance (mesh units)
  double normalizer = 0;  //!< input bbox diagonal: error / normalizer * 100 = % of diag
};

//! binary little-endian PLY: vertex x y z error (double), faces as int lists
void write_error_field_ply(const ErrorField& field, const std::filesystem::path& path);
void write_error_field(const ErrorField& field, BinaryWriter& w);
std::shared_ptr<const ErrorField> read_error_field(BinaryReader& r);
//! the ValueType (cache serialization) for ErrorField
ValueType error_field_type();

//! Defaults of `MetricsParams`; names, bounds and docs are its ParamBinding (metrics_params() below).
struct MetricsParams {
  long long samples = 500000;  // Hausdorff samples per direction (vertices+edges+faces)
  long long seed = 1;          // random stream of the area samples
  int threads = 0;             // 0 = all cores; does not change results
  bool certified = true;       // prove an upper bound of the Hausdorff distance (max_upper)
  double tolerance = 0.01;     // certified bracket: upper - lower <= tolerance x lower
  bool per_direction = true;   // certified: bracket each direction, not only the two-sided value
};

struct MetricsResult {
  nlohmann::json metrics;  //!< see docs/metrics.md
  ErrorField error;        //!< empty (no points) when there is no output surface
};

//! The output surface is `output` if given, else the finest level of `surface`; with
//! neither, the Hausdorff and output volume keys are null. M_H0 is `quads` if given, else
//! level 0 of `surface`.
MetricsResult compute_metrics(const TriMesh& mesh, const MultiresSurface* surface,
                              const QuadMesh* quads, const PolyMesh* coarse,
                              const TriMesh* output, const MetricsParams& p = {});

//! The parameters of `metrics`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<MetricsParams>& metrics_params();
//! `metrics`: in mesh: TriMesh, surface: MultiresSurface?, quads: QuadMesh?, coarse: PolyMesh?,
//! output: TriMesh?; out metrics: Metrics, error: ErrorField.
NodeSpec make_metrics_spec();

}  // namespace patina
