#include "nodes/paint/apply_atlas.h"
#include "nodes/paint/atlas.h"
#include "nodes/paint/atlas_metrics.h"
#include "nodes/paint/merge_charts.h"
#include "nodes/register.h"

namespace patina {

void register_atlas_nodes(Registry& registry) {
  ValueType atlas;
  atlas.name = Atlas::kTypeName;
  atlas.version = 1;
  atlas.doc = "texture atlas: per-corner UVs, charts, baked image, common scale";
  atlas.write = [](const Value& v, BinaryWriter& out) { write_atlas(value_as<Atlas>(v), out); };
  atlas.read = [](BinaryReader& in) -> ValuePtr { return read_atlas(in); };
  registry.add_type(std::move(atlas));

  registry.add_exporter(Atlas::kTypeName, ".obj",
                        "OBJ + MTL + image (png, or the atlas' image_format) + FILE_charts.png outline overlay",
                        [](const Value& v, const std::filesystem::path& p) { export_atlas_obj(value_as<Atlas>(v), p); });
  for (const char* ext : {".png", ".tif", ".tiff", ".exr"})
    registry.add_exporter(Atlas::kTypeName, ext, "the atlas image",
                          [](const Value& v, const std::filesystem::path& p) {
                            save_image(value_as<Atlas>(v).image, p.string());
                          });

  registry.add_node(make_atlas_spec());
  registry.add_node(make_apply_atlas_spec());
  registry.add_node(make_atlas_metrics_spec());
  registry.add_node(make_merge_charts_spec());
}

}  // namespace patina
