#pragma once
//! save-mesh: writes its TriMesh into the run's output folder (`patina run --out DIR`),
//! format by the file's extension (.ply binary with colors, .obj with UVs and, when the mesh
//! has a texture, <stem>.mat + <stem>_texture.png, .off, .stl). A side-effect node: never
//! cached, runs whenever its input is available. \throw InvalidInput without an output folder
//! or for a file name leaving it.
#include <filesystem>
#include <string>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `SaveMeshParams`; names and docs are its ParamBinding (save_mesh_params() below).
struct SaveMeshParams {
  std::string file = "mesh.ply";  // path inside the output folder; extension picks the format
};

//! writes mesh to out_dir / p.file (creating sub-folders); returns the path written
std::filesystem::path save_mesh(const TriMesh& mesh, const std::filesystem::path& out_dir,
                                const SaveMeshParams& p = {});

//! The parameters of `save-mesh`: names, docs (the one declaration besides the struct's
//! defaults), read from a ParamSet.
const ParamBinding<SaveMeshParams>& save_mesh_params();
//! ports: in mesh: TriMesh; no outputs
NodeSpec make_save_mesh_spec();

}  // namespace patina
