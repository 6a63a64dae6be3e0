// Source 004's detector: Eq. 1 to 5 on hand-set outputs, the anchor a truth goes to, the losses
// on hand-made predictions, the model file, and a tiny training run that lowers its loss,
// repeats itself from its seed and resumes where it stopped.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "detector/inference.h"
#include "detector/network.h"
#include "detector/training.h"
#include "sim/mixed_pile.h"

namespace graspflow::detector {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = CV_PI / 180;

DetectorConfig small_config() {
  DetectorConfig c;
  c.prior_w = 40;
  c.prior_h = 20;
  return c;
}

// Raw outputs for one image, all zero: every t is 0.
torch::Tensor zero_raw(const DetectorConfig& c) {
  return torch::zeros({c.grid_height(), c.grid_width(), static_cast<int64_t>(c.anchor_deg.size()), c.outputs_per_anchor()});
}

TEST(Decode, Equations1To5OnHandSetOutputs) {
  use_one_torch_thread();
  DetectorConfig c = small_config();
  torch::Tensor raw = zero_raw(c);
  raw[2][3][4][2] = std::log(2.0);  // t_w: twice the prior's width
  raw[2][3][4][0] = 100;            // sigma(t_x) = 1: the cell's right edge
  DecodedBoxes d = decode(raw, c);
  // Cell (c_x, c_y) = (3, 2), stride 16, anchor 4 (90 degrees).
  EXPECT_NEAR(d.x[2][3][4].item<double>(), (1 + 3) * 16, 1e-4);
  EXPECT_NEAR(d.y[2][3][4].item<double>(), (0.5 + 2) * 16, 1e-4);
  EXPECT_NEAR(d.w[2][3][4].item<double>(), 80, 1e-3);
  EXPECT_NEAR(d.h[2][3][4].item<double>(), 20, 1e-4);
  EXPECT_NEAR(d.theta[2][3][4].item<double>(), 90 * kDeg, 1e-6);
  EXPECT_NEAR(d.objectness[2][3][4].item<double>(), 0.5, 1e-6);
  // The angle offset moves within the anchor's 20 degrees; Eq. 5 alone keeps the anchor's.
  raw[2][3][4][4] = 100;
  EXPECT_NEAR(decode(raw, c).theta[2][3][4].item<double>(), 100 * kDeg, 1e-5);
  c.angle_offset = false;
  EXPECT_NEAR(decode(raw, c).theta[2][3][4].item<double>(), 90 * kDeg, 1e-6);
  EXPECT_NEAR(decode(raw, c).theta[0][0][0].item<double>(), 10 * kDeg, 1e-6);
}

TEST(Decode, DetectionsComeBackInTheImagesPixelsAfterSuppression) {
  use_one_torch_thread();
  const DetectorConfig c = small_config();
  torch::Tensor raw = zero_raw(c);
  raw.select(-1, 5).fill_(-20);  // nothing anywhere...
  raw[5][7][1][5] = 10;          // ...but here, sure of it: cell (7, 5), anchor 30 degrees
  raw[5][7][1][6 + 2] = 10;      // a bottle
  raw[5][7][2][5] = 8;           // and a weaker twin at 50 degrees in the same cell
  raw[5][7][2][6 + 2] = 10;
  DetectOptions loose;
  loose.nms_overlap = 0.7;
  const std::vector<mixed::Detection> found = detections_from(raw, c, 2.0, loose);
  ASSERT_EQ(found.size(), 2u) << "RIoU of the same box at 30 and 50 degrees is 1 - sin 20 = 0.66";
  const std::vector<mixed::Detection> kept = detections_from(raw, c, 2.0, DetectOptions{});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].kind, mixed::ObjectKind::bottle);
  EXPECT_NEAR(kept[0].box.x, (0.5 + 7) * 16 * 2, 1e-3);
  EXPECT_NEAR(kept[0].box.y, (0.5 + 5) * 16 * 2, 1e-3);
  EXPECT_NEAR(kept[0].box.w, 80, 1e-3);
  EXPECT_NEAR(kept[0].box.theta, 30 * kDeg, 1e-5);
  EXPECT_GT(kept[0].score, 0.99);
}

TEST(Targets, ATruthGoesToTheAnchorNearestItsAngle) {
  const DetectorConfig c = small_config();
  EXPECT_EQ(responsible_anchor({100, 100, 50, 20, 33 * kDeg}, c, rotated_box::Measure::riou), 1);
  EXPECT_EQ(responsible_anchor({100, 100, 50, 20, 178 * kDeg}, c, rotated_box::Measure::riou), 8);
  EXPECT_EQ(responsible_anchor({100, 100, 50, 20, 1 * kDeg}, c, rotated_box::Measure::ariou), 0);
}

