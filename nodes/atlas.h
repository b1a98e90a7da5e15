#pragma once
//! The texture atlas of the paint-restoration path (report sections 2.3 and 3.3, Figs 2, 5,
//! 8, 9): charts = regions of the normal partition P_N, flattened along their height
//! direction (nodes/chart_flatten.h), packed into one image at one common scale
//! (nodes/chart_pack.h), with the input's colors or texture baked in (nodes/bake.h).
//! The node `atlas` (mesh: TriMesh, partition: Partition -> atlas: Atlas).
//! Exporters: ".obj" writes OBJ + MTL + image side by side (PNG unless the atlas'
//! image_format says tif/exr), ".png" the chart-outline overlay alone.
//! \pre a triangle mesh and a partition of its faces.  \throw InvalidInput otherwise.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "framework/node.h"
#include "nodes/chart_flatten.h"
#include "nodes/image_io.h"
#include "nodes/types.h"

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

struct AtlasParams {
  int width = 2048;              //!< image width, texels, [16, 16384]
  int height = 2048;             //!< image height, texels, [16, 16384]
  double texels_per_unit = 0;    //!< common scale; 0 = the largest that fits the image
  int padding = 4;               //!< gutter texels around each chart, [0, 64]
  double min_cos = 0.25;         //!< (R1) faces with n.h below it split off, (0, 1)
  ChartRelax relax = ChartRelax::Lscm;  //!< none | lscm (kept only where injective)
  AtlasSource source = AtlasSource::Auto;  //!< what to bake: auto = texture, else vertex colors, else grey
  UvWrap wrap = UvWrap::Clamp;   //!< input UVs outside [0, 1]: clamp | repeat
  std::string image_format = "png";  //!< png | tif | exr (exported image)
  int threads = 0;               //!< 0 = all cores; does not change results
};

//! Builds the atlas of `mesh` over the regions of `partition` and bakes its appearance.
Atlas make_atlas(const TriMesh& mesh, const Partition& partition, const AtlasParams& p = {});
//! Same, from plain arrays (no baking: a grey image); used by the metrics' naive baseline.
Atlas make_atlas_layout(const MeshArrays& mesh, const std::vector<int>& labels, const AtlasParams& p = {});

//! Cache serialization (versioned; read reproduces the value exactly).
void write_atlas(const Atlas& atlas, BinaryWriter& out);
std::shared_ptr<const Atlas> read_atlas(BinaryReader& in);
void write_image_binary(const Image& image, BinaryWriter& out);
Image read_image_binary(BinaryReader& in);

//! OBJ + MTL + image side by side: FILE.obj, FILE.mtl, FILE.<image_format> (or the
//! extension of `image_name` when given) and FILE_charts.png (the outline overlay).
//! `image` defaults to the atlas' own.
void export_atlas_obj(const Atlas& atlas, const std::filesystem::path& obj,
                      const Image* image = nullptr, const std::string& image_name = "");
//! Chart outlines (opaque lines on transparent RGBA), to keep as a layer in a paint program.
Image chart_overlay(const Atlas& atlas);

NodeSpec make_atlas_spec();

}  // namespace patina
