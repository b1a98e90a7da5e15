#pragma once
//! The texture atlas of the paint-restoration path (report sections 2.3 and 3.3, Figs 2, 5,
//! 8, 9): charts = regions of the normal partition P_N, flattened along their height
//! direction (nodes/paint/chart_flatten.h), packed into one image at one common scale
//! (nodes/paint/chart_pack.h), with the input's colors or texture baked in (nodes/paint/bake.h).
//! The node `atlas` (mesh: TriMesh, partition: Partition -> atlas: Atlas).
//! Exporters: ".obj" writes OBJ + MTL + image side by side (PNG unless the atlas'
//! image_format says tif/exr), ".png" the chart-outline overlay alone.
//! \pre a triangle mesh and a partition of its faces.  \throw InvalidInput otherwise.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/geometry/types.h"
#include "nodes/io/image_io.h"
#include "nodes/paint/atlas_types.h"
#include "nodes/paint/chart_flatten.h"

namespace patina {

//! Defaults of `AtlasParams`; names, bounds, enum names and docs are its ParamBinding
//! (atlas_params() below).
struct AtlasParams {
  int width = 2048;              //!< image width, texels
  int height = 2048;             //!< image height, texels
  double texels_per_unit = 0;    //!< common scale; 0 = the largest that fits the image
  int padding = 4;               //!< gutter texels around each chart
  double min_cos = 0.25;         //!< (R1) faces with n.h below it split off
  ChartRelax relax = ChartRelax::Lscm;  //!< kept only where injective
  AtlasSource source = AtlasSource::Auto;  //!< what to bake: auto = texture, else vertex colors, else grey
  UvWrap wrap = UvWrap::Clamp;   //!< input UVs outside [0, 1]
  std::string image_format = "png";  //!< exported image
  int threads = 0;               //!< 0 = all cores; does not change results
};

//! Builds the atlas of `mesh` over the regions of `partition` and bakes its appearance.
Atlas make_atlas(const TriMesh& mesh, const Partition& partition, const AtlasParams& p = {});
//! Same, from plain arrays (no baking: a grey image); used by the metrics' naive baseline.
Atlas make_atlas_layout(const MeshArrays& mesh, const std::vector<int>& labels, const AtlasParams& p = {});

//! OBJ + MTL + image side by side: FILE.obj, FILE.mtl, FILE.<image_format> (or the
//! extension of `image_name` when given) and FILE_charts.png (the outline overlay).
//! `image` defaults to the atlas' own.
void export_atlas_obj(const Atlas& atlas, const std::filesystem::path& obj,
                      const Image* image = nullptr, const std::string& image_name = "");
//! Chart outlines (opaque lines on transparent RGBA), to keep as a layer in a paint program.
Image chart_overlay(const Atlas& atlas);

//! The parameters of `atlas`: names, bounds, enum names, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<AtlasParams>& atlas_params();
NodeSpec make_atlas_spec();

}  // namespace patina
