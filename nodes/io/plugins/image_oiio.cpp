// The image plugin: OpenImageIO behind the plain entry points of nodes/io/plugins/image_plugin.h.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "nodes/io/plugins/image_plugin.h"

#define PATINA_EXPORT __attribute__((visibility("default")))

extern "C" {

PATINA_EXPORT int patina_image_abi() { return kPatinaImagePluginAbi; }

PATINA_EXPORT int patina_image_load(const char* path_c, int* width, int* height, int* channels,
                                    std::vector<float>* pixels, std::string* error) {
  const std::string path(path_c);
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    *error = path + ": cannot read image (" + OIIO::geterror() +
             "); check the path and that the format is one OpenImageIO reads";
    return 1;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    *error = path + ": empty image (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ")";
    return 2;
  }
  if (std::uint64_t(spec.width) * std::uint64_t(spec.height) > kPatinaImageMaxPixels || spec.nchannels > 64) {
    *error = path + ": the image header declares " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
             "x" + std::to_string(spec.nchannels) + " values, more than Patina reads (" + std::to_string(kPatinaImageMaxPixels) +
             " pixels); the header is corrupt or the image must be scaled down";
    return 2;
  }
  const int nc = spec.nchannels;
  std::vector<float> raw(std::size_t(spec.width) * spec.height * nc);
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, raw.data())) {
    *error = path + ": cannot decode image (" + in->geterror() + ")";
    return 1;
  }
  in->close();
  *width = spec.width;
  *height = spec.height;
  *channels = nc >= 4 ? 4 : 3;
  const int oc = *channels;
  pixels->resize(std::size_t(spec.width) * spec.height * oc);
  const std::size_t n = std::size_t(spec.width) * spec.height;
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < oc; ++c) {
      const int src = nc >= 3 ? c : (c < 3 ? 0 : 1);  // grey (+alpha) expands to RGB(A)
      float v = raw[i * nc + std::min(src, nc - 1)];
      (*pixels)[i * oc + c] = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    }
  }
  return 0;
}

PATINA_EXPORT int patina_image_save(const char* path_c, int width, int height, int channels, const float* pixels,
                                    std::string* error) {
  const std::string path(path_c);
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  OIIO::TypeDesc format = OIIO::TypeDesc::UINT8;
  if (ext == ".tif" || ext == ".tiff") format = OIIO::TypeDesc::UINT16;
  if (ext == ".exr") format = OIIO::TypeDesc::HALF;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    *error = path + ": no image writer for extension '" + ext + "' (" + OIIO::geterror() + "); use .png, .tif or .exr";
    return 1;
  }
  OIIO::ImageSpec spec(width, height, channels, format);
  if (!out->open(path, spec)) {
    *error = path + ": cannot open for writing (" + out->geterror() + ")";
    return 1;
  }
  std::vector<float> clamped(pixels, pixels + std::size_t(width) * height * channels);
  for (auto& v : clamped) v = std::clamp(v, 0.0f, 1.0f);
  if (!out->write_image(OIIO::TypeDesc::FLOAT, clamped.data())) {
    *error = path + ": cannot write image (" + out->geterror() + ")";
    return 1;
  }
  out->close();
  return 0;
}
}
