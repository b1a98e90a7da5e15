#pragma once
//! spatial-cvt: the refined partition P_S (report, section 3, Algorithm 1 on positions).
//! MacQueen online k-means on face barycenters (Euclidean, area-weighted), started from the
//! generators of sample-regions; a face may only join generators sampled in its own region
//! of the input partition P_N. Regions are edge-connected components that never cross a
//! constraint edge; components below `min_region_faces` are merged into a neighbour, inside
//! the same P_N region when possible. Region parents are the P_N regions.
//! A P_N region without any generator becomes one P_S region (its centroid is its generator).
//! \throw InvalidInput when generators or partition do not fit the mesh.
#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `SpatialCvtParams`; names, bounds and docs are its ParamBinding (the *_params() below).
struct SpatialCvtParams {
  int max_iterations = 50;   // k-means sweeps over all faces
  int min_region_faces = 10; // components below this many faces are merged
  int threads = 0;           // 0 = all cores; does not change results
};

Partition spatial_cvt(const TriMesh& mesh, const Generators& generators, const Partition& pn,
                      const Constraints* constraints, const SpatialCvtParams& p = {});

//! The parameters of `spatial-cvt`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<SpatialCvtParams>& spatial_cvt_params();
NodeSpec make_spatial_cvt_spec();

}  // namespace patina
