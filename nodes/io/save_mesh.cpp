#include "nodes/io/save_mesh.h"

#include "framework/errors.h"

namespace patina {
namespace fs = std::filesystem;

fs::path save_mesh(const TriMesh& mesh, const fs::path& out_dir, const SaveMeshParams& p) {
  if (out_dir.empty())
    throw InvalidInput("save-mesh: no output folder; run with `patina run GRAPH --out DIR` to save '" + p.file + "'");
  fs::path rel(p.file);
  if (p.file.empty() || rel.is_absolute() || !rel.has_filename())
    throw InvalidInput("save-mesh: parameter 'file' must be a relative file name inside the output folder, got '" +
                       p.file + "'");
  for (auto& part : rel)
    if (part == "..")
      throw InvalidInput("save-mesh: parameter 'file' may not leave the output folder ('..' in '" + p.file + "')");
  fs::path target = out_dir / rel;
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) throw IoError("save-mesh: cannot create folder '" + target.parent_path().string() + "': " + ec.message());
  write_mesh(mesh, target.string());
  return target;
}

const ParamBinding<SaveMeshParams>& save_mesh_params() {
  static const auto b = ParamBinding<SaveMeshParams>("save-mesh").string(
      "file", &SaveMeshParams::file,
      "file name inside the --out folder; .ply (binary, colors), .obj (UVs, texture as <stem>_texture.png), "
      ".off or .stl");
  return b;
}

NodeSpec make_save_mesh_spec() {
  NodeSpec s;
  s.type = "save-mesh";
  s.version = 1;
  s.doc = "writes the mesh into the run's --out folder (.ply/.obj/.off/.stl by extension)";
  s.inputs = {{"mesh", "TriMesh", "mesh to write"}};
  s.outputs = {};
  s.params = save_mesh_params().specs();
  s.bound_params = save_mesh_params().echo();
  s.side_effect = true;
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = save_mesh_params().read(ps);
    auto path = save_mesh(in.get<TriMesh>("mesh"), ctx.output_dir(), p);
    ctx.log("wrote " + path.string());
    return {};
  };
  return s;
}

}  // namespace patina
