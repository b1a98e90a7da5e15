// framework/plugin: a missing plugin or entry point is a clear error, never a crash.
#include <gtest/gtest.h>

#include "framework/errors.h"
#include "framework/plugin.h"

namespace {

TEST(Plugin, MissingPluginNamesTheFileAndTheFoldersSearched) {
  try {
    patina::plugin_symbol("no_such_plugin", "entry", "testing plugins");
    FAIL() << "expected IoError";
  } catch (const patina::IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("testing plugins"), std::string::npos) << m;
    EXPECT_NE(m.find("libpatina_no_such_plugin.so"), std::string::npos) << m;
    EXPECT_NE(m.find("PATINA_PLUGIN_DIR"), std::string::npos) << m;
    EXPECT_NE(m.find(patina::plugin_search_path().front().string()), std::string::npos) << m;
  }
}

TEST(Plugin, ImagePluginIsFoundNextToTheExecutableAndHasItsEntryPoints) {
  EXPECT_NE(patina::plugin_symbol("image_oiio", "patina_image_load", "test"), nullptr);
  try {
    patina::plugin_symbol("image_oiio", "no_such_entry", "testing plugins");
    FAIL() << "expected IoError";
  } catch (const patina::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no entry point no_such_entry"), std::string::npos) << e.what();
  }
}

}  // namespace
