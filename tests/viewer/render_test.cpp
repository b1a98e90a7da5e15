// Offscreen renders of every view (run under `xvfb-run -a`): size, non-blank, region colors,
// shape-number colors, picking through the API, rejections.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "framework/errors.h"
#include "tests/viewer/test_meshes.h"
#include "nodes/metrics/metrics.h"
#include "nodes/paint/atlas.h"
#include "viewer/palette.h"
#include "viewer/viewer.h"

namespace patina {
namespace {

namespace fs = std::filesystem;
using fixtures::Png;

fs::path out_dir() {
  auto d = fs::temp_directory_path() / "patina_viewer_test";
  fs::create_directories(d);
  return d;
}

ViewOptions small(int w = 320, int h = 240) {
  ViewOptions o;
  o.width = w;
  o.height = h;
  o.interactive = false;
  return o;
}

Png render(const ViewItem& item, const ViewOptions& o, const std::string& name) {
  auto path = out_dir() / (name + ".png");
  screenshot(item, o, path.string());
  return fixtures::read_png(path.string());
}

// pixels that differ from their row's background (leftmost pixel) by more than 30 in a channel
double foreground_fraction(const Png& p) {
  std::size_t n = 0;
  for (int y = 0; y < p.height; ++y) {
    const unsigned char* bg = p.at(0, y);
    for (int x = 0; x < p.width; ++x) {
      const unsigned char* c = p.at(x, y);
      if (std::abs(c[0] - bg[0]) > 30 || std::abs(c[1] - bg[1]) > 30 || std::abs(c[2] - bg[2]) > 30) ++n;
    }
  }
  return double(n) / (double(p.width) * p.height);
}

std::vector<ViewItem> all_items() {
  auto grid = fixtures::grid_mesh(12, 1.0);
  auto part = fixtures::block_partition(12, 4);
  auto colored = std::make_shared<TriMesh>(*grid);
  for (auto vh : colored->mesh.vertices()) {
    auto p = colored->mesh.point(vh);
    colored->vertex_colors.push_back(Vec3(p[0] / 12, p[1] / 12, 0.5));
  }
  auto textured = std::make_shared<TriMesh>(*grid);
  for (auto fh : textured->mesh.faces()) {
    for (auto vh : textured->mesh.fv_range(fh)) {
      auto p = textured->mesh.point(vh);
      textured->corner_uvs.push_back(Vec2(p[0] / 12, p[1] / 12));
    }
  }
  textured->texture = *fixtures::checker_image(64, 64);
  auto after = std::make_shared<TriMesh>(*grid);
  for (auto vh : after->mesh.vertices()) {
    auto p = after->mesh.point(vh);
    after->mesh.set_point(vh, p + Vec3(0, 0, 0.1 * p[0]));
  }
  after->mesh.update_face_normals();
  auto normals = std::make_shared<FaceField>();
  for (auto fh : grid->mesh.faces()) normals->values.push_back(grid->mesh.normal(fh));
  auto gens = std::make_shared<Generators>();
  for (int r = 0; r < part->num_regions; ++r) {
    int f = 0;
    while (part->labels[f] != r) ++f;
    Vec3 c(0, 0, 0);
    for (auto vh : grid->mesh.fv_range(OMesh::FaceHandle(f))) c += grid->mesh.point(vh) / 3.0;
    gens->seeds.push_back({f, r, c});
  }
  auto cons = std::make_shared<Constraints>();
  for (int i = 0; i < 12; ++i) cons->edges.push_back({6 * 13 + i, 6 * 13 + i + 1, Constraints::Tag::Feature});
  for (int i = 0; i < 12; ++i) cons->edges.push_back({i, i + 1, Constraints::Tag::Boundary});
  std::vector<int> curve;
  for (int i = 0; i <= 12; ++i) curve.push_back(6 * 13 + i);
  cons->curves.push_back(curve);

  std::vector<ViewItem> items;
  items.push_back({grid, nullptr, part, nullptr, "load.mesh"});
  items.push_back({colored, nullptr, nullptr, nullptr, "colored.mesh"});
  items.push_back({textured, nullptr, nullptr, nullptr, "textured.mesh"});
  items.push_back({after, nullptr, nullptr, grid, "edit.after"});
  items.push_back({normals, grid, nullptr, nullptr, "normals.normals"});
  items.push_back({part, grid, nullptr, nullptr, "pn.partition"});
  items.push_back({gens, grid, part, nullptr, "sample.generators"});
  items.push_back({cons, grid, nullptr, nullptr, "features.constraints"});
  items.push_back({fixtures::block_polymesh(*grid, 12, 4), grid, part, nullptr, "extract.coarse"});
  items.push_back({fixtures::square_and_skewed(), nullptr, nullptr, nullptr, "quad.quads"});
  items.push_back({fixtures::multires(3), nullptr, nullptr, nullptr, "resample.surface"});
  items.push_back({fixtures::checker_image(64, 48), nullptr, nullptr, nullptr, "atlas.image"});
  return items;
}

TEST(Render, EveryViewAndModeIsNonBlankAtTheRequestedSize) {
  int rendered = 0;
  for (const auto& item : all_items()) {
    ASSERT_TRUE(is_viewable(item)) << item.label;
    for (const auto& mode : color_modes(item)) {
      for (auto [w, h] : {std::pair{320, 240}, std::pair{200, 300}}) {
        auto o = small(w, h);
        o.color_mode = mode;
        auto png = render(item, o, item.label + "-" + mode + "-" + std::to_string(w));
        EXPECT_EQ(png.width, w) << item.label << " " << mode;
        EXPECT_EQ(png.height, h) << item.label << " " << mode;
        double fg = foreground_fraction(png);
        EXPECT_GT(fg, 0.05) << item.label << " " << mode << " looks blank";
        ++rendered;
      }
    }
  }
  EXPECT_GE(rendered, 2 * 25);
}

TEST(Render, EveryNamedViewRenders) {
  auto items = all_items();
  for (const std::string view : {"front", "back", "left", "right", "top", "bottom", "iso"}) {
    auto o = small();
    o.view = view;
    auto png = render(items[5], o, "view-" + view);
    EXPECT_GT(foreground_fraction(png), 0.01) << view;
  }
}

TEST(Render, MultiresLevelsRender) {
  ViewItem item{fixtures::multires(3), nullptr, nullptr, nullptr, "surface"};
  for (int level : {0, 1, 2, -1}) {
    auto o = small();
    o.level = level;
    EXPECT_GT(foreground_fraction(render(item, o, "level" + std::to_string(level))), 0.05);
  }
}

// exact palette colors (unlit) with at least `min_pixels` pixels each
std::set<std::array<int, 3>> colors_present(const Png& p, const std::vector<viewer::Rgb>& wanted, int min_pixels) {
  std::map<std::array<int, 3>, int> count;
  for (int y = 0; y < p.height; ++y) {
    for (int x = 0; x < p.width; ++x) {
      const unsigned char* c = p.at(x, y);
      ++count[{c[0], c[1], c[2]}];
    }
  }
  std::set<std::array<int, 3>> present;
  for (const auto& w : wanted) {
    std::array<int, 3> key{w[0], w[1], w[2]};
    if (count[key] >= min_pixels) present.insert(key);
  }
  return present;
}

TEST(Render, RegionViewShowsAtLeastKDistinctColors) {
  // k = 9 (fewer than the palette) and k = 36 (greedy coloring with shades)
  for (auto [n, b] : {std::pair{12, 4}, std::pair{12, 2}}) {
    auto grid = fixtures::grid_mesh(n);
    auto part = fixtures::block_partition(n, b);
    const int k = part->num_regions;
    ViewItem item{part, grid, nullptr, nullptr, "p"};
    auto o = small(600, 600);
    o.view = "front";
    o.lighting = false;
    o.title = false;
    auto png = render(item, o, "regions-k" + std::to_string(k));
    auto colors = viewer::region_colors(viewer::region_adjacency(grid->mesh, part->labels, k));
    std::set<std::array<int, 3>> distinct;
    for (const auto& c : colors) distinct.insert({c[0], c[1], c[2]});
    EXPECT_EQ(static_cast<int>(distinct.size()), k);
    auto shown = colors_present(png, colors, 50);
    EXPECT_GE(static_cast<int>(shown.size()), k) << "k = " << k;
  }
}

TEST(Render, ShapeNumberViewIsGreenOnTheSquareAndRedOnTheSkewedQuad) {
  ViewItem item{fixtures::square_and_skewed(), nullptr, nullptr, nullptr, "quads"};
  auto o = small(640, 320);
  o.view = "front";
  o.scalar_bar = false;
  o.title = false;
  auto png = render(item, o, "shape");
  // green: G well above R; red: R well above G
  long gx = 0, gn = 0, rx = 0, rn = 0;
  int green_px = -1, green_py = -1, red_px = -1, red_py = -1;
  for (int y = 0; y < png.height; ++y) {
    for (int x = 0; x < png.width; ++x) {
      const unsigned char* c = png.at(x, y);
      if (c[1] > c[0] + 60 && c[1] > c[2] + 40) {
        gx += x, ++gn, green_px = x, green_py = y;
      } else if (c[0] > c[1] + 60 && c[0] > c[2] + 60) {
        rx += x, ++rn, red_px = x, red_py = y;
      }
    }
  }
  ASSERT_GT(gn, 2000);
  ASSERT_GT(rn, 2000);
  EXPECT_LT(gx / gn, rx / rn);  // the square is left of the skewed quad
  EXPECT_EQ(pick_face(item, o, green_px, green_py), 0);
  EXPECT_EQ(pick_face(item, o, red_px, red_py), 1);
  EXPECT_NE(describe_face(item, o, 1).find("shape number 2.2"), std::string::npos) << describe_face(item, o, 1);
}

TEST(Render, PickingReturnsTheFaceUnderThePixel) {
  // one region per face: each face has its own exact (unlit) color, so the pixel tells the face
  auto grid = fixtures::grid_mesh(4);
  auto part = fixtures::face_partition(*grid);
  ViewItem item{part, grid, nullptr, nullptr, "faces"};
  auto o = small(400, 400);
  o.view = "front";
  o.lighting = false;
  o.title = false;
  o.edges = "off";
  auto png = render(item, o, "pick");
  auto colors = viewer::region_colors(viewer::region_adjacency(grid->mesh, part->labels, part->num_regions));
  std::map<std::array<int, 3>, int> face_of;
  for (std::size_t f = 0; f < colors.size(); ++f) face_of[{colors[f][0], colors[f][1], colors[f][2]}] = int(f);
  ASSERT_EQ(face_of.size(), colors.size());
  std::vector<std::array<int, 2>> pixels;
  std::vector<int> expected;
  for (int y = 5; y < png.height; y += 11) {
    for (int x = 5; x < png.width; x += 11) {
      const unsigned char* c = png.at(x, y);
      auto it = face_of.find({c[0], c[1], c[2]});
      // skip pixels on region boundary lines and anti-aliased edges
      bool interior = it != face_of.end();
      for (int d = -2; d <= 2 && interior; ++d) {
        const unsigned char* a = png.at(std::clamp(x + d, 0, png.width - 1), y);
        const unsigned char* b = png.at(x, std::clamp(y + d, 0, png.height - 1));
        interior = std::equal(a, a + 3, c) && std::equal(b, b + 3, c);
      }
      if (!interior) continue;
      pixels.push_back({x, y});
      expected.push_back(it->second);
    }
  }
  auto picked = pick_faces(item, o, pixels);
  std::set<int> faces_hit;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    EXPECT_EQ(picked[i], expected[i]) << "pixel " << pixels[i][0] << "," << pixels[i][1];
    faces_hit.insert(expected[i]);
  }
  const auto checked = pixels.size();
  EXPECT_GE(checked, 200u);
  EXPECT_GE(faces_hit.size(), 20u);
  EXPECT_EQ(pick_face(item, o, 0, 0), -1);  // background corner
  auto text = describe_face(item, o, 7);
  EXPECT_NE(text.find("face 7"), std::string::npos) << text;
  EXPECT_NE(text.find("region 7"), std::string::npos) << text;
}

TEST(Render, RenderAllWritesOnePngPerViewableItemWithStableNames) {
  auto items = all_items();
  items.push_back({std::make_shared<Partition>(), nullptr, nullptr, nullptr, "no.mesh"});  // skipped
  items.push_back({std::make_shared<Metrics>(), nullptr, nullptr, nullptr, "m.metrics"});  // skipped
  items.push_back({items[0].value, nullptr, nullptr, nullptr, "load.mesh"});  // repeated label
  items.push_back({items[0].value, nullptr, nullptr, nullptr, "a/b c"});
  auto dir = out_dir() / "all";
  fs::remove_all(dir);
  auto paths = render_all(items, dir, small(160, 120));
  ASSERT_EQ(paths.size(), items.size() - 2);
  EXPECT_EQ(paths[0].filename(), "load.mesh.png");
  EXPECT_EQ(paths[5].filename(), "pn.partition.png");
  EXPECT_EQ(paths[paths.size() - 2].filename(), "load.mesh-2.png");
  EXPECT_EQ(paths.back().filename(), "a_b_c.png");
  for (const auto& p : paths) EXPECT_TRUE(fs::exists(p)) << p;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

TEST(Render, ErrorHeatMapRisesWithTheError) {
  // error grows left to right: the left of the render is light, the right dark red
  auto e = std::make_shared<ErrorField>();
  auto grid = fixtures::grid_mesh(8);
  for (auto vh : grid->mesh.vertices()) {
    e->points.push_back(grid->mesh.point(vh));
    e->error.push_back(0.01 * grid->mesh.point(vh)[0]);
  }
  for (auto fh : grid->mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto vh : grid->mesh.fv_range(fh)) t[k++] = vh.idx();
    e->triangles.push_back(t);
  }
  e->normalizer = 8 * std::sqrt(2.0);
  ViewItem item{e, nullptr, nullptr, nullptr, "metrics.error"};
  auto o = small(400, 300);
  o.view = "front";
  o.lighting = false;
  o.title = false;
  o.edges = "off";
  auto png = render(item, o, "error");
  EXPECT_GT(foreground_fraction(png), 0.3);
  const unsigned char* left = png.at(png.width / 2 - 100, png.height / 2);
  const unsigned char* right = png.at(png.width / 2 + 80, png.height / 2);
  EXPECT_GT(left[1] + left[2], right[1] + right[2]);  // right is redder (less green and blue)
  EXPECT_GT(right[0], right[1] + 60);
  EXPECT_GE(pick_face(item, o, png.width / 2, png.height / 2), 0);
  auto text = describe_face(item, o, 0);
  EXPECT_NE(text.find("% of diag"), std::string::npos) << text;
  auto shaded = o;
  shaded.color_mode = "shaded";
  EXPECT_GT(foreground_fraction(render(item, shaded, "error-shaded")), 0.05);
}

TEST(Render, AtlasTexturedModelBesideItsImage) {
  auto grid = fixtures::grid_mesh(4);
  auto a = std::make_shared<Atlas>();
  for (auto vh : grid->mesh.vertices()) a->points.push_back(grid->mesh.point(vh));
  for (auto fh : grid->mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto vh : grid->mesh.fv_range(fh)) {
      t[k++] = vh.idx();
      a->corner_uvs.push_back(Vec2(grid->mesh.point(vh)[0] / 4, grid->mesh.point(vh)[1] / 4));
    }
    a->faces.push_back(t);
    a->face_chart.push_back(fh.idx() < 16 ? 0 : 1);
  }
  a->charts.resize(2);
  a->charts[1].region = 5;
  a->image = *fixtures::checker_image(64, 64);
  ViewItem item{a, nullptr, nullptr, nullptr, "atlas.atlas"};
  for (const auto& mode : color_modes(item)) {
    auto o = small();
    o.color_mode = mode;
    EXPECT_GT(foreground_fraction(render(item, o, "atlas-" + mode)), 0.05) << mode;
  }
  EXPECT_NE(describe_face(item, small(), 20).find("chart 1: region 5"), std::string::npos);
}

