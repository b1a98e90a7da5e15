#include "nodes/image_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "framework/errors.h"

namespace patina {

Image load_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    throw IoError(path + ": cannot read image (" + OIIO::geterror() +
                  "); check the path and that the format is one OpenImageIO reads");
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    throw InvalidInput(path + ": empty image (" + std::to_string(spec.width) + "x" +
                       std::to_string(spec.height) + ")");
  }
  const int nc = spec.nchannels;
  std::vector<float> raw(std::size_t(spec.width) * spec.height * nc);
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, raw.data())) {
    std::string err = in->geterror();
    throw IoError(path + ": cannot decode image (" + err + ")");
  }
  in->close();
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = nc >= 4 ? 4 : 3;
  img.pixels.resize(std::size_t(img.width) * img.height * img.channels);
  const std::size_t n = std::size_t(img.width) * img.height;
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < img.channels; ++c) {
      const int src = nc >= 3 ? c : (c < 3 ? 0 : 1);  // grey (+alpha) expands to RGB(A)
      float v = raw[i * nc + std::min(src, nc - 1)];
      img.pixels[i * img.channels + c] = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    }
  }
  return img;
}

void save_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != std::size_t(image.width) * image.height * image.channels) {
    throw InvalidInput(path + ": refusing to write an empty or inconsistent image (" +
                       std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                       std::to_string(image.channels) + ")");
  }
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  OIIO::TypeDesc format = OIIO::TypeDesc::UINT8;
  if (ext == ".tif" || ext == ".tiff") format = OIIO::TypeDesc::UINT16;
  if (ext == ".exr") format = OIIO::TypeDesc::HALF;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    throw IoError(path + ": no image writer for extension '" + ext + "' (" + OIIO::geterror() +
                  "); use .png, .tif or .exr");
  }
  OIIO::ImageSpec spec(image.width, image.height, image.channels, format);
  if (!out->open(path, spec)) {
    std::string err = out->geterror();
    throw IoError(path + ": cannot open for writing (" + err + ")");
  }
  std::vector<float> clamped(image.pixels.size());
  for (std::size_t i = 0; i < clamped.size(); ++i) clamped[i] = std::clamp(image.pixels[i], 0.0f, 1.0f);
  if (!out->write_image(OIIO::TypeDesc::FLOAT, clamped.data())) {
    std::string err = out->geterror();
    throw IoError(path + ": cannot write image (" + err + ")");
  }
  out->close();
}

void sample_bilinear(const Image& image, double u, double v, UvWrap wrap, float* out) {
  const int w = image.width, h = image.height, nc = std::min(image.channels, 4);
  // continuous texel coordinates, texel centers at integers
  double x = u * w - 0.5;
  double y = (1.0 - v) * h - 0.5;
  if (!std::isfinite(x) || !std::isfinite(y)) x = y = 0;
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  auto index = [wrap](long long i, int n) {
    if (wrap == UvWrap::Repeat) {
      i %= n;
      if (i < 0) i += n;
      return int(i);
    }
    return int(std::clamp<long long>(i, 0, n - 1));
  };
  const long long ix = (long long)fx, iy = (long long)fy;
  const int x0 = index(ix, w), x1 = index(ix + 1, w);
  const int y0 = index(iy, h), y1 = index(iy + 1, h);
  for (int c = 0; c < nc; ++c) {
    const double a = image.at(x0, y0, c) * (1 - tx) + image.at(x1, y0, c) * tx;
    const double b = image.at(x0, y1, c) * (1 - tx) + image.at(x1, y1, c) * tx;
    out[c] = float(a * (1 - ty) + b * ty);
  }
}

}  // namespace patina
