#pragma once
//! The Atlas value (UVs, charts, baked image) and its cache serialization: what the paint
//! nodes pass between them. Building one is nodes/paint/atlas.h, baking into one
//! nodes/paint/bake.h; both depend on this header, not on each other.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "framework/binary.h"
#include "framework/value.h"
#include "nodes/geometry/types.h"

namespace patina {

//! A texture atlas: per-corner UVs in [0, 1] (u right, v up; v = 0 is the image's bottom
//! row), a chart per face, the baked image and the common scale. It carries the mesh's
//! positions and faces so it can be exported and applied on its own.
struct Atlas : TypedValue<Atlas> {
  static constexpr const char* kTypeName = "Atlas";
  std::vector<Vec3> points;               //!< #V, the mesh's vertices
  std::vector<std::array<int, 3>> faces;  //!< #F, vertex ids in stored order
  std::vector<Vec2> corner_uvs;           //!< 3 #F, uv[3 f + k] for the k-th vertex of face f
  std::vector<int> face_chart;            //!< #F chart id
  struct Chart {
    int region = -1;         //!< partition region it comes from
    Vec3 normal{0, 0, 1};    //!< height direction h
    int faces = 0;
    double area_3d = 0;      //!< surface area, model units^2
    double area_uv = 0;      //!< layout area, texels^2
    int x = 0, y = 0, w = 0, h = 0;  //!< packed rectangle in texels (y up), padding included
    double angle = 0;        //!< rotation applied when packing, radians
    bool relaxed = false;    //!< LSCM layout (else the orthographic projection)
  };
  std::vector<Chart> charts;
  Image image;                   //!< width x height, baked appearance
  double texels_per_unit = 0;    //!< common scale: texels per model unit
  int padding = 0;               //!< texels kept free around charts
  std::string image_format = "png";  //!< extension of the exported image: png | tif | exr
  double min_cos = 0.25;         //!< fold threshold it was built with (for baselines)
  bool relax = true;             //!< LSCM relaxation requested when built

  int width() const { return image.width; }
  int height() const { return image.height; }
  //! (u, v) -> continuous pixel coordinates (x right, y down, texel centers at +0.5)
  Vec2 to_pixel(const Vec2& uv) const { return Vec2(uv[0] * image.width, (1.0 - uv[1]) * image.height); }
};

enum class AtlasSource { Auto, Texture, VertexColors, None };

//! Cache serialization (versioned; read reproduces the value exactly).
void write_atlas(const Atlas& atlas, BinaryWriter& out);
std::shared_ptr<const Atlas> read_atlas(BinaryReader& in);
void write_image_binary(const Image& image, BinaryWriter& out);
Image read_image_binary(BinaryReader& in);

}  // namespace patina
