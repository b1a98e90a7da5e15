#pragma once
//! detect-features: constraint edges from the geometry (report, section 3: feature curves are
//! clip boundaries of the segmentation). An interior edge is a feature when the angle between
//! its two face normals exceeds `angle_deg`; mesh boundary edges are added when
//! `include_boundary`. `extra` (may be null) is merged in (union, tags of `extra` win).
//! Curves chain the edges into polylines that break at vertices of degree != 2.
//! \throw InvalidInput on an empty mesh or when `extra` names edges not in the mesh.
#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `DetectFeaturesParams`; names, bounds and docs are its ParamBinding (the *_params() below).
struct DetectFeaturesParams {
  double angle_deg = 45;         // dihedral threshold (angle between face normals)
  bool include_boundary = true;  // add the mesh boundary edges (tag Boundary)
};

Constraints detect_features(const TriMesh& mesh, const Constraints* extra,
                            const DetectFeaturesParams& p = {});

//! The parameters of `detect-features`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<DetectFeaturesParams>& detect_features_params();
NodeSpec make_detect_features_spec();

}  // namespace patina
