// bus/limits.h through bus::decode_message: every string and array field at its limit is taken,
// one past it is refused as `oversized`, naming the field, before anyone uses the message.
#include <gtest/gtest.h>

#include "bus/bus.h"
#include "tests/lcm/fuzz.h"

namespace graspflow {
namespace {

// What decode_message says of `msg`'s own encoding: "" when taken, else the reason and message.
template <class Msg>
std::string verdict(const Msg& msg) {
  const std::vector<uint8_t> bytes = testing::encoded(msg);
  Msg back;
  const Status s = bus::decode_message(bytes.data(), static_cast<int>(bytes.size()), back);
  return s.is_ok() ? "" : s.reason() + ": " + s.message();
}

// `set(msg, n)` makes the field n long; at `max` it is taken, at max + 1 refused naming `field`.
template <class Msg, class Set>
void expect_limit(Msg msg, Set set, size_t max, const std::string& field) {
  msg.header.sender = "limits test";
  set(msg, max);
  EXPECT_EQ(verdict(msg), "") << field << " at its limit of " << max;
  set(msg, max + 1);
  const std::string over = verdict(msg);
  EXPECT_EQ(over.rfind("oversized: " + field + ": ", 0), 0u) << field << ": " << over;
}

TEST(FieldLimits, EachStringAndArrayIsTakenAtItsLimitAndRefusedPastIt) {
  const auto text = [](std::string& s, size_t n) { s.assign(n, 'x'); };
  expect_limit(graspflow_msgs::heartbeat_t{}, [&](auto& m, size_t n) { text(m.header.sender, n); }, 128, "header.sender");
  expect_limit(graspflow_msgs::arm_command_t{}, [&](auto& m, size_t n) { text(m.action, n); }, 16, "action");
  expect_limit(graspflow_msgs::arm_command_t{}, [&](auto& m, size_t n) { text(m.phase, n); }, 32, "phase");
  expect_limit(graspflow_msgs::arm_status_t{}, [&](auto& m, size_t n) { text(m.state, n); }, 16, "state");
  expect_limit(graspflow_msgs::arm_status_t{}, [&](auto& m, size_t n) { text(m.last_phase, n); }, 64, "last_phase");
  expect_limit(graspflow_msgs::gripper_command_t{}, [&](auto& m, size_t n) { text(m.action, n); }, 16, "action");
  expect_limit(graspflow_msgs::gripper_status_t{}, [&](auto& m, size_t n) { text(m.state, n); }, 16, "state");
  expect_limit(graspflow_msgs::heartbeat_t{}, [&](auto& m, size_t n) { text(m.state, n); }, 32, "state");
  expect_limit(graspflow_msgs::rejection_t{}, [&](auto& m, size_t n) { text(m.detail, n); }, 512, "detail");
  expect_limit(graspflow_msgs::rejection_t{}, [&](auto& m, size_t n) { text(m.reason, n); }, 32, "reason");
  expect_limit(graspflow_msgs::rejection_t{}, [&](auto& m, size_t n) { text(m.command_sender, n); }, 160, "command_sender");
  expect_limit(graspflow_msgs::image_t{}, [&](auto& m, size_t n) { text(m.encoding, n); }, 16, "encoding");
  expect_limit(
      graspflow_msgs::corners2d_t{},
      [](auto& m, size_t n) {
        m.corners.assign(n, {});
        m.num_corners = static_cast<int32_t>(n);
      },
      256, "corners");
  expect_limit(
      graspflow_msgs::grasp_plan_t{},
      [&](auto& m, size_t n) {
        m.candidates.assign(1, {});
        m.num_candidates = 1;
        text(m.candidates[0].rejected_because, n);
      },
      256, "candidates[].rejected_because");
  expect_limit(graspflow_msgs::world_request_t{}, [&](auto& m, size_t n) { text(m.camera, n); }, 32, "camera");
  // A split graph's links: the frames' ports and their names, the grants' parts.
  expect_limit(
      graspflow_msgs::part_frame_t{},
      [](auto& m, size_t n) {
        m.ports.assign(n, {});
        m.num_ports = static_cast<int32_t>(n);
      },
      64, "ports");
  expect_limit(
      graspflow_msgs::part_frame_t{},
      [&](auto& m, size_t n) {
        m.ports.assign(1, {});
        m.num_ports = 1;
        text(m.ports[0].port, n);
      },
      128, "ports[].port");
  expect_limit(graspflow_msgs::part_credit_t{}, [&](auto& m, size_t n) { text(m.to_part, n); }, 128, "to_part");
  expect_limit(
      graspflow_msgs::foreground_t{},
      [](auto& m, size_t n) {
        m.edges.assign(n, std::vector<float>(6));  // each a point, its tangent and its inward normal
        m.num_edges = static_cast<int32_t>(n);
      },
      1u << 20, "edges");
  // The frame's provenance, in every header: its origin, its calls and their names.
  expect_limit(graspflow_msgs::corners2d_t{}, [&](auto& m, size_t n) { text(m.header.provenance.origin, n); }, 128,
               "header.provenance.origin");
  const auto calls = [](auto& m, size_t n) {
    m.header.provenance.stages.assign(n, {});
    for (auto& c : m.header.provenance.stages) c.process = c.stage = "p";
    m.header.provenance.num_stages = static_cast<int32_t>(n);
  };
  expect_limit(graspflow_msgs::arm_command_t{}, calls, 256, "header.provenance.stages");
  expect_limit(
      graspflow_msgs::image_t{},
      [&](auto& m, size_t n) {
        calls(m, 1);
        text(m.header.provenance.stages[0].stage, n);
      },
      128, "header.provenance.stages[].stage");
  expect_limit(
      graspflow_msgs::world_truth_t{},
      [](auto& m, size_t n) {
        m.grippers.assign(n, {});
        m.num_grippers = static_cast<int32_t>(n);
      },
      8, "grippers");
  expect_limit(graspflow_msgs::tactile_t{}, [&](auto& m, size_t n) { text(m.sensor, n); }, 256, "sensor");
  expect_limit(
      graspflow_msgs::tactile_t{},
      [](auto& m, size_t n) {
        m.rows = static_cast<int32_t>(n);
        m.pdc.assign(n, 0);
        m.tdc.assign(n, 0);
        m.tac.assign(n, 0);
      },
      6000, "pdc");
  expect_limit(
      graspflow_msgs::fabric_class_t{},
      [&](auto& m, size_t n) {
        m.classes = 1;
        m.class_names = {""};
        m.class_ids = {0};
        m.votes = {0};
        m.margins = {0};
        text(m.class_names[0], n);
      },
      64, "class_names[]");
  expect_limit(graspflow_msgs::fabric_class_t{}, [&](auto& m, size_t n) { text(m.why, n); }, 512, "why");
  expect_limit(graspflow_msgs::procedure_state_t{}, [&](auto& m, size_t n) { text(m.state, n); }, 32, "state");
  expect_limit(graspflow_msgs::procedure_state_t{}, [&](auto& m, size_t n) { text(m.reason, n); }, 512, "reason");
}

TEST(FieldLimits, AnImageOverItsBytesIsRefusedBeforeItsPixelsAreUsed) {
  graspflow_msgs::image_t image{};
  image.header.sender = "limits test";
  image.encoding = "bgr8";
  image.data.assign(bus::kMaxImageBytes + 1, 0);
  image.size = static_cast<int32_t>(image.data.size());
  EXPECT_EQ(verdict(image).rfind("oversized: data: ", 0), 0u);
}

}  // namespace
}  // namespace graspflow
