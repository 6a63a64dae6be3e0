// Every load error a graph file can have, each reported at its line and column, before any
// frame runs.
#include <gtest/gtest.h>

#include "tests/engine/run_graph.h"

namespace graspflow::testing {
namespace {

/// The single diagnostic of loading `yaml`; fails unless there is exactly one.
Diagnostic only_error(const std::string& yaml, const Overrides& overrides = {}) {
  Diagnostics d = load_errors(yaml, overrides);
  EXPECT_EQ(d.size(), 1u) << d.str();
  return d.empty() ? Diagnostic{} : d.list()[0];
}

void expect_error(const std::string& yaml, int line, int column, const std::string& text) {
  Diagnostic d = only_error(yaml);
  EXPECT_EQ(d.where.file, "test.yaml");
  EXPECT_EQ(d.where.line, line) << d.str();
  EXPECT_EQ(d.where.column, column) << d.str();
  EXPECT_NE(d.message.find(text), std::string::npos) << d.str();
}

const char* kGood = R"(graph: good
pipeline: { depth: 3, workers: 2, mode: offline, on_error: drop_frame }
stages:
  src:  { type: debug.counter, params: { frames: 10 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 0.5 } }
  sink: { type: debug.check_order, in: { in: { from: work.out, capacity: 2, policy: drop_oldest, supersede: true } } }
)";

TEST(GraphFile, GoodFileLoadsInTopologicalOrderWithSettings) {
  auto g = graph_from_text(kGood);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->name, "good");
  EXPECT_EQ(g->pipeline.depth, 3);
  EXPECT_EQ(g->pipeline.on_error, ErrorPolicy::DropFrame);
  ASSERT_EQ(g->stages.size(), 3u);
  EXPECT_EQ(g->stages[g->source].name, "src");
  EXPECT_EQ(std::get<double>(*g->stages[1].params.find("ms")), 0.5);
  EXPECT_EQ(g->stages[2].concurrency, Concurrency::Serial);
  ASSERT_EQ(g->edges.size(), 2u);
  EXPECT_EQ(g->edges[0].capacity, 3);  // default: the pipeline depth
  EXPECT_EQ(g->edges[0].policy, QueuePolicy::Block);
  EXPECT_EQ(g->edges[1].capacity, 2);
  EXPECT_EQ(g->edges[1].policy, QueuePolicy::DropOldest);
  EXPECT_FALSE(g->edges[0].supersede);
  EXPECT_TRUE(g->edges[1].supersede);
}

TEST(GraphFile, StagesWrittenOutOfOrderAreSortedTopologically) {
  auto g = graph_from_text(R"(
stages:
  sink: { type: debug.check_order, in: { in: work.out } }
  work: { type: debug.busy, in: { in: src.out } }
  src:  { type: debug.counter }
)");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->stages[0].name, "src");
  EXPECT_EQ(g->stages[1].name, "work");
  EXPECT_EQ(g->stages[2].name, "sink");
}

TEST(GraphFile, SerialWhenParameterMakesTheStageSerial) {
  auto g = graph_from_text(R"(
stages:
  src:  { type: debug.counter }
  work: { type: debug.busy, in: { in: src.out }, params: { serial: true } }
)");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->stages[1].concurrency, Concurrency::Serial);
}

TEST(GraphFileErrors, YamlSyntax) {
  expect_error("stages:\n  src: { type: debug.counter\n  x: 1\n", 3, 4, "YAML syntax");
}

TEST(GraphFileErrors, UnknownStageTypeWithSuggestion) {
  expect_error("stages:\n  src: { type: debug.countr }\n", 2, 16,
               "stage 'src': unknown stage type 'debug.countr'; did you mean 'debug.counter'?");
}

TEST(GraphFileErrors, UnknownInputPort) {
  expect_error(
      "stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: src.out, extra: src.out } }\n", 3,
      45, "stage 'w': debug.busy has no input 'extra' (inputs: in)");
}

TEST(GraphFileErrors, UnknownOutputPort) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: src.output } }\n", 3,
               36, "stage 'w' input 'in': stage 'src' (debug.counter) has no output 'output' (outputs: out)");
}

TEST(GraphFileErrors, UnknownProducerStage) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: nope.out } }\n", 3, 36,
               "stage 'w' input 'in': no stage 'nope'");
}

TEST(GraphFileErrors, UnknownParameterWithSuggestion) {
  expect_error("stages:\n  src: { type: debug.counter, params: { frame: 3 } }\n", 2, 41,
               "stage 'src': debug.counter has no parameter 'frame'; did you mean 'frames'?");
}

TEST(GraphFileErrors, TypeMismatchNamesBothTypes) {
  expect_error("stages:\n  src: { type: test.text_source }\n  w: { type: debug.busy, in: { in: src.out } }\n", 3, 36,
               "stage 'w' input 'in' takes tick but src.out gives text");
}

TEST(GraphFileErrors, ParameterOfTheWrongType) {
  expect_error("stages:\n  src: { type: debug.counter, params: { frames: many } }\n", 2, 49,
               "parameter 'frames' expects an int, got 'many'");
}

TEST(GraphFileErrors, ParameterOutOfRange) {
  expect_error("stages:\n  src: { type: debug.counter, params: { rate: -5 } }\n", 2, 47,
               "parameter 'rate' = -5 is out of range [0, 1e+06]");
}

TEST(GraphFileErrors, ParameterNotInItsChoices) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: src.out }, params: { mode: "
               "nap } }\n",
               3, 63, "parameter 'mode' must be one of spin|sleep, got 'nap'");
}

