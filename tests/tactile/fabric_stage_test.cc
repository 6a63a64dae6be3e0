// capture.tactile and classify.fabric in a graph: recordings in, one verdict per recording out,
// a window without contact reported rather than guessed, and the stages' load-time errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "stages/payload/tactile.h"
#include "tactile/training.h"
#include "tests/engine/run_graph.h"
#include "tests/engine/test_stages.h"
#include "tests/stages/shared_data.h"

namespace graspflow::tactile {
namespace {

namespace fs = std::filesystem;

class FabricStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("graspflow_fabric_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "data" / "mat3");
    fs::create_directories(dir_ / "data" / "mat20");
    // Bath towel (3) and steel (20): eight recordings each, five to train.
    std::vector<RecordingFile> files;
    for (int m : {3, 20})
      for (int t = 1; t <= 8; ++t) {
        const std::string name = "mat" + std::to_string(m) + "_" + std::to_string(t) + "_bio.csv";
        const fs::path to = dir_ / "data" / ("mat" + std::to_string(m)) / name;
        fs::copy_file(graspflow::testing::shared_data("biotac-slide/mat" + std::to_string(m) + "/" + name), to,
                      fs::copy_options::overwrite_existing);
        files.push_back({to.string(), m, t});
      }
    TrainingOptions options;
    options.ks = {16};
    options.max_correlations = {1.0};
    options.cs = {10};
    options.gamma_scales = {0.5};
    auto samples = load_samples(files, options.contact, 1);
    ASSERT_TRUE(samples) << samples.message();
    auto model = train_model(*samples, split_by_recording(files, 0.6, 1, 0), options, [](const std::string&) {});
    ASSERT_TRUE(model) << model.message();
    ASSERT_TRUE(model->save((dir_ / "model.yml").string()).is_ok());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override { testing::PacketLog::get().clear(); }

  static std::string graph(const std::string& capture_params) {
    return "graph: fabric_test\n"
           "pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }\n"
           "stages:\n"
           "  capture:  { type: capture.tactile, params: { " + capture_params + " } }\n"
           "  classify: { type: classify.fabric, in: { tactile: capture.tactile }, params: { model: " +
           (dir_ / "model.yml").string() + " } }\n"
           "  keep:     { type: test.keep, in: { in: classify.fabric }, params: { log: fabric } }\n";
  }
  static fs::path dir_;
};
fs::path FabricStage::dir_;

TEST_F(FabricStage, OneVerdictPerRecordingWithItsVotes) {
  const RunResult r = testing::run_text(graph("data: " + (dir_ / "data").string()));
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto packets = testing::PacketLog::get().packets("fabric");
  ASSERT_EQ(packets.size(), 16u);
  int correct = 0;
  for (const Packet& p : packets) {
    const FabricClass& f = p.get<FabricClass>();
    ASSERT_TRUE(f.classified) << f.why;
    ASSERT_EQ(f.class_ids, (std::vector<int>{3, 20}));
    EXPECT_EQ(f.votes[f.winner], 1);  // two classes: one pair, one vote
    EXPECT_TRUE(f.true_material_id == 3 || f.true_material_id == 20);
    correct += f.material_id == f.true_material_id;
  }
  // A towel and steel: the held-out six must all be right, and the ten it trained on.
  EXPECT_EQ(correct, 16);
}

TEST_F(FabricStage, MaterialsFilterAndNoContactIsReported) {
  const RunResult only_steel = testing::run_text(graph("data: " + (dir_ / "data").string() + ", materials: \"20\""));
  ASSERT_TRUE(only_steel.status.is_ok());
  EXPECT_EQ(testing::PacketLog::get().packets("fabric").size(), 8u);
  testing::PacketLog::get().clear();

  // A recording whose finger never presses: a verdict that says so, not a guess.
  std::string csv = "timestamp,tdc,tac,pdc";
  for (int i = 1; i <= 22; ++i) csv += ",pac" + std::to_string(i);
  for (int i = 1; i <= 19; ++i) csv += ",ele" + std::to_string(i);
  csv += "\n";
  for (int r = 0; r < 300; ++r) {
    csv += std::to_string(r * 0.01);
    for (int i = 0; i < 44; ++i) csv += ",5";
    csv += "\n";
  }
  const fs::path idle = dir_ / "mat3_99_bio.csv";
  std::ofstream(idle) << csv;
  const RunResult r = testing::run_text(graph("data: " + idle.string()));
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto packets = testing::PacketLog::get().packets("fabric");
  ASSERT_EQ(packets.size(), 1u);
  const FabricClass& f = packets[0].get<FabricClass>();
  EXPECT_FALSE(f.classified);
  EXPECT_EQ(f.material_id, -1);
  EXPECT_NE(f.why.find("never presses"), std::string::npos) << f.why;
}

TEST_F(FabricStage, LoadErrorsNameWhatIsWrong) {
  const Diagnostics both = testing::load_errors(graph("data: x, channel: Y"));
  ASSERT_FALSE(both.empty());
  EXPECT_NE(both.str().find("give one"), std::string::npos) << both.str();
  const RunResult no_folder = testing::run_text(graph("data: /nonexistent/recordings"));
  ASSERT_FALSE(no_folder.status.is_ok());
  EXPECT_NE(no_folder.status.message().find("/nonexistent/recordings"), std::string::npos);
  const RunResult bad_list = testing::run_text(graph("data: " + (dir_ / "data").string() + ", materials: \"3,x\""));
  ASSERT_FALSE(bad_list.status.is_ok());
  EXPECT_NE(bad_list.status.message().find("'x' is not a material number"), std::string::npos)
      << bad_list.status.message();
}

}  // namespace
}  // namespace graspflow::tactile
