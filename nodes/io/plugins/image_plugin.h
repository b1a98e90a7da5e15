#pragma once
//! The entry points of the image plugin (libpatina_image_oiio.so, OpenImageIO inside), loaded
//! by nodes/io/image_io.cpp on the first image read or write (framework/plugin.h says why).
//! Plain types only: the plugin links OpenImageIO and nothing of Patina.
//! Each returns 0 on success, else 1 (file cannot be read or written: IoError) or
//! 2 (bad image data: InvalidInput), with the message in *error.
#include <string>
#include <vector>

extern "C" {

//! Bumped whenever a signature below changes.
constexpr int kPatinaImagePluginAbi = 1;
using PatinaImageAbiFn = int (*)();

//! The largest image the plugin decodes (kMaxImagePixels of nodes/io/image_io.h).
constexpr unsigned long long kPatinaImageMaxPixels = 16384ull * 16384ull;

//! Reads any format OpenImageIO reads as float RGB or RGBA in [0, 1], rows top first.
using PatinaImageLoadFn = int (*)(const char* path, int* width, int* height, int* channels,
                                  std::vector<float>* pixels, std::string* error);

//! Writes by extension: .png / .jpg 8-bit, .tif / .tiff 16-bit, .exr half float.
using PatinaImageSaveFn = int (*)(const char* path, int width, int height, int channels, const float* pixels,
                                  std::string* error);
}
