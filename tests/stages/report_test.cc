// report.results: what an output carried, said after the run; a required one that carried
// nothing fails the run.
#include <gtest/gtest.h>

#include "stages/payload/corners.h"
#include "stages/payload/image.h"
#include "stages/report/describe.h"
#include "tests/engine/run_graph.h"

namespace graspflow::testing {
namespace {

std::string report_of(const RunResult& r, const std::string& stage) {
  for (const auto& [name, text] : r.reports)
    if (name == stage) return text;
  return "(no report from " + stage + ")";
}

TEST(ResultsReport, CountsTheFramesAnOutputCarriedAndListsThem) {
  const RunResult r = run_text(R"(
stages:
  src:    { type: debug.counter, params: { frames: 10 } }
  gate:   { type: test.gate, in: { in: src.out }, params: { every: 3 } }
  report: { type: report.results, in: { in: gate.out }, params: { max_lines: 2 } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  // Frames 0, 3, 6 and 9 pass the gate; a tick has no describer, so it is only counted.
  EXPECT_EQ(report_of(r, "report"),
            "on 4 of 10 frames\nframe 0: (a payload this report cannot describe)\n"
            "frame 3: (a payload this report cannot describe)\n... and 2 more frames");
}

TEST(ResultsReport, AnOutputThatCarriedNothingSaysSoAndFailsTheRunWhenRequired) {
  const std::string graph = R"(
pipeline: { on_error: drop_frame }
stages:
  src:    { type: debug.counter, params: { frames: 7 } }
  fail:   { type: debug.fail_on, in: { in: src.out }, params: { frames: "0" } }
  gate:   { type: test.gate, in: { in: fail.out }, params: { every: 1000 } }
  report: { type: report.results, in: { in: gate.out }, params: { require: REQUIRE } }
)";
  std::string optional = graph, required = graph;
  optional.replace(optional.find("REQUIRE"), 7, "false");
  required.replace(required.find("REQUIRE"), 7, "true");
  // Frame 0 would pass any gate: it fails first, and a failed frame reaches no report.
  const RunResult quiet = run_text(optional);
  EXPECT_TRUE(quiet.status.is_ok()) << quiet.status.message();
  EXPECT_EQ(report_of(quiet, "report"), "nothing, in any of 6 frames");
  const RunResult failed = run_text(required);
  ASSERT_FALSE(failed.status.is_ok());
  EXPECT_EQ(failed.status.message(),
            "stage 'report' failed to close: no frame of 6 carried anything (require: true)");
  EXPECT_EQ(report_of(failed, "report"), "nothing, in any of 6 frames") << "the report is still made";
}

TEST(Describe, CornersAndGraspsAreDescribedByWhereTheyAre) {
  vision::Corner2D c;
  c.tip = {812, 430};
  c.ray_a = {1, 0};
  c.ray_b = {0, 1};
  c.size = 520;
  EXPECT_EQ(*report::describe(Packet::make(vision::Corners2D{c}, 0, {})), "1 corner: tip (812, 430) px, 520 px, 90 deg");
  vision::GraspCandidate g;
  g.position = {0.1, -0.2, 1.05};
  g.approach = {0, 0, 1};
  EXPECT_EQ(*report::describe(Packet::make(vision::GraspCandidates{g}, 0, {})),
            "1 grasp: at (0.100, -0.200, 1.050) m, approach (0.00, 0.00, 1.00) in the camera frame");
  g.checked = true;
  g.feasible = false;
  g.rejected_because = "workspace: too far";
  g.base_position = {0.5, 0, 0.3};
  g.base_approach = {1, 0, 0};
  EXPECT_EQ(*report::describe(Packet::make(vision::GraspCandidates{g}, 0, {})),
            "1 grasp: at (0.500, 0.000, 0.300) m, approach (1.00, 0.00, 0.00) in the base frame, infeasible: "
            "workspace: too far");
  vision::Image im{cv::Mat(122, 163, CV_8UC3), "left.png"};
  EXPECT_EQ(*report::describe(Packet::make(im, 0, {})), "a 163x122 image from left.png");
  EXPECT_FALSE(report::describe(Packet::make(int{3}, 0, {}))) << "a type without a describer";
}

}  // namespace
}  // namespace graspflow::testing