// The raw output that decodes to `box` at its cell and anchor, everything else background.
torch::Tensor raw_for(const rotated_box::Box& box, const DetectorConfig& c, int anchor, double error_px) {
  torch::Tensor raw = zero_raw(c);
  raw.select(-1, 5).fill_(-15);
  const int i = static_cast<int>(box.x / c.stride), j = static_cast<int>(box.y / c.stride);
  const auto logit = [](double p) { return std::log(p / (1 - p)); };
  raw[j][i][anchor][0] = logit(box.x / c.stride - i + error_px / c.stride);
  raw[j][i][anchor][1] = logit(box.y / c.stride - j);
  raw[j][i][anchor][2] = std::log(box.w / c.prior_w);
  raw[j][i][anchor][3] = std::log(box.h / c.prior_h);
  raw[j][i][anchor][4] = logit((box.theta - c.anchor_deg[static_cast<size_t>(anchor)] * kDeg) / (20 * kDeg) + 0.5);
  raw[j][i][anchor][5] = 10;
  raw[j][i][anchor][6] = 10;
  return raw.unsqueeze(0);
}

TEST(Losses, APerfectPredictionCostsNothingAndAWorseOneMore) {
  use_one_torch_thread();
  const DetectorConfig c = small_config();
  mixed::PileObject o;
  o.kind = mixed::ObjectKind::box;
  o.box = {100.3, 70.6, 60, 25, 36 * kDeg};
  o.in_view = true;
  const std::vector<mixed::PileObject> truth{o};
  const std::vector<const std::vector<mixed::PileObject>*> refs{&truth};
  for (BoxLoss loss : {BoxLoss::mse, BoxLoss::gariou, BoxLoss::griou}) {
    const LossTerms perfect = batch_loss(raw_for(o.box, c, 1, 0), refs, c, loss, rotated_box::Measure::riou);
    const LossTerms off = batch_loss(raw_for(o.box, c, 1, 6), refs, c, loss, rotated_box::Measure::riou);
    EXPECT_EQ(perfect.positives, 1);
    EXPECT_NEAR(perfect.box.item<double>(), 0, 1e-4) << to_string(loss);
    EXPECT_GT(off.box.item<double>(), perfect.box.item<double>() + 1e-3) << to_string(loss);
    EXPECT_LT(perfect.objectness.item<double>(), 0.1) << to_string(loss);
  }
  // The gradient of L_GRIoU moves the centre back towards the truth.
  torch::Tensor raw = raw_for(o.box, c, 1, 6).set_requires_grad(true);
  batch_loss(raw, refs, c, BoxLoss::griou, rotated_box::Measure::riou).total.backward();
  const int i = static_cast<int>(o.box.x / c.stride), j = static_cast<int>(o.box.y / c.stride);
  EXPECT_GT(raw.grad()[0][j][i][1][0].item<double>(), 0) << "the prediction is 6 px right: descent moves it left";
}

TEST(Model, TheFileGivesBackTheSameNetwork) {
  use_one_torch_thread();
  torch::manual_seed(3);
  DetectorConfig c = small_config();
  c.prior_w = 51.5;
  RotatedYolo net(c);
  net->eval();
  const fs::path file = fs::temp_directory_path() / ("graspflow_model_" + std::to_string(::getpid()) + ".pt");
  ASSERT_TRUE(save_model(file.string(), net).is_ok());
  Result<RotatedYolo> back = load_model(file.string());
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  EXPECT_DOUBLE_EQ((*back)->config.prior_w, 51.5);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 4, c.input_height, c.input_width});
  EXPECT_TRUE(torch::allclose(net->forward(x), (*back)->forward(x)));
  std::ofstream(file) << "not a model";
  Result<RotatedYolo> bad = load_model(file.string());
  ASSERT_FALSE(bad.is_ok());
  EXPECT_NE(bad.status().message().find(file.string() + ": cannot read the model"), std::string::npos);
  fs::remove(file);
}

