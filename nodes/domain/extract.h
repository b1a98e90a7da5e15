#pragma once
//! extract: the coarse polygon mesh M_B of a partition P_S (report section 3.4, "Coarse mesh
//! extraction"). A coarse vertex wherever three or more regions meet, where a region boundary
//! meets the mesh boundary, where a region boundary switches between constraint and
//! non-constraint edges and where a constraint curve turns by more than a threshold; a coarse
//! edge per boundary chain between two coarse vertices (its input vertex chain kept); a coarse
//! face per region. Regions with fewer than three corners, chains that close on themselves
//! and pairs of chains joining the same two corners get corners inserted at far-apart chain
//! vertices. Chains longer than max_edge_ratio x the median chain length are split at their
//! arc-length midpoint until none is (docs/domain.md, "Long coarse edges"). The result is checked: a manifold polygon mesh with the input's Euler
//! characteristic and number of boundary loops.
//! \pre a manifold triangle mesh; #F labels in [0, num_regions); every region connected and
//!      a topological disk (what cleanup enforces).
//! \throw InvalidInput naming the region (or vertex) that breaks any of this.
#include <string>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/domain.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `ExtractParams`; names, bounds and docs are its ParamBinding (extract_params() below).
struct ExtractParams {
  double constraint_corner_deg = 45;  // turning angle (deg) of a constraint curve that makes a corner; 180 = never
  double max_edge_ratio = 2;           // split coarse edges longer than this x the median length; 0 = never
  bool strict_constraints = false;    // true: a constraint edge inside a region is an error; false: it is skipped
};

struct ExtractStats {
  int inserted_corners = 0;      //!< corners added on chains (regions < 3 corners, loops, doubles)
  int long_edge_splits = 0;      //!< corners added at the midpoints of long chains (max_edge_ratio)
  int skipped_constraint_edges = 0;  //!< constraint edges with one region on both sides
  int input_euler = 0;           //!< V - E + F of the input (referenced vertices only)
  int input_boundary_loops = 0;
};

PolyMesh extract_coarse_mesh(const TriMesh& mesh, const Partition& partition,
                             const Constraints* constraints = nullptr,
                             const ExtractParams& params = {}, ExtractStats* stats = nullptr);

//! Checks a PolyMesh: faces of >= 3 distinct vertices, each edge used by at most two faces in
//! opposite directions, one fan around each vertex, no two edges on the same vertex pair.
//! Returns "" when valid, else a message naming the first offending face / vertex / region.
std::string check_polymesh(const PolyMesh& m);

//! The parameters of `extract`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<ExtractParams>& extract_params();
//! Node `extract`: mesh: TriMesh, partition: Partition, constraints: Constraints? -> coarse: PolyMesh
NodeSpec make_extract_spec();

}  // namespace patina
