// Fuzz harness: image loading through the OpenImageIO plugin (nodes/io/image_io.cpp load_image:
// the PNG / JPEG header checks, then the decoder). The file is named .jpg when the input
// starts like a JPEG, else .png (OpenImageIO picks the decoder by content and extension).
#include "framework/errors.h"
#include "nodes/io/image_io.h"
#include "tests/fuzz/fuzz_target.h"

PATINA_FUZZ_TARGET(image) {
  const bool jpeg = size >= 2 && data[0] == 0xFF && data[1] == 0xD8;
  const auto file = patina::fuzz::write_scratch(jpeg ? "input.jpg" : "input.png",
                                                std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    (void)patina::load_image(file.string());
  } catch (const patina::Error&) {
  }
}
