#pragma once
//! sample-regions: generator seeds for the spatial CVT (report, section 3, Algorithm 2).
//! Per region R: `sample_fraction * F_R` area-uniform random samples on R minus its boundary
//! faces; the first selected sample is the one farthest from the region boundary, the next
//! ones farthest-first (largest minimum distance to the selected set) up to
//! `max_fraction * F_R`; only the first N_0 are kept, N_0 being where the sequence of
//! max-min distances has its largest drop. Distances are shortest paths over the region's
//! face-adjacency graph (edges between barycenters, never crossing a constraint edge).
//! Deterministic from `seed`, whatever the thread count.
//! \throw InvalidInput when the partition does not fit the mesh.
#include <cstdint>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `SampleRegionsParams`; names, bounds and docs are its ParamBinding (the *_params() below).
struct SampleRegionsParams {
  std::int64_t seed = 1;         // random seed, any integer
  double sample_fraction = 0.5;  // candidate samples per region face (report: F_R/2)
  double max_fraction = 0.25;    // farthest-first samples per region face (report: F_R/4)
  int threads = 0;               // 0 = all cores; does not change results
};

//! Per region: the max-min distance sequence and N_0, for reports and tests.
struct SampleRegionsInfo {
  std::vector<std::vector<double>> distances;  //!< per region, d_0 (to boundary), d_1, ...
  std::vector<int> kept;                       //!< per region, N_0
};

Generators sample_regions(const TriMesh& mesh, const Partition& partition,
                          const Constraints* constraints, const SampleRegionsParams& p = {},
                          SampleRegionsInfo* info = nullptr);

//! The parameters of `sample-regions`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<SampleRegionsParams>& sample_regions_params();
NodeSpec make_sample_regions_spec();

}  // namespace patina
