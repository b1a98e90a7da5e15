// report.html in a real browser: headless Chromium (Debian `chromium`, installed by
// scripts/install-deps.sh) loads the report of a shape run with renders, without console
// errors, and shows the metrics table, the histograms and the embedded renders.
#include <fstream>

#include <gtest/gtest.h>

#include "nodes/io/image_io.h"
#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;

namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

TEST(ReportHtml, RendersInHeadlessChromiumWithMetricsHistogramsAndRenders) {
  const std::string chromium = run_shell("command -v chromium || command -v chromium-browser");
  ASSERT_FALSE(chromium.empty()) << "headless Chromium is needed: scripts/install-deps.sh installs Debian's chromium";
  const std::string browser = chromium.substr(0, chromium.find('\n'));

  const fs::path tmp = temp_dir("report_html");
  auto r = run_patina("run '" + (source_dir() / "graphs/shape.yaml").string() + "' --input mesh='" +
                      (source_dir() / "data/bunny_small.obj").string() + "' --set metrics.samples=20000 --render -q" +
                      " --cache-dir '" + (tmp / "cache").string() + "' --out '" + (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path report = tmp / "out/report.html";
  ASSERT_TRUE(fs::exists(report));
  const std::string html = read_text(report);
  // self-contained: nothing to fetch
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);

  const std::string flags = " --headless=new --no-sandbox --disable-gpu --no-first-run --user-data-dir='" +
                            (tmp / "profile").string() + "' --enable-logging=stderr --v=0 ";
  const std::string url = "'file://" + report.string() + "'";
  int status = -1;
  const std::string dom = run_shell("timeout 120 '" + browser + "'" + flags + "--dump-dom " + url + " 2>'" +
                                (tmp / "chromium.log").string() + "'", &status);
  const std::string log = read_text(tmp / "chromium.log");
  ASSERT_EQ(status, 0) << log;
  // no script errors, no console messages (the report has no scripts; any would be news)
  EXPECT_EQ(log.find("CONSOLE"), std::string::npos) << log;
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;

  // the parsed document: the metrics table, both histograms, the renders
  EXPECT_NE(dom.find("<h2>Metrics: metrics.metrics</h2>"), std::string::npos) << dom.substr(0, 2000);
  EXPECT_GE(count(dom, "<table class=\"metrics\">"), 1u);
  EXPECT_NE(dom.find("max_upper_pct_diag"), std::string::npos);
  EXPECT_NE(dom.find("max_sampled_pct_diag"), std::string::npos);
  EXPECT_NE(dom.find("volume_ratio"), std::string::npos);
  EXPECT_GE(count(dom, "<svg"), 2u);
  EXPECT_NE(dom.find("shape_histogram"), std::string::npos);
  EXPECT_NE(dom.find("valence_histogram"), std::string::npos);
  std::size_t imgs = 0;  // (std::regex recurses per character: no good on megabytes of base64)
  for (auto i = dom.find("<img"); i != std::string::npos; i = dom.find("<img", i + 1), ++imgs) {
    const auto src = dom.find("src=\"", i);
    ASSERT_NE(src, std::string::npos);
    EXPECT_EQ(dom.compare(src + 5, 33, "data:image/png;base64,iVBORw0KGgo"), 0)
        << "not an embedded PNG: " << dom.substr(src, 60);
  }
  EXPECT_GE(imgs, 5u) << "renders of the intermediates";

  // and it draws: a screenshot of the page is not blank
  const fs::path shot = tmp / "page.png";
  run_shell("timeout 120 '" + browser + "'" + flags + "--hide-scrollbars --window-size=1280,3000 --screenshot='" +
            shot.string() + "' " + url + " 2>/dev/null",
        &status);
  ASSERT_EQ(status, 0);
  ASSERT_TRUE(fs::exists(shot));
  const patina::Image img = patina::load_image(shot.string());
  ASSERT_EQ(img.width, 1280);
  std::size_t ink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      ink += img.at(x, y, 0) + img.at(x, y, 1) + img.at(x, y, 2) < 2.4f;  // not white-ish
  EXPECT_GT(double(ink) / (double(img.width) * img.height), 0.02) << "the page looks blank";
}

}  // namespace
