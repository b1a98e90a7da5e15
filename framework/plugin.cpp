#include "framework/plugin.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>

#include "framework/errors.h"

namespace fs = std::filesystem;

namespace patina {

std::vector<fs::path> plugin_search_path() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("PATINA_PLUGIN_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path());
    dirs.push_back(exe.parent_path().parent_path() / "lib" / "patina");
  }
  // a shared library holding this code (the Python module): the folder of that library
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&plugin_search_path), &info) && info.dli_fname) {
    fs::path lib = fs::absolute(info.dli_fname, ec).parent_path();
    if (!ec && std::find(dirs.begin(), dirs.end(), lib) == dirs.end()) dirs.push_back(lib);
  }
  return dirs;
}

void* plugin_symbol(const std::string& name, const char* symbol, const std::string& purpose) {
  static std::mutex mutex;
  static std::map<std::string, void*> handles;
  std::lock_guard lock(mutex);
  void*& handle = handles[name];
  const std::string file = "libpatina_" + name + ".so";
  std::string tried, reasons;
  if (!handle) {
    for (const auto& dir : plugin_search_path()) {
      const fs::path p = dir / file;
      tried += (tried.empty() ? "" : ", ") + dir.string();
      std::error_code ec;
      if (!fs::exists(p, ec)) continue;
      handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
      const char* why = dlerror();
      reasons += std::string("; ") + p.string() + ": " + (why ? why : "unknown error");
    }
  }
  if (!handle) {
    handles.erase(name);
    throw IoError(purpose + " needs the plugin " + file + ", which was not found or did not load (searched " +
                  tried + reasons + "); rebuild Patina (scripts/build.sh) or set PATINA_PLUGIN_DIR to the folder "
                  "holding it");
  }
  dlerror();
  void* sym = dlsym(handle, symbol);
  if (!sym) {
    const char* why = dlerror();
    throw IoError(purpose + ": plugin " + file + " has no entry point " + symbol + " (" + (why ? why : "") +
                  "); it is from another Patina version, rebuild it");
  }
  return sym;
}

}  // namespace patina
