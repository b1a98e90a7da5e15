#pragma once
//! normal-cvt: the normal partition P_N (report, section 3, Algorithm 1). MacQueen online
//! k-means on the smoothed unit face normals, started from the 26 unit vectors towards the
//! vertices, edge midpoints and face centers of a cube; faces are visited in index order and
//! both centroids are updated (area-weighted) whenever a face moves; stops when no face moves
//! or after `max_iterations` sweeps. Regions are the edge-connected components of each
//! cluster, never crossing a constraint edge; empty clusters vanish; components with fewer
//! than max(`min_region_faces`, `min_region_fraction` * #F) faces are merged into the neighbour sharing the longest boundary.
//! \pre triangle mesh, one normal per face. \throw InvalidInput on an empty mesh, a normal
//! field of the wrong size or with non-finite values, constraint edges not in the mesh.
#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `NormalCvtParams`; names, bounds and docs are its ParamBinding (the *_params() below).
struct NormalCvtParams {
  int max_iterations = 50;   // k-means sweeps over all faces
  int min_region_faces = 30; // components below this many faces are merged
  double min_region_fraction = 0.005;  // ... or below this fraction of all faces
  int threads = 0;           // 0 = all cores; does not change results
};

//! the 26 initial generators (unit vectors), in a fixed order
std::vector<Vec3> cube_directions26();

//! `constraints` may be null.
Partition normal_cvt(const TriMesh& mesh, const FaceField& normals, const Constraints* constraints,
                     const NormalCvtParams& p = {});

//! The parameters of `normal-cvt`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<NormalCvtParams>& normal_cvt_params();
NodeSpec make_normal_cvt_spec();

}  // namespace patina
