// Every class of graph mistake is reported as file:line:col with a useful message.
#include <fstream>

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "framework/graph.h"
#include "tests/fixtures/toy_nodes.h"

using namespace patina;
namespace fs = std::filesystem;

namespace {

class GraphLoader : public ::testing::Test {
 protected:
  void SetUp() override {
    fixtures::register_toy(reg);
    dir = fs::temp_directory_path() / ("patina_loader_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "data.txt") << "hello";
  }
  void TearDown() override { fs::remove_all(dir); }

  Graph load(const std::string& text, GraphOverrides ov = {}) { return load_graph_text(text, "g.yaml", dir, reg, ov); }
  // The message of the ConfigError the text raises ("" if none).
  std::string error_of(const std::string& text, GraphOverrides ov = {}) {
    try {
      load(text, ov);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  Registry reg;
  fs::path dir;
};

TEST_F(GraphLoader, ValidGraphFillsDefaultsAndResolvesPaths) {
  Graph g = load(R"(
inputs:
  data: data.txt
nodes:
  a: {type: const, params: {value: 3}}
  b: {type: scale, in: {in: a.out}}
  f: {type: file-bytes, in: {file: inputs.data}}
outputs:
  b.txt: b
)");
  ASSERT_EQ(g.nodes.size(), 3u);
  EXPECT_DOUBLE_EQ(g.node("a")->params.get_real("value"), 3.0);
  EXPECT_DOUBLE_EQ(g.node("b")->params.get_real("factor"), 2.0);  // default
  EXPECT_EQ(g.node("b")->in.at("in").port, "out");
  EXPECT_EQ(g.input("data")->path, (dir / "data.txt").lexically_normal());
  ASSERT_EQ(g.outputs.size(), 1u);
  EXPECT_EQ(g.outputs[0].source.port, "out");  // single-output node resolved
  EXPECT_EQ(g.topological_order(), (std::vector<std::string>{"a", "b", "f"}));
}

TEST_F(GraphLoader, YamlSyntaxError) {
  auto e = error_of("nodes:\n  a: {type: const\n  b: x\n");
  EXPECT_NE(e.find("g.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  EXPECT_NE(e.find(":3:"), std::string::npos) << e;
}

TEST_F(GraphLoader, UnknownNodeTypeSuggestsClosest) {
  auto e = error_of("nodes:\n  a: {type: const}\n  b: {type: scal, in: {in: a.out}}\n");
  EXPECT_NE(e.find("g.yaml:3:13: node 'b': unknown node type 'scal'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'scale'"), std::string::npos) << e;
}

TEST_F(GraphLoader, UnknownParameterListsValidNames) {
  auto e = error_of("nodes:\n  a: {type: const}\n  b:\n    type: scale\n    in: {in: a.out}\n    params:\n      factr: 3\n");
  EXPECT_NE(e.find("g.yaml:7:7: node 'b' (scale): unknown parameter 'factr'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'factor'"), std::string::npos) << e;
  EXPECT_NE(e.find("valid: factor, iterations, mode, threads, delay_ms"), std::string::npos) << e;
}

TEST_F(GraphLoader, OutOfRangeParameterGivesRange) {
  auto e = error_of("nodes:\n  a: {type: const}\n  b:\n    type: scale\n    in: {in: a.out}\n    params: {iterations: 0}\n");
  EXPECT_NE(e.find("g.yaml:6:26: node 'b' (scale): parameter 'iterations' must be in [1, 1000], got 0"),
            std::string::npos)
      << e;
}

TEST_F(GraphLoader, WrongTypeParameter) {
  auto e = error_of("nodes:\n  a: {type: const, params: {value: lots}}\n");
  EXPECT_NE(e.find("g.yaml:2:36: node 'a' (const): parameter 'value' must be a number, got \"lots\""), std::string::npos) << e;
  auto e2 = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}, params: {iterations: 2.5}}\n");
  EXPECT_NE(e2.find("parameter 'iterations' must be an integer, got 2.5"), std::string::npos) << e2;
  auto e3 = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}, params: {mode: slow}}\n");
  EXPECT_NE(e3.find("parameter 'mode' must be one of fast|exact, got \"slow\""), std::string::npos) << e3;
}

TEST_F(GraphLoader, UnknownInputPort) {
  auto e = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {input: a.out}}\n");
  EXPECT_NE(e.find("g.yaml:3:25: node 'b' (scale): unknown input port 'input' (ports: in)"), std::string::npos) << e;
}

TEST_F(GraphLoader, UnknownOutputPort) {
  auto e = error_of("nodes:\n  a: {type: pair, in: {in: c.out}}\n  c: {type: const}\n  b: {type: scale, in: {in: a.mid}}\n");
  EXPECT_NE(e.find("g.yaml:4:29: node 'b' input 'in': node 'a' (pair) has no output 'mid' (outputs: lo, hi)"),
            std::string::npos)
      << e;
}

TEST_F(GraphLoader, TypeMismatchNamesBothTypes) {
  auto e = error_of("nodes:\n  a: {type: const}\n  t: {type: text, in: {in: a.out}}\n  b: {type: scale, in: {in: t.text}}\n");
  EXPECT_NE(e.find("g.yaml:4:29: node 'b' input 'in' expects Number but 't.text' is Text"), std::string::npos) << e;
}

TEST_F(GraphLoader, MissingRequiredInput) {
  auto e = error_of("nodes:\n  b: {type: scale}\n");
  EXPECT_NE(e.find("g.yaml:2:3: node 'b' (scale): missing required input 'in' (Number)"), std::string::npos) << e;
}

TEST_F(GraphLoader, OptionalInputMayBeMissing) {
  EXPECT_NO_THROW(load("nodes:\n  a: {type: const}\n  s: {type: add, in: {a: a.out}}\n"));
}

TEST_F(GraphLoader, DuplicateId) {
  auto e = error_of("nodes:\n  a: {type: const}\n  a: {type: const}\n");
  EXPECT_NE(e.find("g.yaml:3:3: duplicate node id 'a'"), std::string::npos) << e;
}

TEST_F(GraphLoader, CycleIsListed) {
  auto e = error_of("nodes:\n  x: {type: add, in: {a: z.sum}}\n  y: {type: add, in: {a: x.sum}}\n  z: {type: add, in: {a: y.sum}}\n");
  EXPECT_NE(e.find("cycle in the graph: x -> y -> z -> x"), std::string::npos) << e;
  EXPECT_NE(e.find("g.yaml:2:3:"), std::string::npos) << e;
}

TEST_F(GraphLoader, MissingInputFile) {
  auto e = error_of("inputs:\n  data: nothere.txt\nnodes:\n  f: {type: file-bytes, in: {file: inputs.data}}\n");
  EXPECT_NE(e.find("g.yaml:2:9: input 'data': no such file"), std::string::npos) << e;
  EXPECT_NE(e.find("nothere.txt"), std::string::npos) << e;
}

TEST_F(GraphLoader, UnknownNodeInWire) {
  auto e = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: aa.out}}\n");
  EXPECT_NE(e.find("g.yaml:3:29: node 'b' input 'in': no node 'aa'; did you mean 'a'?"), std::string::npos) << e;
}

