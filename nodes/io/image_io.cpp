#include "nodes/io/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string_view>

#include "framework/errors.h"
#include "framework/plugin.h"
#include "nodes/io/plugins/image_plugin.h"

namespace patina {

namespace fs = std::filesystem;
static_assert(kMaxImagePixels == kPatinaImageMaxPixels);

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

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

[[noreturn]] void bad_image(const std::string& path, const std::string& what) {
  throw InvalidInput(path + ": " + what);
}

void check_pixel_count(const std::string& path, const char* format, std::uint64_t w, std::uint64_t h) {
  if (w == 0 || h == 0)
    bad_image(path, std::string(format) + " header declares an empty image (" + std::to_string(w) + "x" +
                        std::to_string(h) + "); the file is corrupt");
  if (w * h > kMaxImagePixels)
    bad_image(path, std::string(format) + " header declares " + std::to_string(w) + "x" + std::to_string(h) +
                        " pixels, more than Patina reads (" + std::to_string(kMaxImagePixels) +
                        " pixels, 16384x16384); the header is corrupt or the image must be scaled down");
}

//! PNG: signature, IHDR first with its fixed length, and a size the compressed data can hold
//! (deflate expands at most about 1032:1).
void check_png(const std::string& path, std::string_view head, std::uint64_t file_size) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto* u = reinterpret_cast<const unsigned char*>(head.data());
  if (head.size() < 33 || std::memcmp(u, kSig, 8) != 0)
    bad_image(path, "not a PNG file (bad signature, or shorter than a PNG header: " + std::to_string(file_size) +
                        " bytes); check the file or its extension");
  if (be32(u + 8) != 13 || std::memcmp(u + 12, "IHDR", 4) != 0)
    bad_image(path, "PNG without an IHDR header chunk after the signature; the file is corrupt");
  const std::uint64_t w = be32(u + 16), h = be32(u + 20);
  const int depth = u[24], type = u[25];
  check_pixel_count(path, "PNG", w, h);
  int channels = 0;
  switch (type) {
    case 0: channels = 1; break;
    case 2: channels = 3; break;
    case 3: channels = 1; break;
    case 4: channels = 2; break;
    case 6: channels = 4; break;
    default: bad_image(path, "PNG color type " + std::to_string(type) + " does not exist; the file is corrupt");
  }
  if (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16)
    bad_image(path, "PNG bit depth " + std::to_string(depth) + " does not exist; the file is corrupt");
  const std::uint64_t raw = w * h * std::uint64_t(channels) * std::uint64_t(depth) / 8;
  if (raw / 1100 > file_size)
    bad_image(path, "PNG header declares " + std::to_string(w) + "x" + std::to_string(h) + " pixels, but its " +
                        std::to_string(file_size) +
                        " bytes cannot hold that much compressed data; the file is truncated or its header corrupt");
}

//! JPEG: SOI, then the segments up to the first start-of-frame, whose size must be one the
//! file can hold: Huffman-coded scans spend at least one bit per 8x8 block.
void check_jpeg(const std::string& path, std::ifstream& in, std::uint64_t file_size) {
  auto read_at = [&](std::uint64_t pos, unsigned char* buf, std::size_t n) {
    if (pos + n > file_size) return false;
    in.clear();
    in.seekg(std::streamoff(pos));
    in.read(reinterpret_cast<char*>(buf), std::streamsize(n));
    return bool(in);
  };
  unsigned char u[9];
  if (!read_at(0, u, 2) || u[0] != 0xFF || u[1] != 0xD8)
    bad_image(path, "not a JPEG file (no start-of-image marker FF D8); check the file or its extension");
  std::uint64_t pos = 2;
  for (int segments = 0;; ++segments) {
    if (!read_at(pos, u, 4))
      bad_image(path, "JPEG ends at byte " + std::to_string(pos) + " before its frame header (SOF); the file is truncated");
    if (u[0] != 0xFF)
      bad_image(path, "JPEG segment marker expected at byte " + std::to_string(pos) + "; the file is corrupt");
    if (u[1] == 0xFF) {  // a fill byte
      ++pos;
      continue;
    }
    const int marker = u[1];
    const std::uint64_t len = (std::uint64_t(u[2]) << 8) | u[3];
    if (marker == 0xD9 || marker == 0xDA)
      bad_image(path, "JPEG has no frame header (SOF) before its image data; the file is corrupt");
    if (len < 2 || pos + 2 + len > file_size)
      bad_image(path, "JPEG segment at byte " + std::to_string(pos) + " claims " + std::to_string(len) +
                          " bytes, past the end of the file; the file is truncated");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (len < 8 || !read_at(pos, u, 9)) bad_image(path, "JPEG frame header too short; the file is corrupt");
      const std::uint64_t h = (std::uint64_t(u[5]) << 8) | u[6];
      const std::uint64_t w = (std::uint64_t(u[7]) << 8) | u[8];
      check_pixel_count(path, "JPEG", w, h);
      const bool huffman = marker <= 0xC3 || (marker >= 0xC5 && marker <= 0xC7);
      const std::uint64_t blocks = ((w + 7) / 8) * ((h + 7) / 8);
      if (huffman && blocks / 8 > file_size)
        bad_image(path, "JPEG header declares " + std::to_string(w) + "x" + std::to_string(h) + " pixels, but its " +
                            std::to_string(file_size) +
                            " bytes cannot hold that many coded blocks; the file is truncated or its header corrupt");
      return;
    }
    pos += 2 + len;
  }
}

//! Checks what the decoders would trust, before they see the file: the magic bytes of PNG and
//! JPEG files and the image size their headers declare (the decoders allocate the whole image
//! from the header and decode a truncated body into it).
void check_image_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;  // the plugin's "cannot read" names the path
  if (!fs::is_regular_file(path, ec))
    throw InvalidInput(path + ": not a regular file (a folder, device or pipe); give an image file");
  const std::uint64_t size = fs::file_size(path, ec);
  if (ec) return;
  std::ifstream in(path, std::ios::binary);
  std::string head(64, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const bool png_magic = head.size() >= 4 && head.compare(0, 4, "\x89PNG") == 0;
  const bool jpeg_magic =
      head.size() >= 2 && static_cast<unsigned char>(head[0]) == 0xFF && static_cast<unsigned char>(head[1]) == 0xD8;
  if (png_magic || (ext == ".png" && !jpeg_magic)) check_png(path, head, size);
  else if (jpeg_magic || ext == ".jpg" || ext == ".jpeg") check_jpeg(path, in, size);
}

}  // namespace

Image load_image(const std::string& path) {
  check_image_file(path);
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
