#pragma once
// The helpers the mesh IO files share (mesh_io.cpp: reading; mesh_repair.cpp: validation and
// repair into a TriMesh; mesh_write.cpp: writing). Internal to nodes/io: included only by them,
// after OpenMesh's IO headers.
#include <OpenMesh/Core/System/omstream.hh>

#include <array>
#include <cctype>
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <string>

#include "nodes/io/mesh_io.h"

namespace patina::mesh_io_detail {

inline std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline std::string extension_of(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string());
}

inline std::string fmt_vec(const Vec3& p) {
  std::ostringstream os;
  os.precision(9);
  os << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return os.str();
}

inline std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

inline std::string tri_vertices(const std::array<int, 3>& v) {
  return std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]);
}

//! Silences OpenMesh's log streams for the lifetime of the object (its readers print warnings
//! for things we report ourselves, with better messages), and holds a process-wide lock: the
//! streams are global and OpenMesh's reader/writer singletons keep per-call state (the OBJ
//! reader's path and materials), while the executor runs independent nodes concurrently.
class QuietOpenMesh {
 public:
  QuietOpenMesh()
      : lock_(mutex()), err_(omerr().is_enabled()), log_(omlog().is_enabled()), out_(omout().is_enabled()) {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~QuietOpenMesh() {
    if (err_) omerr().enable();
    if (log_) omlog().enable();
    if (out_) omout().enable();
  }

  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  bool err_, log_, out_;
};

}  // namespace patina::mesh_io_detail
