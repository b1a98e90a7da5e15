#pragma once
//! load-mesh: reads a PLY (ASCII/binary), OBJ, OFF or STL file into a TriMesh (docs/architecture.md,
//! "Node catalogue"), keeping vertex colors and UVs, and the texture (OBJ map_Kd, or the `texture`
//! parameter / input). Validates the mesh — empty, NaN/Inf coordinates, out-of-range indices,
//! degenerate faces, non-manifold edges and vertices, inconsistent orientation — and throws
//! InvalidInput naming the file and the first offending element, or repairs what `repair`
//! can (docs/io.md). Vertex i / face i of a triangle file stay vertex i / face i.
#include <string>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! The parameters of `load-mesh` bind LoadMeshOptions (nodes/geometry/types.h, which holds the
//! defaults): names, docs, read from a ParamSet.
const ParamBinding<LoadMeshOptions>& load_mesh_params();


//! ports: in path: File, texture: File (optional, wins over the parameter); out mesh: TriMesh
NodeSpec make_load_mesh_spec();

}  // namespace patina