TEST_F(GraphLoader, UnknownGraphInput) {
  auto e = error_of("nodes:\n  f: {type: file-bytes, in: {file: inputs.data}}\n");
  EXPECT_NE(e.find("no graph input named 'data'"), std::string::npos) << e;
}

TEST_F(GraphLoader, UnknownSection) {
  auto e = error_of("node:\n  a: {type: const}\n");
  EXPECT_NE(e.find("g.yaml:1:1: unknown section 'node'; did you mean 'nodes'?"), std::string::npos) << e;
}

TEST_F(GraphLoader, ReportsAllProblemsAtOnce) {
  auto e = error_of("nodes:\n  a: {type: const, params: {value: x}}\n  b: {type: nope}\n");
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("g.yaml:3:"), std::string::npos) << e;
}

TEST_F(GraphLoader, SetOverrideValidated) {
  const std::string g = "nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}}\n";
  EXPECT_DOUBLE_EQ(load(g, {{}, {"b.factor=5"}}).node("b")->params.get_real("factor"), 5.0);
  auto e = error_of(g, {{}, {"b.iterations=0"}});
  EXPECT_NE(e.find("--set b.iterations=0: node 'b' (scale): parameter 'iterations' must be in [1, 1000], got 0"),
            std::string::npos)
      << e;
  e = error_of(g, {{}, {"c.factor=1"}});
  EXPECT_NE(e.find("no node 'c'"), std::string::npos) << e;
  e = error_of(g, {{}, {"b.fac=1"}});
  EXPECT_NE(e.find("has no parameter 'fac'"), std::string::npos) << e;
}

TEST_F(GraphLoader, InputOverride) {
  std::ofstream(dir / "other.txt") << "x";
  const std::string g = "inputs:\n  data: data.txt\nnodes:\n  f: {type: file-bytes, in: {file: inputs.data}}\n";
  Graph gr = load(g, {{"data=" + (dir / "other.txt").string()}, {}});
  EXPECT_EQ(gr.input("data")->path.filename(), "other.txt");
  auto e = error_of(g, {{"nope=" + (dir / "other.txt").string()}, {}});
  EXPECT_NE(e.find("the graph has no input 'nope'"), std::string::npos) << e;
  e = error_of(g, {{"data="}, {}});
  EXPECT_NE(e.find("--input data=: no path after '='"), std::string::npos) << e;
  e = error_of(g, {{"data=caf\xE9.txt"}, {}});
  EXPECT_NE(e.find("not valid UTF-8"), std::string::npos) << e;
  // a --set text value that is not UTF-8 (a graph file's text is checked as a whole)
  try {
    ParamSpec::string("s", "", "text").parse_text("caf\xE9");
    ADD_FAILURE() << "invalid UTF-8 accepted";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("is not valid UTF-8 text"), std::string::npos) << ex.what();
  }
}

