#pragma once
//! One fuzz harness per untrusted input (tests/fuzz/fuzz_*.cpp). A harness is written once as
//! `PATINA_FUZZ_TARGET(name) { ... data, size ... }` and built two ways:
//!  - with PATINA_FUZZ_LIBFUZZER (CMake option PATINA_FUZZ, clang): the body becomes
//!    LLVMFuzzerTestOneInput of its own libFuzzer executable fuzz_<name> (scripts/fuzz.sh);
//!  - otherwise: the body is registered by name, and tests/fuzz/fuzz_replay_test.cpp replays
//!    tests/fuzz/corpus/<name>/ and tests/fuzz/regressions/<name>/ through it in the suite.
//! A body lets Patina's own errors (patina::Error: the clear messages bad input must get) end
//! an input; any other exception, crash, hang or runaway allocation is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace patina::fuzz {

using TargetFn = void (*)(const std::uint8_t* data, std::size_t size);

//! name -> harness, filled by PATINA_FUZZ_TARGET in the replay build
inline std::map<std::string, TargetFn>& targets() {
  static std::map<std::string, TargetFn> t;
  return t;
}
struct Register {
  Register(const char* name, TargetFn fn) { targets()[name] = fn; }
};

//! A scratch folder private to this process (in /dev/shm when there is one: harnesses write
//! each input to a file, because the readers under test take paths).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec) ? std::filesystem::path("/dev/shm")
                                                                                : std::filesystem::temp_directory_path();
    auto d = base / ("patina_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

//! Writes bytes to scratch_dir()/name (replacing it) and returns the path.
std::filesystem::path write_scratch(const std::string& name, std::string_view bytes);

}  // namespace patina::fuzz
namespace patina {
class Registry;
}
namespace patina::fuzz {

//! The registry the graph and cache harnesses load against: every value type with a cache
//! reader except Atlas and ErrorField, and the io nodes (load-mesh, save-mesh, smooth-normals,
//! load-multires). The graph loader is the same code for every node type; the subset keeps
//! the instrumented build to the readers (CMakeLists.txt, patina_fuzz_readers).
const Registry& registry();

}  // namespace patina::fuzz

#ifdef PATINA_FUZZ_LIBFUZZER
#define PATINA_FUZZ_TARGET(name)                                                        \
  static void patina_fuzz_body(const std::uint8_t* data, std::size_t size);            \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    patina_fuzz_body(data, size);                                                       \
    return 0;                                                                           \
  }                                                                                     \
  static void patina_fuzz_body(const std::uint8_t* data, std::size_t size)
#else
#define PATINA_FUZZ_TARGET(name)                                                               \
  static void patina_fuzz_##name(const std::uint8_t* data, std::size_t size);                 \
  static const ::patina::fuzz::Register patina_fuzz_register_##name(#name, patina_fuzz_##name); \
  static void patina_fuzz_##name(const std::uint8_t* data, std::size_t size)
#endif
