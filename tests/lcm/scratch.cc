// The LCM unit tests' scratch folder, made before the first test and removed after the last.
#include <filesystem>

#include "tests/lcm/lcm_test_support.h"

namespace {

class ScratchFolder : public ::testing::Environment {
 public:
  void SetUp() override { std::filesystem::create_directories(graspflow::testing::scratch()); }
  void TearDown() override { std::filesystem::remove_all(graspflow::testing::scratch()); }
};
const auto* const g_scratch = ::testing::AddGlobalTestEnvironment(new ScratchFolder);

}  // namespace
