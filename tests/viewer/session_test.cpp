// The interactive window's state machine, driven offscreen (keys and clicks without an event loop).
#include <gtest/gtest.h>

#include <filesystem>

#include "framework/errors.h"
#include "tests/viewer/test_meshes.h"
#include "viewer/interactive.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/viewer.h"

namespace patina {
namespace {

namespace fs = std::filesystem;

std::vector<ViewItem> items() {
  auto grid = fixtures::grid_mesh(6);
  auto part = fixtures::block_partition(6, 3);
  return {{grid, nullptr, part, nullptr, "load.mesh"},
          {part, grid, nullptr, nullptr, "pn.partition"},
          {fixtures::multires(3), nullptr, nullptr, nullptr, "resample.surface"}};
}

ViewOptions opts() {
  ViewOptions o;
  o.width = 320;
  o.height = 240;
  o.view = "front";
  o.screenshot_dir = (fs::temp_directory_path() / "patina_viewer_session").string();
  fs::create_directories(o.screenshot_dir);
  return o;
}

TEST(Session, KeysMoveBetweenItemsAndModes) {
  viewer::Session s(items(), 0, opts(), /*offscreen=*/true);
  EXPECT_EQ(s.index(), 0u);
  EXPECT_EQ(s.mode(), "shaded");
  EXPECT_TRUE(s.key("c"));
  EXPECT_EQ(s.mode(), "normals");
  EXPECT_TRUE(s.key("c"));
  EXPECT_EQ(s.mode(), "regions");  // the item has a partition
  EXPECT_TRUE(s.key("c"));
  EXPECT_EQ(s.mode(), "shaded");   // wraps
  EXPECT_TRUE(s.key("n"));
  EXPECT_EQ(s.index(), 1u);
  EXPECT_EQ(s.mode(), "regions");
  EXPECT_TRUE(s.key("p"));
  EXPECT_TRUE(s.key("p"));
  EXPECT_EQ(s.index(), 2u);  // wraps backwards
  EXPECT_EQ(s.scene().level, 2);
  EXPECT_TRUE(s.key("l"));
  EXPECT_EQ(s.scene().level, 0);
  EXPECT_TRUE(s.key("w"));
  EXPECT_TRUE(s.options().wireframe);
  EXPECT_TRUE(s.key("e"));
  EXPECT_EQ(s.options().edges, "on");
  EXPECT_TRUE(s.key("h"));
  EXPECT_TRUE(s.help_visible());
  EXPECT_TRUE(s.key("h"));
  EXPECT_FALSE(s.help_visible());
  EXPECT_TRUE(s.key("r"));
  EXPECT_FALSE(s.key("x"));
}

TEST(Session, ScreenshotKeyWritesAPngOfTheWindow) {
  viewer::Session s(items(), 1, opts(), true);
  auto path = s.save_screenshot();
  EXPECT_TRUE(fs::exists(path)) << path;
  EXPECT_NE(path.find("pn.partition-regions-"), std::string::npos) << path;
  auto png = fixtures::read_png(path);
  EXPECT_EQ(png.width, 320);
  EXPECT_EQ(png.height, 240);
  EXPECT_NE(s.save_screenshot(), path);  // never overwrites
}

TEST(Session, ClickPicksAndDescribesTheFace) {
  viewer::Session s(items(), 1, opts(), true);
  int face = s.click(160, 120);  // window centre, bottom-left origin
  ASSERT_GE(face, 0);
  ASSERT_LT(face, 72);
  std::string info = s.scene().info->GetInput();
  EXPECT_NE(info.find("face " + std::to_string(face)), std::string::npos) << info;
  EXPECT_NE(info.find("region "), std::string::npos) << info;
  EXPECT_NE(info.find("faces 18"), std::string::npos) << info;  // the region's row
  EXPECT_EQ(s.click(1, 1), -1);
}

TEST(Session, ABadItemShowsItsErrorInsteadOfClosing) {
  auto list = items();
  list.push_back({std::make_shared<Partition>(*fixtures::block_partition(6, 3)), fixtures::grid_mesh(2), nullptr, nullptr,
                  "wrong.mesh"});
  viewer::Session s(list, 3, opts(), true);
  std::string info = s.scene().info->GetInput();
  EXPECT_NE(info.find("face labels but the mesh has 8 faces"), std::string::npos) << info;
  EXPECT_TRUE(s.key("n"));
  EXPECT_EQ(s.index(), 0u);
}

TEST(Session, ShowOffscreenRendersOnceAndChecksArguments) {
  auto o = opts();
  o.interactive = false;
  EXPECT_NO_THROW(show(items(), 2, o));
  EXPECT_THROW(show(items(), 3, o), InvalidInput);
  EXPECT_THROW(show({}, 0, o), InvalidInput);
}

}  // namespace
}  // namespace patina
