#include "framework/registry.h"
#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/geometry/types.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/viewer.h"

namespace patina {

void register_viewer_exporters(Registry& registry) {
  auto plain = [](const char* type) {
    return [type](const Value& v, const std::filesystem::path& path) {
      // the registry hands the exporter the value alone; ViewItem does not own it
      ViewItem item;
      item.value = ValuePtr(&v, [](const Value*) {});
      item.label = type;
      export_vtp(item, path);
    };
  };
  registry.add_exporter(TriMesh::kTypeName, ".vtp",
                        "VTK PolyData: triangles; cell face_normal [, corner_uv]; point color [, uv]",
                        plain(TriMesh::kTypeName));
  registry.add_exporter(Generators::kTypeName, ".vtp", "VTK PolyData: one vertex per seed; point face, region",
                        plain(Generators::kTypeName));
  registry.add_exporter(PolyMesh::kTypeName, ".vtp",
                        "VTK PolyData: coarse edges as lines (straight), coarse faces as polygons; cell kind, "
                        "index, region, sharp, boundary; point input_vertex",
                        plain(PolyMesh::kTypeName));
  registry.add_exporter(QuadMesh::kTypeName, ".vtp",
                        "VTK PolyData: quads; cell shape_number, coarse_face; point valence; field creases",
                        plain(QuadMesh::kTypeName));
  registry.add_exporter(MultiresSurface::kTypeName, ".vtp",
                        "VTK PolyData: the finest level's quads; cell shape_number; point detail [, color]",
                        plain(MultiresSurface::kTypeName));
  registry.add_exporter(ErrorField::kTypeName, ".vtp",
                        "VTK PolyData: triangles; point error [, error_pct_diag]; field normalizer",
                        plain(ErrorField::kTypeName));
  registry.add_exporter(Atlas::kTypeName, ".vtp",
                        "VTK PolyData: triangles; cell corner_uv, chart; field chart table",
                        plain(Atlas::kTypeName));
}

}  // namespace patina
