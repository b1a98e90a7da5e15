#pragma once
//! load-constraints: user feature curves from a JSON file (docs/segmentation.md):
//!   {"curves": [ {"vertices": [12, 13, 57]},            // polyline of vertex ids
//!                {"points": [[x, y, z], [x, y, z]]},     // 3D points, snapped to the
//!                {"vertices": [...], "closed": true} ]}  //   nearest vertex
//! Consecutive vertices that are not joined by a mesh edge are joined by the shortest edge
//! path (Dijkstra, edge lengths). All edges are tagged User.
//! \throw IoError when the file cannot be read; InvalidInput on malformed JSON, unknown keys,
//! vertex ids out of range, or vertices that no edge path connects.
#include <string>

#include "framework/node.h"
#include "nodes/geometry/types.h"

namespace patina {

Constraints load_constraints(const TriMesh& mesh, const std::string& path);
//! same, from the JSON text (`where` names the source in messages)
Constraints parse_constraints(const TriMesh& mesh, const std::string& json_text, const std::string& where);

NodeSpec make_load_constraints_spec();

}  // namespace patina
