#include "nodes/image_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "framework/errors.h"
#include "framework/plugin.h"
#include "nodes/plugins/image_plugin.h"

namespace patina {

namespace {

struct ImagePlugin {
  PatinaImageLoadFn load;
  PatinaImageSaveFn save;
};

const ImagePlugin& plugin() {
  static const ImagePlugin p = [] {
    const std::string why = "reading and writing images (OpenImageIO)";
    auto abi = reinterpret_cast<PatinaImageAbiFn>(plugin_symbol("image_oiio", "patina_image_abi", why));
    if (abi() != kPatinaImagePluginAbi)
      throw IoError(why + ": libpatina_image_oiio.so is from another Patina version (ABI " +
                    std::to_string(abi()) + ", expected " + std::to_string(kPatinaImagePluginAbi) + "); rebuild it");
    return ImagePlugin{reinterpret_cast<PatinaImageLoadFn>(plugin_symbol("image_oiio", "patina_image_load", why)),
                       reinterpret_cast<PatinaImageSaveFn>(plugin_symbol("image_oiio", "patina_image_save", why))};
  }();
  return p;
}

[[noreturn]] void rethrow(int code, const std::string& message) {
  if (code == 2) throw InvalidInput(message);
  throw IoError(message);
}

}  // namespace

Image load_image(const std::string& path) {
  Image img;
  std::string error;
  if (int rc = plugin().load(path.c_str(), &img.width, &img.height, &img.channels, &img.pixels, &error))
    rethrow(rc, error);
  return img;
}

void save_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != std::size_t(image.width) * image.height * image.channels) {
    throw InvalidInput(path + ": refusing to write an empty or inconsistent image (" +
                       std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                       std::to_string(image.channels) + ")");
  }
  std::string error;
  if (int rc = plugin().save(path.c_str(), image.width, image.height, image.channels, image.pixels.data(), &error))
    rethrow(rc, error);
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
