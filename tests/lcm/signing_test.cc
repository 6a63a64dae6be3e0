// Command signing and the drivers' command guard.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>

#include "bus/signed_screen.h"
#include "bus/signing.h"
#include "drivers/common/guard.h"
#include "graspflow_msgs/arm_status_t.hpp"
#include "tests/lcm/eventually.h"
#include "tests/lcm/lcm_test_support.h"

namespace graspflow {
namespace {

using namespace graspflow::testing;
using namespace std::chrono_literals;

// --- signing ----------------------------------------------------------------------------------

TEST(Signing, ASignedCommandVerifiesAndAnyChangedFieldDoesNot) {
  const auto key = test_key();
  auto c = a_command();
  EXPECT_TRUE(bus::unsigned_command(c));
  key.sign(c);
  EXPECT_FALSE(bus::unsigned_command(c));
  EXPECT_TRUE(key.verify(c));

  auto moved = c;
  moved.position[0] += 1e-9;
  EXPECT_FALSE(key.verify(moved));
  auto renumbered = c;
  renumbered.command_seq += 1;
  EXPECT_FALSE(key.verify(renumbered));
  auto resent = c;
  resent.header.utime += 1;
  EXPECT_FALSE(key.verify(resent));
  EXPECT_FALSE(test_key(8).verify(c)) << "another key must not verify it";
}

TEST(Signing, KeyFilesAreCheckedWithTheFileAndPlace) {
  const auto missing = bus::CommandKey::load(temp_path("missing"));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("cannot read the key file"), std::string::npos) << missing.message();
  const auto short_key = bus::CommandKey::load(write_file("short", "abcd\n"));
  ASSERT_FALSE(short_key);
  EXPECT_NE(short_key.message().find(":1: the key has 2 bytes; at least 32"), std::string::npos) << short_key.message();
  const auto bad = bus::CommandKey::load(write_file("bad", std::string(30, 'a') + "zz" + std::string(32, 'a')));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find(":1:31: not a hexadecimal digit"), std::string::npos) << bad.message();

  const std::string text = *bus::CommandKey::generate_file_text();
  EXPECT_EQ(text.size(), 65u);
  EXPECT_NE(text, *bus::CommandKey::generate_file_text());
  auto key = bus::CommandKey::load(write_file("good", text));
  ASSERT_TRUE(key) << key.message();
  auto c = a_command();
  key->sign(c);
  EXPECT_TRUE(key->verify(c));
}

// --- the command guard ------------------------------------------------------------------------

TEST(CommandGuard, RejectsUnsignedForgedStaleFutureReplayedAndPlannerLostCommands) {
  auto opened = bus::LcmBus::open("memq://");
  ASSERT_TRUE(opened) << opened.message();
  const std::shared_ptr<bus::LcmBus> bus = *opened;
  std::mutex m;
  std::vector<graspflow_msgs::rejection_t> published;
  auto sub = bus->subscribe<graspflow_msgs::rejection_t>(
      "TEST_REJECTED", [&](const graspflow_msgs::rejection_t& r, const bus::LcmBus::Received&) {
        std::lock_guard lock(m);
        published.push_back(r);
      });
  drivers::CommandGuard guard("test-driver", bus, "TEST_REJECTED", test_key(), {0.5, 0.05}, 0);
  const auto key = test_key();

  auto c = a_command();
  EXPECT_EQ(guard.screen(c, true).reason(), "unsigned");
  test_key(9).sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "forged");
  c.header.utime = bus::now_utime() - 2'000'000;
  key.sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "stale");
  c.header.utime = bus::now_utime() + 2'000'000;
  key.sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "future");
  {
    // A 1 MB sender is refused before anything is printed or published, and never copied whole.
    auto huge = c;
    huge.header.sender.assign(1 << 20, 's');
    key.sign(huge);
    EXPECT_EQ(guard.screen(huge, true).reason(), "oversized");
    const std::string shown = drivers::clipped(huge.header.sender);
    EXPECT_LT(shown.size(), 100u);
    EXPECT_NE(shown.find("(1048576 bytes)"), std::string::npos) << shown;
  }
  {
    // A guard of a driver's run refuses a command that names another run, before its freshness.
    drivers::CommandGuard run("test-driver", bus, "TEST_REJECTED", test_key(), {0.5, 0.05}, 42);
    auto other = c;
    other.boot_id = 41;
    key.sign(other);
    EXPECT_EQ(run.screen(other, true).reason(), "other_boot");
    other.boot_id = 42;
    other.header.utime = bus::now_utime();
    key.sign(other);
    EXPECT_TRUE(run.screen(other, true).is_ok());
  }
  c.header.utime = bus::now_utime();
  key.sign(c);
  EXPECT_EQ(guard.screen(c, false).reason(), "planner_lost");
  EXPECT_TRUE(guard.screen(c, true).is_ok());
  guard.accept(c.header, c.command_seq);
  EXPECT_EQ(guard.screen(c, true).reason(), "replayed") << "the same command again";
  c.command_seq -= 1;
  key.sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "replayed") << "an older one";
  c.command_seq += 2;
  key.sign(c);
  EXPECT_TRUE(guard.screen(c, true).is_ok());
  c.header.sender = "another planner";
  c.command_seq = 1;
  key.sign(c);
  EXPECT_TRUE(guard.screen(c, true).is_ok()) << "sequence numbers are per sender";

  EXPECT_EQ(guard.reject(c.header, 5, "CH", "stale", "old"), 1);
  EXPECT_EQ(guard.reject(c.header, 6, "CH", "stale", "old"), 2);
  EXPECT_EQ(guard.rejected(), 2);
  EXPECT_EQ(guard.accepted(), 1);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(m);
    return published.size() == 2;
  }));
  std::lock_guard lock(m);
  EXPECT_EQ(published[1].reason, "stale");
  EXPECT_EQ(published[1].rejected_total, 2);
  EXPECT_EQ(published[1].command_seq, 6);
  EXPECT_EQ(published[1].command_sender, "another planner");
}

// What the planner believes of a driver: only signed, fresh, new status messages.
TEST(SignedScreen, AStatusIsBelievedOnlyWhenSignedFreshAndNew) {
  const auto key = test_key();
  bus::SignedScreen screen(key, {0.5, 0.05});
  graspflow_msgs::arm_status_t s{};
  s.header.sender = "graspflow-arm-driver";
  s.header.seq = bus::now_utime();
  s.header.utime = bus::now_utime();
  s.state = "at_goal";
  s.at_goal = true;
  EXPECT_EQ(screen.screen(s, s.header.seq).reason(), "unsigned");
  test_key(9).sign(s);
  EXPECT_EQ(screen.screen(s, s.header.seq).reason(), "forged") << "a fake 'at goal' from a process without the key";
  key.sign(s);
  ASSERT_TRUE(screen.screen(s, s.header.seq).is_ok());
  screen.accept(s.header, s.header.seq);
  EXPECT_EQ(screen.screen(s, s.header.seq).reason(), "replayed");
  s.header.seq += 1;
  s.header.utime -= 2'000'000;
  key.sign(s);
  EXPECT_EQ(screen.screen(s, s.header.seq).reason(), "stale");
  s.header.utime = bus::now_utime();
  s.header.sender.assign(200, 'x');
  key.sign(s);
  EXPECT_EQ(screen.screen(s, s.header.seq).reason(), "oversized");
}

}  // namespace
}  // namespace graspflow
