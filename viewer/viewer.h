#pragma once
//! The VTK viewer, offscreen renderer and .vtp exporter of any intermediate (docs/viewer.md,
//! docs/architecture.md, "Viewer"). This header has no VTK in it: the `patina` CLI includes it and links
//! `patina_viewer`; VTK stays private to viewer/*.cpp.
//!
//! A `ViewItem` is one value to look at plus the context it needs: values without geometry of
//! their own (Partition, FaceField, Generators-over-a-mesh, Constraints) are drawn on the
//! `mesh` they belong to; a `partition` lets a pick report a face's region and its row of the
//! region table; `companion` is drawn beside the value (an edit's `before` next to `after`).
//! Rendering throws `InvalidInput` when a value needs a mesh it was not given, or has a type
//! the viewer does not know (File, Metrics, ...; `is_viewable` says which are drawn).
#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "framework/registry.h"
#include "framework/value.h"
#include "nodes/geometry/types.h"

namespace patina {

struct ViewItem {
  ValuePtr value;                              //!< what is shown (any registered type)
  std::shared_ptr<const TriMesh> mesh;         //!< the input mesh, for values without geometry
  std::shared_ptr<const Partition> partition;  //!< optional, for region info when picking
  ValuePtr companion;                          //!< optional, drawn beside `value` (edit before)
  std::string label;                           //!< "node.port"; titles and file names
};

struct ViewOptions {
  //! "" = the value type's default; else one of `color_modes(item)` (e.g. "regions",
  //! "normals", "shape", "valence", "error", "texture", "shaded"); unknown -> InvalidInput
  std::string color_mode;
  int width = 1200, height = 900;  //!< pixels, [16, 8192]
  std::string view = "iso";        //!< front|back|left|right|top|bottom|iso (front looks down -Z)
  bool interactive = true;         //!< show(): open a window; false renders offscreen once
  std::string edges = "auto";      //!< auto|on|off; auto draws edges when faces are large on screen
  bool wireframe = false;          //!< surfaces as wireframe
  bool lighting = true;            //!< false: unlit, the exact palette colors (tests, color picking)
  bool scalar_bar = true;          //!< scalar bar for continuous color modes
  bool title = true;               //!< the item's label in a corner
  int level = -1;                  //!< MultiresSurface level, -1 = finest, 0 = M_H0
  double shape_max = 2.0;          //!< shape number drawn fully red, > 1 (1 = square = green)
  double error_max = 0;            //!< error drawn fully red; 0 = the field's maximum
  int multisamples = 4;             //!< MSAA samples, [0, 16]; 0 = no anti-aliasing
  std::string screenshot_dir = ".";  //!< where the interactive 's' key writes PNGs
};

//! true when the viewer can draw this item (geometry, or context it needs is present)
bool is_viewable(const ViewItem& item);
//! the color modes of this item, the default first
std::vector<std::string> color_modes(const ViewItem& item);

//! Interactive window over items[start]: n/p next/previous item, c cycle color mode, w
//! wireframe, e edges, l next subdivision level, s screenshot, r reset camera, h help, q quit;
//! a click (without drag) on a face prints and shows its id, region and the region's row.
//! With options.interactive == false it renders items[start] offscreen once and returns.
void show(const std::vector<ViewItem>& items, std::size_t start, const ViewOptions& options);

//! Offscreen render to a PNG of options.width x options.height (needs an X server: run under
//! `xvfb-run -a` on headless machines). \throw InvalidInput, IoError
void screenshot(const ViewItem& item, const ViewOptions& options, const std::string& png_path);

//! One PNG per viewable item in `dir` (created), named `<label>.png` with characters outside
//! [A-Za-z0-9._-] replaced by '_' (`item<i>.png` when the label is empty; a repeated name gets
//! `-2`, `-3`, ...). Items that are not viewable are skipped. Returns the written paths in order.
std::vector<std::filesystem::path> render_all(const std::vector<ViewItem>& items,
                                              const std::filesystem::path& dir,
                                              const ViewOptions& options);

//! Renders offscreen as `screenshot` does and picks the pixel (px, py), origin at the TOP-left
//! of the image (as in the PNG). Returns the id of the face of the item's main surface under
//! it (TriMesh/context-mesh face, QuadMesh quad, MultiresSurface quad of the shown level,
//! PolyMesh coarse face), or -1 when the pixel shows no face.
int pick_face(const ViewItem& item, const ViewOptions& options, int px, int py);
//! many picks on one render: faces[i] under pixels[i] = {px, py}
std::vector<int> pick_faces(const ViewItem& item, const ViewOptions& options,
                            const std::vector<std::array<int, 2>>& pixels);

//! What a pick of `face` shows: the face id, its region and the region's row of the region
//! table (when the item has a partition), and per-type fields (shape number, coarse face, ...).
std::string describe_face(const ViewItem& item, const ViewOptions& options, int face);

class EditSession;
//! The interactive editor of `patina edit` (viewer/edit_window.h, docs/editing.md): the finest
//! level shaded, the control net over it; click to pick handles, drag to move them. Returns when
//! the window is closed; the session holds the steps.
void edit_interactively(EditSession& session, const ViewOptions& options);

//! Writes the item as VTK XML PolyData with all its fields (docs/viewer.md lists them).
//! Values without geometry use item.mesh. \throw InvalidInput (no geometry), IoError
struct VtpOptions {
  int level = -1;  //!< MultiresSurface level, -1 = finest
};
void export_vtp(const ViewItem& item, const std::filesystem::path& path, const VtpOptions& options = {});

//! Registers ".vtp" exporters for the types that carry their own geometry: TriMesh,
//! Generators (points), PolyMesh (straight coarse edges), QuadMesh, MultiresSurface (finest).
//! Partition, FaceField and Constraints need a mesh: export those with `export_vtp`.
void register_viewer_exporters(Registry& registry);

}  // namespace patina
