// Replays every committed fuzz input — the seed corpora (tests/fuzz/corpus/<harness>/) and
// every input that ever failed (tests/fuzz/regressions/<harness>/) — through the same harness
// bodies libFuzzer runs (tests/fuzz/fuzz_*.cpp), without libFuzzer. An input passes when the
// harness returns: Patina's own errors are the expected outcome of bad input, any other
// exception fails the test (crashes and hangs fail it by themselves, the latter by ctest's
// timeout).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include "tests/fuzz/fuzz_target.h"

namespace patina::fuzz {
namespace {

namespace fs = std::filesystem;

fs::path fuzz_dir() { return fs::path(PATINA_SOURCE_DIR) / "tests" / "fuzz"; }

std::vector<fs::path> inputs_of(const std::string& harness, const char* kind) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fuzz_dir() / kind / harness, ec))
    if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void replay(const std::string& harness, const char* kind) {
  auto it = targets().find(harness);
  ASSERT_NE(it, targets().end()) << "no harness '" << harness << "' (tests/fuzz/fuzz_" << harness << ".cpp)";
  for (const auto& f : inputs_of(harness, kind)) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    try {
      it->second(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": the harness let a non-Patina exception escape: " << e.what();
    }
  }
}

const char* const kHarnesses[] = {"ply", "obj", "off", "stl", "graph", "constraints", "pmr", "cache", "image"};

class FuzzReplay : public ::testing::TestWithParam<const char*> {};

TEST_P(FuzzReplay, SeedCorpusIsNotEmpty) {
  // a harness with no seeds would replay nothing and pass whatever it does
  EXPECT_FALSE(inputs_of(GetParam(), "corpus").empty()) << "tests/fuzz/corpus/" << GetParam() << "/ is empty";
}
TEST_P(FuzzReplay, SeedCorpus) { replay(GetParam(), "corpus"); }
TEST_P(FuzzReplay, Regressions) { replay(GetParam(), "regressions"); }

TEST(FuzzReplayHarnesses, EveryHarnessIsReplayed) {
  for (const auto& [name, fn] : targets())
    EXPECT_TRUE(std::find(std::begin(kHarnesses), std::end(kHarnesses), name) != std::end(kHarnesses))
        << "harness '" << name << "' is not in kHarnesses";
  EXPECT_EQ(targets().size(), std::size(kHarnesses));
}

INSTANTIATE_TEST_SUITE_P(Harness, FuzzReplay, ::testing::ValuesIn(kHarnesses),
                         [](const auto& info) { return std::string(info.param); });

}  // namespace
}  // namespace patina::fuzz
