#include "nodes/io/load_mesh.h"

#include <filesystem>

#include "nodes/io/mesh_io.h"
#include "nodes/register.h"
#include "nodes/io/save_mesh.h"

namespace patina {

const ParamBinding<LoadMeshOptions>& load_mesh_params() {
  using P = LoadMeshOptions;
  static const auto b = ParamBinding<P>("load-mesh")
      .boolean("repair", &P::repair,
               "weld duplicated vertices, drop degenerate faces, orient components consistently "
               "(closed ones outward), split non-manifold edges and vertices (appends vertex copies; "
               "face ids shift past dropped faces); the graphs in graphs/ set it")
      .string("texture", &P::texture,
              "texture image for meshes with UVs but no usable mtllib (e.g. spot_texture.png), "
              "relative to the mesh file's folder; \"\" = the OBJ material's map_Kd")
      .boolean("remove_unreferenced", &P::remove_unreferenced,
               "drop vertices no face uses (renumbers vertices); by default they are kept so ids "
               "match the file");
  return b;
}

NodeSpec make_load_mesh_spec() {
  NodeSpec s;
  s.type = "load-mesh";
  s.version = 2;
  s.doc = "reads a PLY/OBJ/OFF/STL mesh with colors, UVs and texture; validates it or repairs it";
  s.inputs = {{"path", "File", "mesh file (.ply ASCII/binary, .obj, .off, .stl)"},
              {"texture", "File", "texture image for the mesh's UVs (overrides the `texture` parameter and map_Kd)",
               true}};
  s.outputs = {{"mesh", "TriMesh", "the mesh; face normals set"},
               {"repairs", "Metrics",
                "what was repaired (counts by kind, `summary`; `repair` false: all 0) and the load warnings"}};
  s.params = load_mesh_params().specs();
  s.bound_params = load_mesh_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    LoadMeshOptions o = load_mesh_params().read(ps);
    if (auto* t = in.get_opt<FileValue>("texture")) o.texture = t->path.string();
    const auto& file = in.get<FileValue>("path");
    // kept whole: the output points into it (moving the TriMesh out would copy its OpenMesh mesh)
    auto held = std::make_shared<LoadedMesh>(load_mesh_file(file.path.string(), o));
    auto& loaded = *held;
    for (auto& w : loaded.warnings) ctx.log(loaded.mesh.source_name + ": " + w);
    if (o.repair) ctx.log(loaded.mesh.source_name + ": repair: " + loaded.repairs.summary());
    ctx.log(loaded.mesh.source_name + ": " + std::to_string(loaded.mesh.num_vertices()) + " vertices, " +
            std::to_string(loaded.mesh.num_faces()) + " faces" +
            (loaded.mesh.corner_uvs.empty() ? "" : ", UVs") +
            (loaded.mesh.vertex_colors.empty() ? "" : ", vertex colors") +
            (loaded.mesh.texture.width ? ", texture " + loaded.mesh.texture_name : ""));
    auto repairs = std::make_shared<Metrics>();
    repairs->data = loaded.repairs.to_json();
    repairs->data["repair"] = o.repair;
    repairs->data["warnings"] = loaded.warnings;
    return {{"mesh", std::shared_ptr<const TriMesh>(held, &held->mesh)}, {"repairs", repairs}};
  };
  return s;
}

void register_io_nodes(Registry& registry) {
  registry.add_node(make_load_mesh_spec());
  registry.add_node(make_save_mesh_spec());
  // an OBJ's material library and its textures join the input's content hash
  registry.add_sidecar_resolver(".obj", [](const std::filesystem::path& p) { return obj_sidecars(p); });
}

}  // namespace patina
