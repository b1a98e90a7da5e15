#pragma once
//! edit: a reproducible shape edit of a multiresolution surface (report section 3.2, shape
//! restoration): control points of one level are displaced and the finer levels are rebuilt by
//! synthesis with the stored detail vectors, so the edit is smooth and the scanned detail rides
//! along. Two modes:
//!  - falloff: the chosen points (by id, or every point within a sphere with a smooth falloff)
//!    move by the displacement / normal offset times their weight;
//!  - variational: the chosen points are handles moved by a transform (translate, offset along
//!    their average normal, rotate and scale about their centroid); the rest of the region of
//!    interest follows by minimising the thin-plate energy (nodes/multires/edit_variational.h),
//!    and only the ROI's Catmull-Clark support is rebuilt.
//! Levels above the edited one are unchanged; the details of the edited level (if l >= 1)
//! are re-expressed so that the hierarchy stays consistent; the details of the finer levels
//! are unchanged.
//! \throw InvalidInput for an unknown vertex id, a level out of range, a bad radius, a handle
//! on a fixed point, a parameter of the other mode.
#include <vector>

#include <nlohmann/json.hpp>

#include "framework/param_binding.h"
#include "nodes/geometry/multires.h"
#include "nodes/multires/edit_variational.h"
#include "nodes/geometry/types.h"

namespace patina {

enum class EditMode { Falloff, Variational };

struct EditParams {
  EditMode mode = EditMode::Falloff;  // how the points around the chosen ones follow
  int level = 0;                      // level whose control points move, < L
  std::vector<int> vertices;          // ids of control points of `level`: moved fully (falloff), the handles (variational)
  Vec3 displacement{0, 0, 0};         // world units, added to every selected point (times its weight) / the handles
  double normal_offset = 0;           // world units along each point's unit normal (falloff) / the handles' average normal
  // variational only
  int roi_rings = 3;                  // ROI = handles + the points within this many edges of them
  std::vector<int> roi;               // explicit ROI ids (replaces roi_rings when not empty)
  std::vector<int> fixed;             // ids that never move; a handle among them is refused
  Vec3 rotate_axis{0, 0, 1};          // rotation of the handles about their centroid
  double rotate_deg = 0;              // degrees
  double scale = 1;                   // scale of the handles about their centroid, > 0
  bool use_sphere = false;            // also select every point within `radius` of `center`
  Vec3 center{0, 0, 0};               // sphere center (world units)
  double radius = 0;                  // sphere radius (world units), > 0 when use_sphere
  int threads = 0;                    // 0 = all cores; does not change results
};

struct EditResult {
  MultiresSurface surface;
  TriMesh before, after;  //!< finest level before and after, as triangle meshes
};

//! weight of a point at distance r from the sphere center: (1 - (r/R)^2)^3 for r < R, else 0
//! (smooth at the center, C2 at the rim)
double edit_falloff(double r, double radius);

EditResult edit_surface(const MultiresSurface& surface, const EditParams& p);

//! The parameters of the `edit` node: EditParams' own members, with the structured ones as a
//! graph writes them (turned into EditParams by edit_params_from()).
struct EditNodeParams : EditParams {
  nlohmann::json vertex_ids = nlohmann::json::array();                 // ids of control points of `level`
  nlohmann::json displacement_xyz = nlohmann::json::array({0, 0, 0});  // [dx, dy, dz]
  nlohmann::json center_xyz = nullptr;                                 // [x, y, z], or null = no sphere
  nlohmann::json roi_ids = nlohmann::json::array();                    // explicit ROI ids
  nlohmann::json fixed_ids = nlohmann::json::array();                  // fixed ids
  nlohmann::json rotate_axis_xyz = nlohmann::json::array({0, 0, 1});   // [x, y, z]
};

//! The node's parameters that edit_params_from() turns into `p` (for writing a graph).
EditNodeParams edit_node_params(const EditParams& p);

//! The transform of a variational edit's handles from its parameters.
EditTransform edit_transform(const EditParams& p);

//! The parameters of `edit`: names, bounds, docs (the one declaration besides the struct's
//! defaults), read from a ParamSet.
const ParamBinding<EditNodeParams>& edit_params();

//! EditParams from the node's parameters: the ids, displacement and sphere center checked
//! and converted (`use_sphere` when a center is given).
//! \throw InvalidInput naming the parameter and the bad value.
EditParams edit_params_from(const EditNodeParams& np);

}  // namespace patina
