// Where the real test data lies: ../shared/data beside the project (CI has it too).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace graspflow::testing {

/// The path of a file under ../shared/data; fails the test, naming where it looked, if absent.
inline std::string shared_data(const std::string& relative) {
  const std::filesystem::path path = std::filesystem::path(GRASPFLOW_DATA_DIR) / relative;
  EXPECT_TRUE(std::filesystem::exists(path)) << "test data not found: looked for " << path.string()
                                             << " (../shared/data beside the project)";
  return path.string();
}

}  // namespace graspflow::testing
