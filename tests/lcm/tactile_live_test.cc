// A live fingertip over real LCM: `graspflow tactile train` writes a model, the gripper driver's
// simulated fingertip rubs the cloth it holds (a real recording of a bath towel) onto
// GRASPFLOW_GRIPPER_TACTILE, and `graspflow run graphs/fabric.yaml` listening there names the
// fabric on GRASPFLOW_FABRIC. A rub with nothing held is refused.
#include <gtest/gtest.h>

#include <filesystem>

#include "drivers/client/robot_client.h"
#include "graspflow_msgs/fabric_class_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "tests/lcm/eventually.h"
#include "tests/lcm/processes.h"

namespace graspflow {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using graspflow::testing::eventually;
using graspflow::testing::Latest;
using graspflow::testing::Process;

class TactileLive : public testing::ScratchTest {
 protected:
  TactileLive() : ScratchTest("graspflow_tactile_live") {}
};

TEST_F(TactileLive, ARubOnTheBusIsClassifiedByTheGraph) {
  // Cotton (2), bath towel (3) and steel (20): six recordings each.
  const fs::path data = dir_ / "data";
  for (int m : {2, 3, 20}) {
    const std::string folder = "mat" + std::to_string(m);
    fs::create_directories(data / folder);
    for (int t = 1; t <= 6; ++t) {
      const std::string name = folder + "_" + std::to_string(t) + "_bio.csv";
      fs::copy_file(fs::path(GRASPFLOW_SOURCE_DIR) / "../shared/data/biotac-slide" / folder / name, data / folder / name);
    }
  }
  const std::string model = (dir_ / "model.yml").string();
  Process train({GRASPFLOW_BIN, "tactile", "train", "--data", data.string(), "--out", model},
                (dir_ / "train.log").string());
  ASSERT_EQ(train.wait(120s), 0) << train.log_text();

  Latest<graspflow_msgs::gripper_status_t> status(*bus_, "GRASPFLOW_GRIPPER_STATUS");
  Latest<graspflow_msgs::fabric_class_t> fabric(*bus_, "GRASPFLOW_FABRIC");
  Process gripper({GRASPFLOW_GRIPPER_DRIVER, "--lcm-url", url_, "--key-file", key_path_, "--tactile-recordings",
                   data.string(), "--tactile-material", "3", "--rub-s", "0.1"},
                  (dir_ / "gripper.log").string());
  Process run({GRASPFLOW_BIN, "run", std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/fabric.yaml", "--lcm-url", url_,
               "--quiet", "--set", "capture.data=", "--set", "capture.channel=GRASPFLOW_GRIPPER_TACTILE", "--set",
               "capture.frames=1", "--set", "capture.timeout_s=120", "--set", "classify.model=" + model},
              (dir_ / "run.log").string());
  ASSERT_TRUE(eventually([&] { return status.count() > 0; }, 20s)) << gripper.log_text();

  drivers::PlannerPresence planner(bus_, *key_, "tactile test planner");
  drivers::GripperClient client(bus_, "GRASPFLOW_GRIPPER", *key_, "tactile test planner");
  const Status open_rub = client.rub();
  ASSERT_FALSE(open_rub.is_ok());
  EXPECT_EQ(open_rub.reason(), "not_holding") << open_rub.message();

  ASSERT_TRUE(client.close(20).is_ok()) << gripper.log_text();
  ASSERT_TRUE(client.status()->holding);
  // The run may still be starting: rub until a verdict comes (each rub is one window).
  const bool classified = eventually(
      [&] {
        const Status rubbed = client.rub();
        EXPECT_TRUE(rubbed.is_ok()) << rubbed.message();
        return eventually([&] { return fabric.count() > 0; }, 2s);
      },
      90s);
  ASSERT_TRUE(classified) << "no verdict on GRASPFLOW_FABRIC\n" << run.log_text() << gripper.log_text();
  const auto verdict = *fabric.last();
  EXPECT_TRUE(verdict.classified) << verdict.why;
  EXPECT_EQ(verdict.true_material_id, 3);
  EXPECT_EQ(verdict.material_id, 3) << "classified as " << verdict.material;
  EXPECT_EQ(verdict.classes, 3);
  EXPECT_EQ(verdict.votes[1], 2);  // the bath towel won both of its pairs
  EXPECT_EQ(run.wait(60s), 0) << run.log_text();
}

}  // namespace
}  // namespace graspflow
