#pragma once
//! cleanup: makes every region of a partition a valid coarse face (report, section 3):
//! (R1) height field: with h the area-weighted average normal, every face normal n has
//!      n . h > cos(normal_tol_deg), and half the region's height range along h (the largest
//!      distance of its vertices to the plane perpendicular to h through the middle of that
//!      range) is at most max(plane_tol_rel x the diagonal of its axis-aligned bounding box,
//!      plane_tol_edges x the mesh's mean edge length);
//! (R2) disk: edge-connected, Euler characteristic 1, one boundary loop that passes no vertex
//!      twice, no constraint edge inside;
//! (R3) the coarse polygon through the region's corners (docs/segmentation.md) has at least
//!      3 corners, is convex in the plane perpendicular to h (interior angles at most
//!      180 + convex_tol_deg degrees, unless the corner lies within convex_tol_edges x mean
//!      edge length of the chord joining its two neighbouring corners) and every boundary
//!      vertex lies within boundary_c x (mean edge length) of it.
//! (R4) size (a Patina rule, `max_quad_area_ratio`): its area divided by the number of M_H0
//!      quads quadrangulate makes of its k-gon (2(k - 2) for even k, 2k - 3 for odd k) is at
//!      most max_quad_area_ratio x the median of that over the regions of the input partition
//!      (checked once R2 passes and the polygon has >= 3 corners; 0 = off). Big regions with
//!      few sides give big M_H0 quads, and the finest level's chord error grows with them.
//! A region failing R1 is split by normal 2-means (in space from the two normal clusters'
//! centroids when those fall apart into more than two pieces; bisected in space from a
//! normal cluster smaller than `min_region_faces`), one failing R2, R3 or R4 by spatial 2-means
//! (3-means when it has fewer than 3 corners; a small region with fewer than 3 corners has
//! its neighbour cut in two through it instead); a failing single face joins the neighbour
//! it shares its longest edge with; pieces below `min_region_faces` join a sibling; rounds
//! repeat until all pass, `max_rounds`, or the rounds cycle (same number of failing regions
//! and of regions as one or two rounds before, `stall_rounds` times). Then (`merge_back`)
//! neighbours with the same parent (any two with `merge_across_parents`) are merged,
//! smallest first, wherever the union passes and no passing region fails afterwards. As a last
//! resort, regions still failing R1-R3 are dissolved into single faces and merge-back regrows
//! them (up to 8 passes; neighbours the dissolution breaks are dissolved in the next). Regions
//! still failing after that are reported by id and reason, never passed silently.
//! \throw InvalidInput when the partition does not fit the mesh.
#include <string>
#include <vector>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "framework/value.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `CleanupParams`; names, bounds and docs are its ParamBinding (the *_params() below).
struct CleanupParams {
  double normal_tol_deg = 90;   // R1 face-normal cone half-angle around h
  double plane_tol_rel = 0.05;  // R1 plane distance / region bbox diagonal
  double boundary_c = 4.0;      // R3 boundary-to-polygon distance / mean edge length
  double convex_tol_deg = 20;   // R3 allowed excess of an interior angle over 180 deg
  double plane_tol_edges = 0.5; // R1 plane distance always allowed, x mean edge length (scan noise)
  double convex_tol_edges = 0.5;// R3 a reflex corner within this x mean edge of its neighbours' chord is ignored
  int max_rounds = 40;          // split rounds
  int stall_rounds = 4;         // stop after this many rounds repeating the last or the one before
  bool merge_back = true;       // after the splits, merge neighbours whose union passes (docs/segmentation.md)
  bool merge_across_parents = false;  // merge-back may also join regions of different parents (P_N regions)
  int min_region_faces = 4;     // pieces of a split below this many faces join a sibling
  double max_quad_area_ratio = 4;  // R4 area per M_H0 quad / its median over the input regions, 0 = off
  int smooth_borders = 0;       // passes moving "teeth" (a face with two border edges to one region) across, 0 = off
  double tooth_deg = 10;        // after the rounds, teeth whose third edge is bent by >= this move across (0 = off)
  int threads = 0;              // 0 = all cores; does not change results
};

//! Status of one region against R1..R3; `reason` lists the failures ("" = passes).
struct RegionStatus {
  bool r1 = true, r2 = true, r3 = true, r4 = true;
  std::string reason;
  double area = 0;  //!< the region's area
  int corners = 0;  //!< corners of its coarse polygon (0 when R2 fails)
  bool ok() const { return r1 && r2 && r3 && r4; }
};

struct CleanupResult {
  Partition partition;
  std::vector<RegionStatus> status;  //!< per region of `partition`
  int rounds = 0;
  int failing = 0;
  int merges = 0;  //!< regions merged back after the splits
  int teeth = 0;   //!< teeth moved across by tooth_deg
  int dissolved = 0;        //!< faces of regions dissolved by the last resort (0 when the rounds sufficed)
  int dissolve_passes = 0;  //!< passes of the last resort
  Metrics report() const;  //!< region table with R1/R2/R3 status and the failures
};

CleanupResult cleanup(const TriMesh& mesh, const Partition& partition, const Constraints* constraints,
                      const CleanupParams& p = {});

//! Checks every region of `partition` (as cleanup does, without splitting).
std::vector<RegionStatus> check_regions(const TriMesh& mesh, const Partition& partition,
                                        const Constraints* constraints, const CleanupParams& p = {});

//! The parameters of `cleanup`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<CleanupParams>& cleanup_params();
NodeSpec make_cleanup_spec();

}  // namespace patina
