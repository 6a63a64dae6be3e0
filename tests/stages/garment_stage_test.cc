// Spread garments as a graph runs them (source 003, section 4.2): segment.table on the shipped
// images of garments on a wooden table against their true outlines, garment.landmarks finding
// a towel's corners within a centimetre and every garment's category by lowest cost, and the
// errors each stage and capture.image_dir give.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/engine/run_graph.h"
#include "tests/engine/test_stages.h"
#include "garment/dataset.h"
#include "garment/matching.h"
#include "stages/opencv_threads.h"
#include "stages/payload/garment.h"
#include "stages/segment/table.h"

namespace graspflow::vision {
namespace {

const std::string kSource = GRASPFLOW_SOURCE_DIR;
const std::string kShipped = kSource + "/tests/data/spread_garments";

std::vector<garment::GarmentSample> shipped() {
  auto samples = garment::read_dataset(kShipped);
  EXPECT_TRUE(samples.is_ok()) << samples.message();
  return samples.is_ok() ? *samples : std::vector<garment::GarmentSample>{};
}

TEST(TableSegment, TheGarmentIsToldFromAWoodenTableByTheTablesOwnColours) {
  use_engine_threads_only();
  for (const garment::GarmentSample& s : shipped()) {
    const cv::Mat image = cv::imread(s.image, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << s.image;
    double confidence = 0;
    auto mask = TableSegment::segment(image, nullptr, TableSegment::Settings{}, &confidence);
    ASSERT_TRUE(mask.is_ok()) << mask.message();
    const cv::Mat truth = garment::outline_mask(s.shape, image.size());
    const double iou = static_cast<double>(cv::countNonZero(*mask & truth)) / cv::countNonZero(*mask | truth);
    EXPECT_GT(iou, 0.97) << s.image << " (" << s.shape.category << ", " << s.cloth << ")";
    EXPECT_GT(confidence, 0.5) << s.image;
  }
  // The empty table: nothing stands out of its own colours.
  const cv::Mat image = cv::imread(shipped().front().image, cv::IMREAD_COLOR);
  const cv::Mat wood = image(cv::Rect(0, 0, image.cols, 60)).clone();
  auto empty = TableSegment::segment(wood, nullptr, TableSegment::Settings{});
  ASSERT_TRUE(empty.is_ok());
  EXPECT_LT(cv::countNonZero(*empty), wood.total() / 100) << "a strip of bare table is table";
  // Learned once from a photograph of the bare table instead (here the image's left and right
  // bands, bare wood across every plank): the same garment.
  cv::Mat bare(image.size(), CV_8U, cv::Scalar(0));
  bare(cv::Rect(0, 0, 60, image.rows)).setTo(255);
  bare(cv::Rect(image.cols - 60, 0, 60, image.rows)).setTo(255);
  auto colours = TableSegment::learn_table(image, bare, TableSegment::Settings{});
  ASSERT_TRUE(colours.is_ok()) << colours.message();
  const garment::GarmentSample towel = shipped().front();
  auto mask = TableSegment::segment(image, &*colours, TableSegment::Settings{});
  ASSERT_TRUE(mask.is_ok());
  const cv::Mat truth = garment::outline_mask(towel.shape, image.size());
  EXPECT_GT(static_cast<double>(cv::countNonZero(*mask & truth)) / cv::countNonZero(*mask | truth), 0.95);
}

/// The shipped graph with a sink on the landmarks, on the shipped four images.
std::vector<Packet> run_landmarks(const std::string& extra_params = "") {
  testing::PacketLog::get().clear();
  const std::string yaml = "graph: garments\npipeline: { depth: 4, workers: 2, mode: offline }\nstages:\n"
                           "  capture: { type: capture.image_dir, params: { dir: " + kShipped + "/images } }\n"
                           "  segment: { type: segment.table, in: { image: capture.image } }\n"
                           "  landmarks: { type: garment.landmarks, in: { foreground: segment.foreground }, "
                           "params: { models: " + kSource + "/models/garments.yaml" + extra_params + " } }\n"
                           "  keep: { type: test.keep, in: { in: landmarks.landmarks }, params: { log: garments } }\n";
  const RunResult r = testing::run_text(yaml);
  EXPECT_TRUE(r.status.is_ok()) << r.status.message();
  return testing::PacketLog::get().packets("garments");
}

TEST(GarmentLandmarks, TheShippedModelsFindATowelsCornersWithinACentimetreAndEachCategory) {
  const std::vector<garment::GarmentSample> truth = shipped();
  const std::vector<Packet> found = run_landmarks();
  ASSERT_EQ(found.size(), truth.size());
  auto models = garment::GarmentModels::read(kSource + "/models/garments.yaml");
  ASSERT_TRUE(models.is_ok()) << models.message();
  for (size_t i = 0; i < truth.size(); ++i) {
    const GarmentLandmarks& g = found[i].get<GarmentLandmarks>();
    EXPECT_EQ(g.category, truth[i].shape.category) << "the model of lowest cost, image " << i;
    ASSERT_EQ(g.costs.size(), 4u);
    EXPECT_EQ(g.costs.front().first, g.category);
    if (g.category != truth[i].shape.category) continue;
    std::vector<cv::Point2d> points;
    for (const GarmentLandmark& l : g.landmarks) points.push_back(l.pixel);
    const std::vector<double> errors =
        garment::landmark_errors(*models->find(g.category), points, truth[i].shape.landmarks);
    for (size_t v = 0; v < errors.size(); ++v) {
      const double cm = errors[v] * truth[i].cm_per_px;
      // A towel's corners within a centimetre (the issue); every landmark of the others within
      // three (a pair of trousers' crotch lies at the tip of a narrow slit: docs/garments.md).
      EXPECT_LT(cm, g.category == "towel" ? 1.0 : 3.0) << g.category << " " << g.landmarks[v].name;
    }
    // On the table plane: (pixel - centre) * 0.9 mm.
    const GarmentLandmark& l = g.landmarks.front();
    EXPECT_NEAR(l.table_m.x, (l.pixel.x - 640) * 0.0009, 1e-12);
    EXPECT_NEAR(l.table_m.y, (l.pixel.y - 512) * 0.0009, 1e-12);
  }
  // The towel's corners can each be grasped from its edge, closest to perpendicular first.
  const GarmentLandmarks& towel = found[0].get<GarmentLandmarks>();
  for (const GarmentLandmark& l : towel.landmarks) EXPECT_FALSE(l.grasp_approaches.empty()) << l.name;
}

TEST(GarmentLandmarks, AGivenCategoryIsTheOnlyModelTriedAndBadSettingsSayWhatIsWrong) {
  const std::vector<Packet> towels = run_landmarks(", category: towel");
  ASSERT_EQ(towels.size(), 4u);
  for (const Packet& p : towels) {
    EXPECT_EQ(p.get<GarmentLandmarks>().category, "towel");
    EXPECT_EQ(p.get<GarmentLandmarks>().costs.size(), 1u);
  }
  const std::string base = "graph: garments\nstages:\n"
                           "  capture: { type: capture.image_dir, params: { dir: " + kShipped + "/images } }\n"
                           "  segment: { type: segment.table, in: { image: capture.image } }\n";
  RunResult missing = testing::run_text(base + "  landmarks: { type: garment.landmarks, in: { foreground: "
                                               "segment.foreground }, params: { models: /nonexistent.yaml } }\n");
  EXPECT_NE(missing.status.message().find("/nonexistent.yaml: cannot read it"), std::string::npos)
      << missing.status.message();
  RunResult sock = testing::run_text(base + "  landmarks: { type: garment.landmarks, in: { foreground: "
                                            "segment.foreground }, params: { models: " + kSource +
                                     "/models/garments.yaml, category: sock } }\n");
  EXPECT_NE(sock.status.message().find("unknown garment category 'sock' (known: towel, trousers"), std::string::npos)
      << sock.status.message();
  RunResult table = testing::run_text("graph: t\nstages:\n  capture: { type: capture.image_dir, params: { dir: " +
                                      kShipped + "/images } }\n  segment: { type: segment.table, in: { image: "
                                      "capture.image }, params: { table: /no/table.png } }\n");
  EXPECT_NE(table.status.message().find("table '/no/table.png': cannot read it as an image"), std::string::npos)
      << table.status.message();
}

TEST(ImageDir, FramesComeInTheirNumbersOrderAndACutShortFileEndsTheRunNamingIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("graspflow_image_dir_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const cv::Mat grey(20, 30, CV_8UC3, cv::Scalar(90, 90, 90));
  for (int n : {3, 10, 7}) cv::imwrite((dir / ("view_" + std::to_string(n) + ".png")).string(), grey);
  testing::PacketLog::get().clear();
  const std::string yaml = "graph: d\nstages:\n  capture: { type: capture.image_dir, params: { dir: " + dir.string() +
                           ", start: 1 } }\n  keep: { type: test.keep, in: { in: capture.info }, params: { log: info } }\n";
  RunResult r = testing::run_text(yaml);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const std::vector<Packet> info = testing::PacketLog::get().packets("info");
  ASSERT_EQ(info.size(), 2u) << "start: 1 skips view_3";
  EXPECT_EQ(info[0].get<FrameInfo>().index, 7);
  EXPECT_EQ(info[1].get<FrameInfo>().index, 10);
  // view_10 cut short: the run fails naming it, after view_7 went through.
  const auto cut = dir / "view_10.png";
  const auto size = std::filesystem::file_size(cut);
  std::filesystem::resize_file(cut, size / 2);
  testing::PacketLog::get().clear();
  r = testing::run_text(yaml);
  EXPECT_NE(r.status.message().find(cut.string()), std::string::npos) << r.status.message();
  EXPECT_EQ(testing::PacketLog::get().packets("info").size(), 1u);
  EXPECT_EQ(r.stats.frames_failed, 1u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace graspflow::vision