TEST_F(GraphLoader, OutputWithUnknownFormat) {
  auto e = error_of("nodes:\n  a: {type: const}\noutputs:\n  a.png: a.out\n");
  EXPECT_NE(e.find("g.yaml:4:3: output 'a.png': cannot write a Number as '.png' (formats: .txt)"), std::string::npos) << e;
}

TEST_F(GraphLoader, SweepValidated) {
  auto e = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}}\nsweep:\n  params:\n    b.iterations: [1, 0]\n");
  EXPECT_NE(e.find("g.yaml:6:23: sweep parameter 'b.iterations' must be in [1, 1000], got 0"), std::string::npos) << e;
}

TEST_F(GraphLoader, SweepTableAndReferenceValidated) {
  const std::string head = "nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}}\nsweep:\n  params:\n    b.iterations: [1, 2]\n";
  auto e = error_of(head + "  table:\n    - [only-a-label]\n");
  EXPECT_NE(e.find("g.yaml:8:7: sweep 'table': expected [LABEL, KEY]"), std::string::npos) << e;
  e = error_of(head + "  reference:\n    columns: [x, y]\n    rows:\n      - [1, 2, 3]\n");
  EXPECT_NE(e.find("g.yaml:10:9: sweep reference row: expected a list of 2 values, one per column"), std::string::npos) << e;
  e = error_of(head + "  refrence: {}\n");
  EXPECT_NE(e.find("g.yaml:7:3: unknown sweep key 'refrence' (valid: params, inputs, table, reference)"), std::string::npos) << e;
  Graph g = load(head + "  table:\n    - [\"#it\", b.iterations]\n  reference:\n    title: paper\n    columns: [x]\n    rows: [[1.5]]\n");
  ASSERT_TRUE(g.sweep);
  ASSERT_EQ(g.sweep->table.size(), 1u);
  EXPECT_EQ(g.sweep->table[0], std::make_pair(std::string("#it"), std::string("b.iterations")));
  EXPECT_EQ(g.sweep->reference_title, "paper");
  ASSERT_EQ(g.sweep->reference_rows.size(), 1u);
  EXPECT_EQ(g.sweep->reference_rows[0][0], 1.5);
}

TEST_F(GraphLoader, DotListsNodesAndWires) {
  Graph g = load("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}}\n");
  auto dot = g.to_dot();
  EXPECT_NE(dot.find("\"a\" -> \"b\""), std::string::npos) << dot;
}

}  // namespace

// --- malformed graph files: every one is a file:line:col ConfigError before anything runs -------

TEST_F(GraphLoader, SelfReferenceIsACycle) {
  auto e = error_of("nodes:\n  x: {type: add, in: {a: x.sum}}\n");
  EXPECT_NE(e.find("g.yaml:2:3: cycle in the graph: x -> x"), std::string::npos) << e;
}

