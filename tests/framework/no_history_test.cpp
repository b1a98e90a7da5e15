// The product speaks of what the code does and why, not of when it changed (docs/style.md,
// "No history"): no tracked text file outside CHANGELOG.md carries a work-diary phrase, a
// numbered work item or a "waiting for a merge" remark, except the few phrases listed with a
// reason in tests/history_allowlist.txt.
//
// Which files: `git ls-files` when the source folder is a git checkout (a clone, a worktree, a
// CI checkout), so untracked scratch files never fail the suite; otherwise (an exported tarball)
// a walk of the tree that skips .git, build*/, .patina-cache, out/ and graphs' caches. Either way
// data/ (third-party meshes), the fuzz corpora and regressions (generated inputs) and binary
// files (a NUL byte) are not read.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

const fs::path kRoot(PATINA_SOURCE_DIR);
const std::string kAllowlist = "tests/history_allowlist.txt";

// The two patterns, assembled from pieces so that this file does not match them itself.
const std::string kWork = std::string("(sess") + "ion|iss" + "ue|st" + "ep) [0-9]+";
const std::string kMerge = std::string("(until|once|be") + "fore) .{0,30}(mer" + "ged|lan" + "ded)";

struct Hit {
  std::string file;
  int line;
  std::string text;  // the matched phrase
  std::string full;  // the whole line
};

bool starts_with(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

bool skipped(const std::string& rel) {
  for (const char* p : {"data/", "tests/fuzz/corpus", "tests/fuzz/regressions", ".git/", "out/"})
    if (starts_with(rel, p)) return true;
  return rel == "CHANGELOG.md" || rel == kAllowlist || rel.find(".patina-cache") != std::string::npos;
}

std::vector<std::string> git_ls_files() {
  std::vector<std::string> out;
  if (!fs::exists(kRoot / ".git")) return out;
  const std::string cmd = "git -C '" + kRoot.string() + "' ls-files 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  if (!p) return out;
  std::array<char, 4096> buf;
  std::string line;
  while (fgets(buf.data(), buf.size(), p.get())) {
    line += buf.data();
    if (!line.empty() && line.back() == '\n') {
      line.pop_back();
      out.push_back(line);
      line.clear();
    }
  }
  return out;
}

std::vector<std::string> walk_tree() {
  std::vector<std::string> out;
  for (auto it = fs::recursive_directory_iterator(kRoot); it != fs::recursive_directory_iterator(); ++it) {
    const auto rel = fs::relative(it->path(), kRoot).generic_string();
    const auto name = it->path().filename().string();
    if (it->is_directory() && (name == ".git" || starts_with(name, "build") || name == ".patina-cache" || rel == "out")) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) out.push_back(rel);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> source_files() {
  auto files = git_ls_files();
  if (files.empty()) files = walk_tree();
  std::vector<std::string> kept;
  for (auto& f : files)
    if (!skipped(f)) kept.push_back(f);
  return kept;
}

// Every match of either pattern in `text`, case-insensitive, with its line number.
std::vector<Hit> scan(const std::string& file, const std::string& text) {
  static const std::regex work(kWork, std::regex::icase), merge(kMerge, std::regex::icase);
  std::vector<Hit> hits;
  std::istringstream in(text);
  std::string s;
  int n = 0;
  while (std::getline(in, s)) {
    ++n;
    for (const std::regex* re : {&work, &merge})
      for (auto m = std::sregex_iterator(s.begin(), s.end(), *re); m != std::sregex_iterator(); ++m)
        hits.push_back({file, n, m->str(), s});
  }
  return hits;
}

struct Allowed {
  std::string file, phrase, why;
  int line;  // in the allowlist
  bool used = false;
};

// Lines "FILE | PHRASE | WHY"; '#' starts a comment line. A hit is allowed when its file is FILE
// and its line contains PHRASE (exact, case-sensitive).
std::vector<Allowed> read_allowlist() {
  std::ifstream in(kRoot / kAllowlist);
  EXPECT_TRUE(in) << kAllowlist << ": cannot open";
  std::vector<Allowed> out;
  std::string s;
  int n = 0;
  auto trim = [](std::string x) {
    x.erase(0, x.find_first_not_of(" \t"));
    x.erase(x.find_last_not_of(" \t\r") + 1);
    return x;
  };
  while (std::getline(in, s)) {
    ++n;
    if (trim(s).empty() || trim(s)[0] == '#') continue;
    const auto a = s.find(" | "), b = a == std::string::npos ? a : s.find(" | ", a + 3);
    if (b == std::string::npos) {
      ADD_FAILURE() << kAllowlist << ":" << n << ": expected 'FILE | PHRASE | WHY', got '" << s << "'";
      continue;
    }
    Allowed e{trim(s.substr(0, a)), trim(s.substr(a + 3, b - a - 3)), trim(s.substr(b + 3)), n};
    if (e.why.empty()) ADD_FAILURE() << kAllowlist << ":" << n << ": the entry says not why the phrase is not history";
    out.push_back(e);
  }
  return out;
}

bool binary(const std::string& text) { return text.find('\0') != std::string::npos; }

TEST(NoHistory, PatternsCatchHistoryPhrasesAndNotTheirNeighbours) {
  const std::string S = "Sess", I = "iss", M = "mer";
  const std::string text = S + "ion 7: rings\n"               // 1
                           + "see " + I + "ue 12 for this\n"  // 2
                           + "do nothing unt" + "il that module is " + M + "ged\n"  // 3
                           + "ST" + "EP 3 of the loop\n"       // 4
                           + "a session of work, issues, 5 steps\n"  // 5: no number after the word
                           + "once the branch is " + M + "ged here\n";  // 6
  const auto hits = scan("x.md", text);
  std::vector<int> lines;
  for (auto& h : hits) lines.push_back(h.line);
  EXPECT_EQ(lines, (std::vector<int>{1, 2, 3, 4, 6}));
}

TEST(NoHistory, TrackedFilesCarryNoHistoryOutsideTheAllowlist) {
  const auto files = source_files();
  ASSERT_GT(files.size(), 100u) << "the file list is nearly empty: the test reads nothing";
  EXPECT_NE(std::find(files.begin(), files.end(), "README.md"), files.end());
  auto allow = read_allowlist();
  std::string report;
  int read = 0;
  for (auto& f : files) {
    std::ifstream in(kRoot / f, std::ios::binary);
    if (!in) continue;  // listed by git but deleted in the work tree
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    if (binary(text)) continue;
    ++read;
    for (auto& h : scan(f, text)) {
      bool ok = false;
      for (auto& a : allow)
        if (a.file == h.file && h.full.find(a.phrase) != std::string::npos) ok = a.used = true;
      if (!ok) report += "\n  " + h.file + ":" + std::to_string(h.line) + ": '" + h.text + "' in: " + h.full;
    }
  }
  EXPECT_GT(read, 100);
  EXPECT_TRUE(report.empty()) << "history in the product (say what the code does and why; version histories "
                                 "go to CHANGELOG.md; a phrase that is not history goes to "
                              << kAllowlist << " with the reason):" << report;
  for (auto& a : allow)
    EXPECT_TRUE(a.used) << kAllowlist << ":" << a.line << ": '" << a.phrase << "' does not occur in " << a.file
                        << ": remove the entry";
}

}  // namespace
