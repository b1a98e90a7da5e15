#pragma once
//! Reading and writing `Image` values through OpenImageIO (any format it reads; PNG, TIFF,
//! EXR, ... by extension when writing). Values are floats in [0, 1], rows top first.
//! Also: the texture samplers shared by bake, apply-atlas and the metrics. (nodes/io/mesh_io.h
//! has an 8-bit-only read_image/write_image pair of the io module; these names differ so
//! both link.)
//! \throw IoError when a file cannot be read or written, with the path and OIIO's reason.
#include <cstdint>
#include <string>

#include "nodes/geometry/types.h"

namespace patina {

//! The largest image Patina reads: 16384 x 16384 pixels (a 16K texture; 3 GB as float RGB).
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t(16384) * 16384;

//! Reads an image as float RGB / RGBA (grey is expanded to RGB; extra channels dropped).
//! PNG and JPEG files are checked first by their magic bytes and the size their header
//! declares (at most kMaxImagePixels, and no more than the file's bytes can encode);
//! \throw InvalidInput for those, for an empty image, or for one larger than kMaxImagePixels.
Image load_image(const std::string& path);

//! Writes by extension: .png / .jpg 8-bit, .tif / .tiff 16-bit, .exr half float.
//! Values are clamped to [0, 1] for the integer formats.
void save_image(const Image& image, const std::string& path);

//! What a sampler does with (u, v) outside [0, 1].
enum class UvWrap { Clamp, Repeat };

//! Bilinear sample at texture coordinates (u right, v up; OBJ convention: v = 0 is the
//! bottom row, the image's last row). Texel centers sit at ((x + 0.5) / W, 1 - (y + 0.5) / H).
//! Writes `image.channels` values (at most 4) into out.
void sample_bilinear(const Image& image, double u, double v, UvWrap wrap, float* out);

}  // namespace patina