TEST_F(GraphLoader, HugeNumbers) {
  auto e = error_of("nodes:\n  a: {type: const, params: {value: 1e999}}\n");
  EXPECT_NE(e.find("g.yaml:2:36: node 'a' (const): parameter 'value' must be a finite number, got inf"),
            std::string::npos)
      << e;
  e = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}, params: {iterations: 99999999999999999999}}\n");
  EXPECT_NE(e.find("g.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("parameter 'iterations' must be in [1, 1000], got 1e+20"), std::string::npos) << e;
  // an integer beyond 2^63 without a declared maximum: refused, not converted
  auto n = ParamSpec::integer("n", 0, std::nullopt, std::nullopt, "unbounded");
  EXPECT_THROW(n.validate(1e30), std::invalid_argument);
  EXPECT_EQ(n.validate(123.0).get<long long>(), 123);
  // --set with a number JSON cannot hold
  e = error_of("nodes:\n  a: {type: const}\n", {{}, {"a.value=1e999"}});
  EXPECT_NE(e.find("--set a.value=1e999: node 'a' (const): parameter 'value' is out of range"), std::string::npos) << e;
}

TEST_F(GraphLoader, NanAndInfinityParameters) {
  for (const std::string v : {"nan", "NaN", "inf", "-inf", "-Infinity"}) {
    auto e = error_of("nodes:\n  a: {type: const, params: {value: " + v + "}}\n");
    EXPECT_NE(e.find("g.yaml:2:36: node 'a' (const): parameter 'value' must be a finite number"), std::string::npos)
        << v << ": " << e;
  }
  auto e = error_of("nodes:\n  a: {type: const, params: {value: .nan}}\n");
  EXPECT_NE(e.find("g.yaml:2:36:"), std::string::npos) << e;
  e = error_of("nodes:\n  a: {type: const}\n  b: {type: scale, in: {in: a.out}, params: {iterations: inf}}\n");
  EXPECT_NE(e.find("parameter 'iterations' must be an integer, got inf"), std::string::npos) << e;
  auto j = ParamSpec::json("j", nlohmann::json::object(), "structured");
  EXPECT_THROW(j.validate(nlohmann::json::parse("[1, 2]").emplace_back(std::nan(""))), std::invalid_argument);
}

TEST_F(GraphLoader, WrongEncodings) {
  const std::string ok = "nodes:\n  a: {type: const}\n";
  // a UTF-8 byte-order mark is fine
  EXPECT_EQ(load("\xEF\xBB\xBF" + ok).nodes.size(), 1u);
  auto e = error_of(std::string("\xFF\xFEn\0o\0d\0e\0s\0", 12));
  EXPECT_NE(e.find("g.yaml:1:1: the file is UTF-16 encoded"), std::string::npos) << e;
  e = error_of(std::string("\xFE\xFF\0n\0o", 6));
  EXPECT_NE(e.find("g.yaml:1:1: the file is UTF-16 encoded"), std::string::npos) << e;
  e = error_of(std::string("\xFF\xFE\0\0n\0\0\0", 8));
  EXPECT_NE(e.find("g.yaml:1:1: the file is UTF-32 encoded"), std::string::npos) << e;
  e = error_of("nodes:\n  a: {type: const, doc: caf\xE9}\n");  // Latin-1
  EXPECT_NE(e.find("g.yaml:2:28: invalid UTF-8 (byte 0xE9)"), std::string::npos) << e;
  e = error_of("nodes:\n  a: {type: \xC0\xAF}\n");  // an overlong '/'
  EXPECT_NE(e.find("g.yaml:2:13: invalid UTF-8 (byte 0xC0)"), std::string::npos) << e;
  e = error_of(std::string("nodes:\n  a: {type: co\0nst}\n", 26));
  EXPECT_NE(e.find("g.yaml:2:15: NUL byte"), std::string::npos) << e;
  // characters beyond ASCII are fine where a name or doc may hold them
  EXPECT_EQ(load("nodes:\n  a: {type: const, doc: \"caf\xC3\xA9 \xE2\x86\x92 \xF0\x9F\x98\x80\"}\n").nodes.size(), 1u);
}

TEST_F(GraphLoader, SelfReferentialAndExplodingAliases) {
  // an alias inside its own anchor, and aliases that expand to 10^9 values
  auto e = error_of("nodes:\n  a: {type: const, params: {value: &v [1, *v]}}\n");
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;
  std::string laughs = "l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i < 9; ++i)
    laughs += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [" +
              [&] {
                std::string s;
                for (int k = 0; k < 10; ++k) s += (k ? ", *l" : "*l") + std::to_string(i - 1);
                return s;
              }() +
              "]\n";
  e = error_of("description: &d\n  " + [&] {
    std::string s;
    for (char c : laughs) s += c == '\n' ? std::string("\n  ") : std::string(1, c);
    return s;
  }() + "\nnodes:\n  a: {type: const, params: {value: *l8}}\n");
  EXPECT_NE(e.find("g.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than 100000 values"), std::string::npos) << e;
}

TEST_F(GraphLoader, HugeAndSpecialFiles) {
  // 100 MB of YAML is refused from its size, without reading it
  const fs::path big = dir / "big.yaml";
  {
    std::ofstream out(big, std::ios::binary);
    const std::string line = "# " + std::string(1021, 'x') + "\n";
    for (int i = 0; i < 100 * 1024; ++i) out << line;
  }
  try {
    load_graph(big, reg);
    ADD_FAILURE() << "a 100 MB graph loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("big.yaml:1:1: the graph file is 100 MB"), std::string::npos) << e.what();
  }
  fs::remove(big);
  try {
    load_graph(dir, reg);
    ADD_FAILURE() << "a folder loaded as a graph";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(":1:1: not a regular file"), std::string::npos) << e.what();
  }
  auto e = error_of("");
  EXPECT_NE(e.find("g.yaml"), std::string::npos) << e;
  e = error_of("- just\n- a list\n");
  EXPECT_NE(e.find("g.yaml:1:1: a graph file is a map"), std::string::npos) << e;
}