TEST(GraphFileErrors, RequiredInputLeftUnconnected) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy }\n", 3, 3,
               "stage 'w': required input 'in' (tick) is not connected");
}

TEST(GraphFileErrors, DuplicateStageName) {
  expect_error("stages:\n  src: { type: debug.counter }\n  src: { type: debug.counter }\n", 3, 3,
               "duplicate stage name 'src'");
}

TEST(GraphFileErrors, Cycle) {
  expect_error(R"(stages:
  src: { type: debug.counter }
  a:   { type: test.join, in: { a: src.out, b: c.out } }
  b:   { type: debug.busy, in: { in: a.out } }
  c:   { type: debug.busy, in: { in: b.out } }
)",
               3, 3, "stage 'a' is on a cycle: a -> b -> c -> a");
}

TEST(GraphFileErrors, UnknownKey) {
  expect_error("stages:\n  src: { type: debug.counter, parms: {} }\n", 2, 31,
               "unknown key 'parms' in stage 'src' (expected one of: in, params, process, type)");
}

TEST(GraphFileErrors, DepthOutOfRange) {
  expect_error("pipeline: { depth: 65 }\nstages:\n  src: { type: debug.counter }\n", 1, 20,
               "pipeline: parameter 'depth' = 65 is out of range [1, 64]");
}

TEST(GraphFileErrors, PrefetchOutOfRange) {
  expect_error("pipeline: { prefetch: -1 }\nstages:\n  src: { type: debug.counter }\n", 1, 23,
               "pipeline: parameter 'prefetch' = -1 is out of range [0, 64]");
}

TEST(GraphFileErrors, BadQueuePolicy) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: { from: src.out, policy: "
               "lose } } }\n",
               3, 61, "policy' must be one of block|drop_oldest|drop_newest, got 'lose'");
}

TEST(GraphFileErrors, SupersedeIsABool) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: { from: src.out, supersede: "
               "often } } }\n",
               3, 64, "expects true or false, got 'often'");
}

TEST(GraphFileErrors, FromIsNotStageDotPort) {
  expect_error("stages:\n  src: { type: debug.counter }\n  w: { type: debug.busy, in: { in: src } }\n", 3, 36,
               "expected STAGE.PORT, got 'src'");
}

TEST(GraphFileErrors, TwoSources) {
  expect_error("stages:\n  a: { type: debug.counter }\n  b: { type: debug.counter }\n", 3, 3,
               "stage 'b': a second source; a graph has exactly one (the first is 'a')");
}

TEST(GraphFileErrors, EveryErrorIsReportedAtOnce) {
  Diagnostics d = load_errors(R"(stages:
  src: { type: debug.counter, params: { frames: x } }
  w:   { type: debug.busy, in: { in: src.out }, params: { ms: -1, color: red } }
  v:   { type: debug.nothing }
)");
  ASSERT_EQ(d.size(), 4u) << d.str();
  EXPECT_EQ(d.list()[0].where.line, 2);
  EXPECT_EQ(d.list()[1].where.line, 3);
  EXPECT_EQ(d.list()[3].where.line, 4);
  EXPECT_NE(d.str().find("test.yaml:2:49: error: stage 'src': parameter 'frames' expects an int"), std::string::npos)
      << d.str();
}

TEST(GraphFileOverrides, SetReplacesAParameterAndIsCheckedTheSameWay) {
  Overrides o;
  o.sets = {"work.ms=2.5", "pipeline.workers=3"};
  o.section_sets = {{"pipeline", "depth", "7", "--depth 7"}};
  auto g = graph_from_text(kGood, o);
  ASSERT_TRUE(g);
  EXPECT_EQ(std::get<double>(*g->stages[1].params.find("ms")), 2.5);
  EXPECT_EQ(g->pipeline.depth, 7);
  EXPECT_EQ(g->pipeline.workers, 3) << "--set SECTION.KEY where no stage has that name";

  o.sets = {"work.ms=fast"};
  Diagnostic d = only_error(kGood, o);
  EXPECT_EQ(d.str(), "command line: --set work.ms=fast: error: stage 'work': parameter 'ms' expects a finite "
                     "number, got 'fast'");
}

TEST(GraphFileOverrides, SetOnAnUnknownStageOrParameter) {
  Overrides o;
  o.sets = {"nope.ms=1"};
  EXPECT_NE(only_error(kGood, o).message.find("no stage 'nope'"), std::string::npos);
  o.sets = {"work.speed=1"};
  EXPECT_NE(only_error(kGood, o).message.find("debug.busy has no parameter 'speed'"), std::string::npos);
  o.sets = {"work-ms"};
  EXPECT_NE(only_error(kGood, o).message.find("expected --set STAGE.PARAM=VALUE"), std::string::npos);
}

TEST(GraphFileOverrides, DepthAndWorkersAreRangeChecked) {
  Overrides o;
  o.section_sets = {{"pipeline", "depth", "0", "--depth 0"}};
  EXPECT_EQ(only_error(kGood, o).str(),
            "command line: --depth 0: error: pipeline: parameter 'depth' = 0 is out of range [1, 64]");
  o.section_sets = {{"pipeline", "workers", "two", "--workers two"}};
  EXPECT_EQ(only_error(kGood, o).str(),
            "command line: --workers two: error: pipeline: parameter 'workers' expects an int, got 'two'");
}

}  // namespace
}  // namespace graspflow::testing
