#pragma once
//! The multiresolution Catmull-Clark surface of the shape path (report section 3.4):
//! control meshes M_H0 .. M_H(L-1), each the Catmull-Clark refinement of the one above
//! plus detail vectors stored in local frames. The resample stage (nodes/multires/) owns everything
//! beyond the fields below; other modules (metrics, viewer) read only these.
#include <array>
#include <string>
#include <vector>

#include "nodes/geometry/types.h"

namespace patina {

struct MultiresSurface : TypedValue<MultiresSurface> {
  static constexpr const char* kTypeName = "MultiresSurface";
  struct Level {
    std::vector<Vec3> points;               //!< control points of this level
    std::vector<std::array<int, 4>> faces;  //!< quads, counter-clockwise seen from outside
  };
  std::vector<Level> levels;  //!< levels[0] = M_H0, levels.back() = finest (lies on the input)
  //! details[l] for l >= 1: per vertex of level l, the detail vector in the local frame
  //! (tangent u, tangent v, normal) of the refined level l-1; details[0] is empty
  std::vector<std::vector<Vec3>> details;
  std::vector<std::array<int, 2>> creases;  //!< level-0 sharp edges (vertex id pairs)
  std::vector<Vec3> finest_colors;          //!< empty or per finest-level vertex
  // --- added by the resample module ---
  //! empty, or per level the per-vertex colors (RGB in [0,1]); level_colors.back() ==
  //! finest_colors. Coarser levels take the color of their vertex's finest descendant.
  std::vector<std::vector<Vec3>> level_colors;
  //! empty, or per level the per-vertex texture coordinates of the input (barycentric at each
  //! finest vertex's input location; coarser levels take their vertex child's, like colors)
  std::vector<std::vector<Vec2>> level_uvs;
  //! empty, or per finest-level quad the diagonal it is split along into triangles: 0 = q0-q2,
  //! 1 = q1-q3 (resample picks the one that lies nearer the input; docs/resample.md, "Finest
  //! triangles"). Empty: split_quads' rule (the shorter diagonal).
  std::vector<std::uint8_t> finest_split;
};

//! The triangles of level `level` with the given vertex positions (its points, or its limit
//! positions): quad i gives triangles 2i and 2i+1, along `finest_split` on the finest level
//! when that is set, else by split_quads (nodes/metrics/mesh_measures.h).
std::vector<std::array<int, 3>> level_triangles(const MultiresSurface& s, int level, const std::vector<Vec3>& points);

//! Registers MultiresSurface (cache serialization) and its exporters: `.obj` (the finest
//! level, plus every level as `<stem>.L<l>.obj` beside it, creases as `t crease` lines),
//! `.ply` (the finest level as triangles, plus `<stem>.limit.ply`: OpenSubdiv's limit
//! surface at the finest vertices) and `.pmr` (the whole hierarchy, read back by read_pmr).
void register_multires_type(Registry& registry);

//! The hierarchy file (docs/resample.md, "The .pmr file"). 	hrow IoError on failure.
void write_pmr(const MultiresSurface& s, const std::string& path);
MultiresSurface read_pmr(const std::string& path);
//! One level as an OBJ quad mesh; sharp edges as `t crease 2/1 a b/10` lines (OpenSubdiv's
//! shape format, 0-based vertex ids) and `# crease a b` comments.
void write_level_obj(const MultiresSurface& s, int level, const std::string& path);
//! the finest level (or its limit surface) as a triangle PLY with vertex colors if present
void write_finest_ply(const MultiresSurface& s, const std::string& path, bool limit);

}  // namespace patina
