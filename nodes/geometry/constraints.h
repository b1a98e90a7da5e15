#pragma once
//! Helpers on the Constraints value shared by the nodes that make constraints (detect-features,
//! load-constraints).
#include "nodes/geometry/types.h"

namespace patina {

//! Sorts and deduplicates `c.edges` (v0 < v1; the first tag seen wins) and rebuilds
//! `c.curves` as maximal polylines (closed loops repeat their first vertex at the end) and
//! `c.curve_points` from the mesh's vertex positions.
void finalize_constraints(Constraints& c, const OMesh& mesh);

}  // namespace patina