TEST(Render, RejectsBadInput) {
  auto grid = fixtures::grid_mesh(4);
  auto part = fixtures::block_partition(4, 2);
  auto o = small();
  auto png = (out_dir() / "bad.png").string();
  EXPECT_NE(error_of([&] { screenshot({part, nullptr, nullptr, nullptr, "pn.partition"}, o, png); })
                .find("pass the mesh"), std::string::npos);
  auto other = fixtures::grid_mesh(3);
  EXPECT_NE(error_of([&] { screenshot({part, other, nullptr, nullptr, "pn.partition"}, o, png); })
                .find("32 face labels but the mesh has 18 faces"), std::string::npos);
  auto bad_mode = o;
  bad_mode.color_mode = "rainbow";
  EXPECT_NE(error_of([&] { screenshot({part, grid, nullptr, nullptr, "pn"}, bad_mode, png); })
                .find("color mode 'rainbow'"), std::string::npos);
  auto bad_size = o;
  bad_size.width = 0;
  EXPECT_NE(error_of([&] { screenshot({grid, nullptr, nullptr, nullptr, "m"}, bad_size, png); })
                .find("0x240"), std::string::npos);
  auto bad_view = o;
  bad_view.view = "sideways";
  EXPECT_NE(error_of([&] { screenshot({grid, nullptr, nullptr, nullptr, "m"}, bad_view, png); })
                .find("unknown view 'sideways'"), std::string::npos);
  auto q = fixtures::square_and_skewed();
  q->faces[1][2] = 99;
  EXPECT_NE(error_of([&] { screenshot({q, nullptr, nullptr, nullptr, "q"}, o, png); }).find("vertex 99"),
            std::string::npos);
  auto level = o;
  level.level = 7;
  EXPECT_NE(error_of([&] { screenshot({fixtures::multires(2), nullptr, nullptr, nullptr, "s"}, level, png); })
                .find("level 7"), std::string::npos);
  EXPECT_NE(error_of([&] { screenshot({std::make_shared<Metrics>(), nullptr, nullptr, nullptr, "m"}, o, png); })
                .find("cannot draw values of type Metrics"), std::string::npos);
  EXPECT_THROW(screenshot({grid, nullptr, nullptr, nullptr, "m"}, o, "/nonexistent/dir/x.png"), IoError);
}

TEST(Render, NoDisplayIsAnErrorNotACrash) {
  std::string display = std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "";
  unsetenv("DISPLAY");
  try {
    screenshot({fixtures::grid_mesh(2), nullptr, nullptr, nullptr, "m"}, small(), (out_dir() / "nd.png").string());
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("xvfb-run"), std::string::npos) << e.what();
  }
  if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
}

}  // namespace
}  // namespace patina
