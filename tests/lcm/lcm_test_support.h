// What the LCM unit tests share: a scratch folder, a fixed key, a valid arm command.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "bus/signing.h"
#include "graspflow_msgs/arm_command_t.hpp"

namespace graspflow::testing {

/// This process's scratch folder; tests/lcm/scratch.cc creates it before the tests and removes it after.
inline std::filesystem::path scratch() {
  return std::filesystem::temp_directory_path() / ("graspflow_bus_" + std::to_string(getpid()));
}

/// A file name in the scratch folder, unique to the running test.
inline std::string temp_path(const std::string& name) {
  return (scratch() / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + name))
      .string();
}

inline std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

inline bus::CommandKey test_key(uint8_t fill = 7) { return bus::CommandKey(std::vector<uint8_t>(32, fill)); }

/// A valid, unsigned arm command.
inline graspflow_msgs::arm_command_t a_command() {
  graspflow_msgs::arm_command_t c{};
  c.header.seq = 3;
  c.header.utime = bus::now_utime();
  c.header.sender = "test";
  c.command_seq = 10;
  c.action = "move";
  c.phase = "approach";
  c.position[0] = 0.5;
  c.position[2] = 1.0;
  c.max_speed = 0.2;
  return c;
}

}  // namespace graspflow::testing
