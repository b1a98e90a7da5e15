#pragma once
//! smooth-normals: Laplacian smoothing of the face-normal field (report, section 4: 10
//! passes). Each pass replaces a face's normal by the normalized sum of its own and its
//! edge-adjacent faces' normals from the previous pass (a Jacobi step, so the result does not
//! depend on the thread count); degenerate faces (zero normal) only receive. 0 passes = the
//! unit face normals. \pre a TriMesh with face normals (every TriMesh on a port has them).
#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `SmoothNormalsParams`; names, bounds and docs are its ParamBinding (the *_params() below).
struct SmoothNormalsParams {
  int iterations = 10;  // passes; raise for noisy scans
  int threads = 0;      // 0 = all cores; does not change results
};

//! #F unit vectors (zero only where a face and all its neighbours are degenerate)
FaceField smooth_normals(const TriMesh& mesh, const SmoothNormalsParams& p = {});

//! ports: in mesh: TriMesh; out normals: FaceField
const ParamBinding<SmoothNormalsParams>& smooth_normals_params();
NodeSpec make_smooth_normals_spec();

}  // namespace patina
