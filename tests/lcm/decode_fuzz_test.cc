// decode_message(), which every message a graspflow process reads from the bus goes through:
// no packet, however malformed, escapes it as an exception, and bytes beyond a message's own
// encoding are refused. 100,000 malformed packets per type the processes subscribe to.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <random>
#include <string>

#include "bus/bus.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/gripper_command_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/heartbeat_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/part_credit_t.hpp"
#include "graspflow_msgs/part_frame_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"
#include "tests/lcm/eventually.h"
#include "graspflow_msgs/tactile_t.hpp"
#include "tests/lcm/fuzz.h"
#include "tests/lcm/lcm_test_support.h"

namespace graspflow::testing {
namespace {

constexpr int kPerType = 100000;

graspflow_msgs::header_t header() {
  graspflow_msgs::header_t h;
  h.seq = 7;
  h.utime = bus::now_utime();
  h.sender = "fuzz";
  return h;
}

template <class Msg>
struct Valid;
template <>
struct Valid<graspflow_msgs::arm_command_t> {
  static graspflow_msgs::arm_command_t make() { return a_command(); }
};
template <>
struct Valid<graspflow_msgs::gripper_command_t> {
  static graspflow_msgs::gripper_command_t make() {
    graspflow_msgs::gripper_command_t c{};
    c.header = header();
    c.action = "close";
    c.width_m = 0.01;
    return c;
  }
};
template <>
struct Valid<graspflow_msgs::heartbeat_t> {
  static graspflow_msgs::heartbeat_t make() {
    graspflow_msgs::heartbeat_t h{};
    h.header = header();
    h.state = "idle";
    return h;
  }
};
template <>
struct Valid<graspflow_msgs::arm_status_t> {
  static graspflow_msgs::arm_status_t make() {
    graspflow_msgs::arm_status_t s{};
    s.header = header();
    s.state = "at_goal";
    s.last_phase = "lift";
    return s;
  }
};
template <>
struct Valid<graspflow_msgs::gripper_status_t> {
  static graspflow_msgs::gripper_status_t make() {
    graspflow_msgs::gripper_status_t s{};
    s.header = header();
    s.state = "closed";
    return s;
  }
};
template <>
struct Valid<graspflow_msgs::rejection_t> {
  static graspflow_msgs::rejection_t make() {
    graspflow_msgs::rejection_t r{};
    r.header = header();
    r.driver = "graspflow-arm-driver";
    r.channel = "GRASPFLOW_ARM_COMMAND";
    r.command_sender = "planner";
    r.reason = "stale";
    r.detail = "old";
    return r;
  }
};
template <>
struct Valid<graspflow_msgs::image_t> {
  static graspflow_msgs::image_t make() {
    graspflow_msgs::image_t m{};
    m.header = header();
    m.width = 4;
    m.height = 2;
    m.encoding = "bgr8";
    m.data.assign(24, 100);
    m.size = 24;
    return m;
  }
};

template <>
struct Valid<graspflow_msgs::tactile_t> {
  static graspflow_msgs::tactile_t make() {
    graspflow_msgs::tactile_t m{};
    m.header = header();
    m.sensor = "fuzz/fingertip";
    m.row_hz = 100;
    m.material = -1;
    m.trial = -1;
    m.rows = 3;
    m.pdc = m.tdc = m.tac = {1, 2, 3};
    m.pac.assign(66, 7);
    m.pac_count = 66;
    m.electrodes.assign(57, 9);
    m.electrode_count = 57;
    return m;
  }
};

template <>
struct Valid<graspflow_msgs::part_frame_t> {
  static graspflow_msgs::part_frame_t make() {
    graspflow_msgs::part_frame_t m{};
    m.header = header();
    m.graph = "fuzz";
    m.from_part = "a";
    m.to_part = "b";
    m.session = 77;
    m.sent = 3;
    graspflow_msgs::port_packet_t p{};
    p.port = "source.out";
    p.lcm_type = "graspflow_msgs.image_t";
    p.data = encoded(Valid<graspflow_msgs::image_t>::make());
    p.size = static_cast<int32_t>(p.data.size());
    m.ports = {p, graspflow_msgs::port_packet_t{}};  // the second carried nothing
    m.num_ports = 2;
    return m;
  }
};

template <>
struct Valid<graspflow_msgs::part_credit_t> {
  static graspflow_msgs::part_credit_t make() {
    graspflow_msgs::part_credit_t m{};
    m.header = header();
    m.graph = "fuzz";
    m.from_part = "a";
    m.to_part = "b";
    m.session = 77;
    m.accounted = 4;
    m.granted = 8;
    return m;
  }
};

template <class T>
class DecodeFuzz : public ::testing::Test {};
using Subscribed = ::testing::Types<graspflow_msgs::arm_command_t, graspflow_msgs::gripper_command_t,
                                    graspflow_msgs::heartbeat_t, graspflow_msgs::arm_status_t,
                                    graspflow_msgs::gripper_status_t, graspflow_msgs::rejection_t,
                                    graspflow_msgs::image_t, graspflow_msgs::tactile_t,
                                    graspflow_msgs::part_frame_t, graspflow_msgs::part_credit_t>;
TYPED_TEST_SUITE(DecodeFuzz, Subscribed);

TYPED_TEST(DecodeFuzz, NoMalformedPacketEscapesAndTrailingBytesAreRefused) {
  const auto valid = encoded(Valid<TypeParam>::make());
  TypeParam msg;
  ASSERT_TRUE(bus::decode_message(valid.data(), static_cast<int>(valid.size()), msg).is_ok());

  auto longer = valid;
  longer.insert(longer.end(), 64, 0x5a);
  const Status trailing = bus::decode_message(longer.data(), static_cast<int>(longer.size()), msg);
  EXPECT_EQ(trailing.reason(), "non_canonical") << trailing.message();

  const auto zero = zero_length_string(valid);
  const Status short_string = bus::decode_message(zero.data(), static_cast<int>(zero.size()), msg);
  EXPECT_EQ(short_string.reason(), "malformed") << "the 28-byte packet that aborted every process";

  std::mt19937_64 rng(21);
  std::map<std::string, int> verdicts;
  for (int i = 0; i < kPerType; ++i) {
    const auto packet = malformed_variant(valid, static_cast<uint64_t>(i), rng);
    TypeParam out;
    Status s = Status::ok();
    ASSERT_NO_THROW(s = bus::decode_message(packet.data(), static_cast<int>(packet.size()), out)) << "variant " << i;
    ++verdicts[s.is_ok() ? "ok" : s.reason()];
  }
  // Cut and grown packets can never decode exactly; flipped bytes in a value may.
  EXPECT_GE(verdicts["malformed"], kPerType / 5) << "every cut packet at least";
  EXPECT_GE(verdicts["non_canonical"], kPerType / 10) << "every grown packet that still decodes";
  this->RecordProperty("ok", verdicts["ok"]);
  this->RecordProperty("malformed", verdicts["malformed"]);
  this->RecordProperty("non_canonical", verdicts["non_canonical"]);
}

// A payload carried inside a split graph's part_frame_t is decoded by decode_carried_message
// (no second encoding to compare): guarded the same, so no variant escapes or reads past its end.
TEST(DecodeCarried, NoMalformedPayloadEscapesAndCutOrGrownOnesAreRefused) {
  const auto valid = encoded(Valid<graspflow_msgs::image_t>::make());
  std::mt19937_64 rng(22);
  int refused = 0;
  for (int i = 0; i < kPerType; ++i) {
    const auto packet = malformed_variant(valid, static_cast<uint64_t>(i), rng);
    graspflow_msgs::image_t out;
    Status s = Status::ok();
    ASSERT_NO_THROW(s = bus::decode_carried_message(packet.data(), static_cast<int>(packet.size()), out)) << i;
    if (!s.is_ok()) ++refused;
    if (packet.size() != valid.size()) EXPECT_FALSE(s.is_ok()) << "variant " << i << " is cut or grown";
  }
  EXPECT_GE(refused, kPerType / 3);
}

// A replay with "test\0x" as its sender would have its own sequence numbers at the driver
// while its signature (over the message as re-encoded, "test") still verified: bytes that do
// not re-encode to themselves are refused.
TEST(DecodeMessage, AStringWithANulInsideIsNotCanonical) {
  graspflow_msgs::arm_command_t c = a_command();  // sender "test"
  auto bytes = encoded(c);
  // Fingerprint 8, seq 8, utime 8, then the sender's length (big-endian) and "test\0".
  ASSERT_EQ(bytes[27], 5);
  bytes[27] = 7;
  const uint8_t tail[] = {'x', 0};
  bytes.insert(bytes.begin() + 28 + 5, tail, tail + 2);
  graspflow_msgs::arm_command_t out;
  const Status s = bus::decode_message(bytes.data(), static_cast<int>(bytes.size()), out);
  EXPECT_EQ(s.reason(), "non_canonical") << s.message();
}

TEST(BusMalformed, ARefusedMessageIsCountedByChannelAndReasonAndTheHandlerNeverSeesIt) {
  auto opened = bus::LcmBus::open("memq://");
  ASSERT_TRUE(opened) << opened.message();
  const auto bus = *opened;
  std::atomic<int> handled{0};  // written on the bus's dispatch thread
  auto sub = bus->subscribe<graspflow_msgs::heartbeat_t>(
      "FUZZ_HEARTBEAT", [&](const graspflow_msgs::heartbeat_t&, const bus::LcmBus::Received&) { ++handled; });
  const auto valid = encoded(Valid<graspflow_msgs::heartbeat_t>::make());
  const auto zero = zero_length_string(valid);
  auto longer = valid;
  longer.push_back(0);
  bus->publish_raw("FUZZ_HEARTBEAT", zero.data(), static_cast<unsigned>(zero.size()));
  bus->publish_raw("FUZZ_HEARTBEAT", longer.data(), static_cast<unsigned>(longer.size()));
  bus->publish_raw("FUZZ_HEARTBEAT", valid.data(), static_cast<unsigned>(valid.size()));
  ASSERT_TRUE(eventually([&] { return bus->decode_failures() == 2 && handled == 1; })) << handled.load();
  const auto counts = bus->malformed();
  EXPECT_EQ(counts.at("FUZZ_HEARTBEAT").at("malformed"), 1u);
  EXPECT_EQ(counts.at("FUZZ_HEARTBEAT").at("non_canonical"), 1u);
}

}  // namespace
}  // namespace graspflow::testing
