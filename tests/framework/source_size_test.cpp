// The size of the sources a reader has to hold: no .cpp/.h file under
// framework/, nodes/, viewer/ or app/ longer than 800 lines, no function (or lambda) body longer
// than 150 lines. Read from the tree itself; comments and string literals are blanked first, so
// their braces do not count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

constexpr int kMaxFileLines = 800;
constexpr int kMaxFunctionLines = 150;

bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// the text with comments, string and character literals replaced by spaces (line breaks kept)
std::string blank_comments_and_literals(const std::string& s) {
  std::string out = s;
  auto blank = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to && k < out.size(); ++k)
      if (out[k] != '\n') out[k] = ' ';
  };
  std::size_t i = 0;
  while (i < s.size()) {
    if (s.compare(i, 2, "//") == 0) {
      const std::size_t e = s.find('\n', i);
      const std::size_t end = e == std::string::npos ? s.size() : e;
      blank(i, end);
      i = end;
    } else if (s.compare(i, 2, "/*") == 0) {
      const std::size_t e = s.find("*/", i + 2);
      const std::size_t end = e == std::string::npos ? s.size() : e + 2;
      blank(i, end);
      i = end;
    } else if (s.compare(i, 2, "R\"") == 0 && (i == 0 || !ident_char(s[i - 1]))) {
      const std::size_t open = s.find('(', i + 2);
      if (open == std::string::npos) break;
      const std::string close = ")" + s.substr(i + 2, open - i - 2) + "\"";
      const std::size_t e = s.find(close, open);
      const std::size_t end = e == std::string::npos ? s.size() : e + close.size();
      blank(i, end);
      i = end;
    } else if (s[i] == '"' || (s[i] == '\'' && (i == 0 || !std::isalnum(static_cast<unsigned char>(s[i - 1]))))) {
      // a character literal, not a digit separator (1'000)
      const char q = s[i];
      std::size_t j = i + 1;
      while (j < s.size() && s[j] != q && s[j] != '\n') j += s[j] == '\\' ? 2 : 1;
      blank(i + 1, j);
      i = j + 1;
    } else {
      ++i;
    }
  }
  return out;
}

// whether the '{' at position b of blanked text s opens a function or lambda body: it follows a
// ')' (after qualifiers such as const / noexcept / override or a trailing return type) that does
// not close the condition of if / for / while / switch / catch
bool opens_function(const std::string& s, std::size_t b) {
  std::size_t i = b;
  // back over the qualifiers and a trailing return type: identifiers, ::, <>, *, &, ->, spaces
  while (i > 0) {
    const char c = s[i - 1];
    if (std::isspace(static_cast<unsigned char>(c)) || ident_char(c) || c == '<' || c == '>' || c == '*' ||
        c == '&' || c == ',') {
      --i;
    } else if (c == ':' && i >= 2 && s[i - 2] == ':') {
      i -= 2;
    } else if (c == '-' && i < b && s[i] == '>') {
      --i;
    } else {
      break;
    }
  }
  if (i == 0 || s[i - 1] != ')') return false;
  // the matching '(' and the word before it
  int depth = 0;
  std::size_t k = i - 1;
  while (true) {
    if (s[k] == ')') ++depth;
    else if (s[k] == '(' && --depth == 0) break;
    if (k == 0) return false;
    --k;
  }
  std::size_t w = k;
  while (w > 0 && std::isspace(static_cast<unsigned char>(s[w - 1]))) --w;
  std::size_t w0 = w;
  while (w0 > 0 && ident_char(s[w0 - 1])) --w0;
  const std::string word = s.substr(w0, w - w0);
  return word != "if" && word != "for" && word != "while" && word != "switch" && word != "catch";
}

struct LongBody {
  int line;   // 1-based line of its '{'
  int lines;  // from the '{' line to the '}' line
};

std::vector<LongBody> long_function_bodies(const std::string& text, int max_lines) {
  const std::string s = blank_comments_and_literals(text);
  std::vector<LongBody> out;
  struct Open {
    std::size_t at;
    int line;
    bool function;
  };
  std::vector<Open> stack;
  int line = 1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\n') ++line;
    else if (s[i] == '{') stack.push_back({i, line, opens_function(s, i)});
    else if (s[i] == '}' && !stack.empty()) {
      const Open o = stack.back();
      stack.pop_back();
      if (o.function && line - o.line + 1 > max_lines) out.push_back({o.line, line - o.line + 1});
    }
  }
  return out;
}

std::vector<fs::path> sources() {
  const fs::path root(PATINA_SOURCE_DIR);
  std::vector<fs::path> out;
  for (const char* dir : {"framework", "nodes", "viewer", "app"})
    for (auto& e : fs::recursive_directory_iterator(root / dir)) {
      const auto ext = e.path().extension();
      if (e.is_regular_file() && (ext == ".h" || ext == ".cpp")) out.push_back(e.path());
    }
  return out;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// n lines "  x += 1;" inside a function, a lambda or an if block, with braces in a comment and a string
std::string snippet(const std::string& head, int body_lines) {
  std::string s = head + " {\n  // } a brace in a comment\n  const char* t = \"}{\";\n";
  for (int i = 0; i < body_lines - 4; ++i) s += "  x += 1;\n";
  return s + "}\n";
}

TEST(SourceSize, TheScannerMeasuresFunctionAndLambdaBodiesButNotBlocks) {
  EXPECT_TRUE(long_function_bodies(snippet("int f(int x) const", 150), 150).empty());
  const auto f = long_function_bodies(snippet("int f(int x) const", 151), 150);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].line, 1);
  EXPECT_EQ(f[0].lines, 151);
  EXPECT_EQ(long_function_bodies(snippet("auto g = [&](int y) -> std::vector<int>", 151), 150).size(), 1u);
  EXPECT_EQ(long_function_bodies(snippet("Foo::Foo(int a) : a_(a)", 151), 150).size(), 1u);
  EXPECT_TRUE(long_function_bodies(snippet("if (f(x))", 151), 150).empty());
  EXPECT_TRUE(long_function_bodies(snippet("for (int i = 0; i < n(); ++i)", 151), 150).empty());
  EXPECT_TRUE(long_function_bodies(snippet("struct S : Base", 151), 150).empty());
  EXPECT_TRUE(long_function_bodies(snippet("namespace patina", 151), 150).empty());
}

TEST(SourceSize, NoSourceFileOver800Lines) {
  const auto files = sources();
  ASSERT_GT(files.size(), 50u);
  for (const auto& p : files) {
    const std::string text = read(p);
    const long lines = std::count(text.begin(), text.end(), '\n');
    EXPECT_LE(lines, kMaxFileLines) << fs::relative(p, PATINA_SOURCE_DIR).string() << " has " << lines
                                    << " lines; split it by role into files of at most " << kMaxFileLines;
  }
}

TEST(SourceSize, NoFunctionBodyOver150Lines) {
  for (const auto& p : sources())
    for (const auto& b : long_function_bodies(read(p), kMaxFunctionLines))
      ADD_FAILURE() << fs::relative(p, PATINA_SOURCE_DIR).string() << ":" << b.line << ": a function body of "
                    << b.lines << " lines; split it into named steps of at most " << kMaxFunctionLines;
}

}  // namespace
