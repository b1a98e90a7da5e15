#pragma once
// The parts of cleanup (nodes/segmentation/cleanup.h) that live in their own files and what they
// share: the checks of rules R1-R4 and the merge-back that relies on them (cleanup_rules.cpp),
// the splits of failing regions and the smoothing of region borders (cleanup_split.cpp).
// Internal to cleanup: included only by its files.
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "nodes/geometry/partition_util.h"
#include "nodes/segmentation/cleanup.h"

namespace patina::cleanup_detail {

enum class Split { None, Normal, Spatial2, Spatial3 };

struct Setup {
  const OMesh& mesh;
  const FaceGeometry& geo;
  const FaceAdjacency& adj;
  double mean_edge;
  const CleanupParams& p;
  double max_quad_area = 0;  // R4 bound (absolute), 0 = not applied
};

// M_H0 quads quadrangulate makes of a k-gon: (k - 2) / 2 quads (k even) or (k - 3) / 2 and a
// triangle (k odd), then one Catmull-Clark step
inline int quads_of_polygon(int k) { return k < 3 ? 0 : k % 2 == 0 ? 2 * (k - 2) : 2 * (k - 3) + 3; }

inline std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

// marks a rule as failed and appends why to the status' reason
inline void add_failure(RegionStatus& st, bool& flag, const std::string& why) {
  flag = false;
  if (!st.reason.empty()) st.reason += "; ";
  st.reason += why;
}

// R4 on a status whose area and corners are known: fails a region with more area per M_H0
// quad its polygon will get than c.max_quad_area (0 = not applied yet)
inline void check_size(const Setup& c, RegionStatus& st) {
  if (c.max_quad_area > 0 && st.r4 && st.corners >= 3 && st.area / quads_of_polygon(st.corners) > c.max_quad_area)
    add_failure(st, st.r4,
                "R4: area " + fmt(st.area / quads_of_polygon(st.corners)) + " per M_H0 quad > " + fmt(c.max_quad_area));
}

// `reuse` (may be empty): per region, its status and split kind from the previous round when
// neither it nor any neighbour changed (the checks only see a region and its neighbours)
std::vector<RegionStatus> check_all(const Setup& c, const std::vector<int>& labels, int n,
                                    std::vector<Split>* kinds, std::vector<Partition::Region>* table_out,
                                    const std::vector<const RegionStatus*>& reuse = {},
                                    const std::vector<Split>& reuse_kind = {});

// sub-labels (0..k-1) for the faces [fb, fe) of a failing region
void split_region(const Setup& c, const int* fb, const int* fe, const Vec3& h, Split kind,
                  std::vector<int>& sub);

// Region borders run along input edges; where one turns sharply at a vertex, a single face (a
// "tooth") sits between its two border edges. A chart maps both of them onto one straight side,
// which squeezes that face to nothing and its neighbours nearly so. A tooth whose apex lies
// inside the other region (every other face around the apex has that label) moves across:
// the border then runs along its third edge. Never across a constraint edge, never at a mesh
// boundary, sequential in face order (deterministic). Returns the number of moves.
int smooth_borders(const Setup& c, std::vector<int>& labels, int passes, double base_cos = 2.0,
                   std::vector<std::pair<int, int>>* record = nullptr);

// After the rounds: teeth whose third edge is bent by at least tooth_deg move across (the
// border then runs on that crease), but no region that passed may fail: the moves next to a
// region that fails after them (sharing a vertex with it) are undone, until none fails anew.
// `st` is updated to the final labels. Returns the number of teeth moved.
int smooth_teeth(const Setup& c, std::vector<int>& labels, int n, std::vector<RegionStatus>& st);

// Merge-back (a deviation from the report, docs/segmentation.md): two edge-adjacent regions
// with the same parent (any two with `across_parents`) are merged when their union passes R1-R3 and no region that passed
// before (the merge removes corners of the regions touching the second one) fails after.
// Candidates are taken smallest first (by the smaller region, then the union), in passes until
// a pass merges nothing; the union checks are pre-screened in parallel against the labels at
// the start of the pass and re-checked, with the neighbours, in order. A union that failed the
// pre-screen is only checked again once a region touching it changed (its check reads only the
// labels around its own vertices). Deterministic. Returns the number of merges; `labels` are
// compacted, `n` updated.
int merge_back(const Setup& c, std::vector<int>& labels, int& n, const std::vector<int>& parent_face, int max_passes,
               bool across_parents);

}  // namespace patina::cleanup_detail
