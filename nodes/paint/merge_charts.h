#pragma once
//! merge-charts: fewer, larger atlas charts (report sections 2.3 and 3.3). Starting from a
//! partition (normally P_N, whose regions follow the normal clusters and so fragment noisy
//! scans), neighbouring regions are merged greedily, cheapest first, while the merged region
//! stays a chart the atlas keeps whole:
//!   (a) a topological disk: edge-connected, one boundary loop, Euler characteristic 1;
//!   (b) a height field: every face normal n has n.h >= min_cos for its height direction h
//!       (the area-weighted mean normal), and the projection along h is injective
//!       (chart_is_injective: positive triangles, no crossing boundary edges);
//!   (c) its flattening (the atlas' own: nodes/paint/chart_flatten.h, flatten_whole_chart)
//!       has Sander L-infinity stretch <= max_stretch, measured face by face as atlas-metrics
//!       does (nodes/paint/atlas_metrics.h, face_stretch), in model units.
//! The cost of a merge is the merged region's normal spread 1 - min n.h; ties go to the pair
//! with the smaller region ids. Two regions sharing a constraint edge are never merged (the
//! constraints still cut). The merging starts from the charts flatten_charts makes of the
//! input partition (with min_cos and relax), so a region the atlas would split is split
//! first, and a starting chart over max_stretch is bisected (bisect_faces) until it is
//! within. Only unions that pass (a)-(c) are made, so a starting chart that is not a disk
//! stays as it is unless a merge makes it one (an annulus with the region filling its hole).
//! Output labels are renumbered by lowest face index; the region table is recomputed.
//! \pre a triangle mesh and a partition of its faces. \throw InvalidInput otherwise.
#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"
#include "nodes/paint/chart_flatten.h"

namespace patina {

//! Defaults of `MergeChartsParams`; names, bounds and docs are its ParamBinding (merge_charts_params()).
struct MergeChartsParams {
  double min_cos = 0.05;      //!< (b) height-field bound: n.h >= min_cos on every face
  double max_stretch = 1.5;   //!< (c) L-infinity stretch bound of the merged chart's flattening
  ChartRelax relax = ChartRelax::Lscm;  //!< the flattening measured; match the atlas' `relax`
  int threads = 0;            //!< 0 = all cores; does not change results
};

struct MergeChartsStats {
  int regions_in = 0;  //!< regions of the input partition
  int charts_in = 0;   //!< charts the atlas would make of them, within the stretch bound (the starting regions)
  int split_for_stretch = 0;  //!< bisections of starting charts over the stretch bound
  int regions_out = 0;
  int merges = 0;
  int rejected_topology = 0, rejected_height_field = 0, rejected_stretch = 0;
};

//! `constraints` may be null. `stats` (optional) counts what happened.
Partition merge_charts(const TriMesh& mesh, const Partition& partition, const Constraints* constraints,
                       const MergeChartsParams& p = {}, MergeChartsStats* stats = nullptr);

const ParamBinding<MergeChartsParams>& merge_charts_params();
NodeSpec make_merge_charts_spec();

}  // namespace patina