// A few piles on disk, drawn once for the training tests.
class TinyTraining : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("graspflow_train_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    for (const char* f : {"color", "depth", "labels", "truth"}) fs::create_directories(dir_ / "train" / f);
    sim::MixedPileSettings settings;
    settings.towels = false;  // seconds saved; the training does not care
    for (int i = 0; i < 4; ++i) {
      std::mt19937_64 rng(100 + i);
      Result<sim::MixedPileView> v = sim::render_mixed_pile(settings, rng);
      ASSERT_TRUE(v.is_ok());
      char name[16];
      std::snprintf(name, sizeof name, "%06d", i);
      cv::Mat mm;
      v->depth_m.convertTo(mm, CV_16U, 1000);
      cv::imwrite((dir_ / "train" / "color" / (std::string(name) + ".png")).string(), v->bgr);
      cv::imwrite((dir_ / "train" / "depth" / (std::string(name) + ".png")).string(), mm);
      ASSERT_TRUE(mixed::write_truth((dir_ / "train" / "truth" / (std::string(name) + ".yml")).string(), v->truth).is_ok());
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  TrainOptions options(const std::string& name, int epochs) const {
    TrainOptions o;
    o.data = dir_.string();
    o.out = (dir_ / name).string();
    o.epochs = epochs;
    o.batch = 2;
    o.learning_rate = 3e-3;
    o.threads = 1;
    o.plot = false;
    o.seed = 5;
    return o;
  }
  static fs::path dir_;
};
fs::path TinyTraining::dir_;

TEST_F(TinyTraining, LowersTheLossRepeatsFromItsSeedAndResumes) {
  Result<TrainSummary> a = train(options("a.pt", 12));
  ASSERT_TRUE(a.is_ok()) << a.status().message();
  ASSERT_EQ(a->epoch_loss.size(), 12u);
  EXPECT_LT(a->epoch_loss.back(), 0.7 * a->epoch_loss.front()) << a->epoch_loss.front() << " -> " << a->epoch_loss.back();
  // Stopped after eight epochs, then resumed: the same as twelve at once.
  TrainOptions first = options("b.pt", 12);
  first.stop_after = 8;
  Result<TrainSummary> b = train(first);
  ASSERT_TRUE(b.is_ok()) << b.status().message();
  EXPECT_EQ(b->epochs_run, 8);
  EXPECT_NEAR(b->epoch_loss[0], a->epoch_loss[0], 1e-6) << "the same seed";
  TrainOptions resumed = options("b.pt", 12);
  resumed.resume = true;
  Result<TrainSummary> c = train(resumed);
  ASSERT_TRUE(c.is_ok()) << c.status().message();
  EXPECT_EQ(c->epochs_run, 4);
  ASSERT_EQ(c->epoch_loss.size(), 12u);
  EXPECT_NEAR(c->epoch_loss.back(), a->epoch_loss.back(), 1e-4 * a->epoch_loss.back());
  // Nothing to resume from is named.
  TrainOptions none = options("never.pt", 2);
  none.resume = true;
  Result<TrainSummary> d = train(none);
  ASSERT_FALSE(d.is_ok());
  EXPECT_NE(d.status().message().find("never.pt.history.tsv: cannot read it"), std::string::npos) << d.status().message();
}

// The shipped model on piles it never saw (seeds far from the data set's): most of the objects it
// is asked for are found, of the right kind, by RIoU 0.5.
TEST(ShippedModel, FindsTheObjectsOfFreshPiles) {
  use_one_torch_thread();
  Result<RotatedYolo> net = load_model(std::string(GRASPFLOW_SOURCE_DIR) + "/models/mixed_detector.pt");
  ASSERT_TRUE(net.is_ok()) << net.status().message();
  int asked = 0, found = 0, false_ones = 0;
  for (uint64_t seed = 900001; seed < 900007; ++seed) {
    std::mt19937_64 rng(seed);
    Result<sim::MixedPileView> v = sim::render_mixed_pile(sim::MixedPileSettings{}, rng);
    ASSERT_TRUE(v.is_ok());
    const std::vector<mixed::Detection> boxes = detect(*net, v->bgr, v->depth_m, DetectOptions{});
    std::vector<char> used(boxes.size(), 0);
    for (const mixed::PileObject& o : v->truth.objects) {
      if (!o.detectable(mixed::kMaxHidden)) continue;
      ++asked;
      for (size_t b = 0; b < boxes.size(); ++b)
        if (!used[b] && boxes[b].kind == o.kind && rotated_box::overlap(rotated_box::Measure::riou, boxes[b].box, o.box) >= 0.5) {
          used[b] = 1;
          ++found;
          break;
        }
    }
    for (char u : used) false_ones += u ? 0 : 1;
  }
  std::printf("found %d of %d objects asked for; %d boxes matched none\n", found, asked, false_ones);
  EXPECT_GE(found, 0.6 * asked);
  EXPECT_LE(false_ones, asked / 2 + 1);
}

}  // namespace
}  // namespace graspflow::detector
