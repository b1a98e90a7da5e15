#pragma once
//! Applying an edited atlas image back onto the model (report section 3.3, Fig 9): the
//! restorer retouches the atlas image in any paint program; `apply-atlas` reads it (any
//! format OpenImageIO reads, same size as the atlas) and produces the restored model: the
//! mesh with the atlas UVs and the edited image as its texture, per-vertex colors resampled
//! from it (mean of the bilinear samples at the vertex's corners), and a report of which
//! charts changed and by how much (texels, texture-plane area through the common scale,
//! surface area, largest and mean change).
//! Node `apply-atlas` (atlas: Atlas, image: File -> mesh: TriMesh, atlas: Atlas, changes: Metrics).
//! \throw InvalidInput when the image size differs from the atlas'.
#include <nlohmann/json.hpp>

#include "framework/node.h"
#include "framework/param_binding.h"
#include "nodes/paint/atlas.h"

namespace patina {

//! Defaults of `ApplyAtlasParams`; names, bounds and docs are its ParamBinding
//! (apply_atlas_params() below).
struct ApplyAtlasParams {
  double threshold = 1.5 / 255;  //!< per-channel change that counts as edited
  int threads = 0;               //!< 0 = all cores; does not change results
};

struct ApplyAtlasResult {
  TriMesh mesh;             //!< textured by the edited image, with vertex colors
  Atlas atlas;              //!< the atlas with the edited image
  nlohmann::json changes;   //!< see the header comment; "charts" lists changed charts only
};

ApplyAtlasResult apply_atlas(const Atlas& atlas, const Image& edited, const ApplyAtlasParams& p = {});

//! The TriMesh of an atlas (its points, faces and UVs) textured by `image`.
TriMesh atlas_mesh(const Atlas& atlas, const Image& image);

//! The parameters of `apply-atlas`: names, bounds, docs (the one declaration besides the
//! struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<ApplyAtlasParams>& apply_atlas_params();
NodeSpec make_apply_atlas_spec();

}  // namespace patina
