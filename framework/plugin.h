#pragma once
//! Optional libraries loaded on first use (dlopen), so that commands which do not need them
//! start fast. OpenImageIO alone pulls about 250 shared libraries into a process, which costs
//! about half a second at every start; a warm `patina run` takes about as long. Plugins are
//! small MODULE libraries built next to the executables (`libpatina_<name>.so`).
//!
//! Search order: $PATINA_PLUGIN_DIR, the directory of the running executable, then
//! `<exe dir>/../lib/patina` (an installed layout).
#include <filesystem>
#include <string>
#include <vector>

namespace patina {

//! The folders searched for plugins, in order: $PATINA_PLUGIN_DIR, the program's folder and
//! ../lib/patina beside it, and the folder of a shared library holding this code (the Python module).
std::vector<std::filesystem::path> plugin_search_path();

//! Address of `symbol` in plugin `name` (file `libpatina_<name>.so`), loading it once per
//! process (thread-safe). `purpose` names what needs it, for the error message.
//! \throw IoError naming the folders searched and the loader's reason.
void* plugin_symbol(const std::string& name, const char* symbol, const std::string& purpose);

}  // namespace patina
