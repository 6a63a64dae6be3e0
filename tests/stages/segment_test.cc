// segment.chroma_key on a drawn cloth against green: the mask, the boundary points, the
// components kept, and masks read from files.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stages/payload/image.h"
#include "stages/segment/chroma_key.h"

namespace graspflow::vision {
namespace {

const std::vector<cv::Point> kCloth{{300, 120}, {900, 200}, {820, 700}, {260, 640}};

cv::Mat scene() {
  cv::Mat image(800, 1200, CV_8UC3, cv::Scalar(40, 170, 40));  // green
  cv::fillConvexPoly(image, kCloth, cv::Scalar(60, 60, 200));  // a red cloth
  cv::circle(image, cv::Point(1100, 80), 6, cv::Scalar(200, 200, 200), -1);  // a speck
  return image;
}

Foreground segment(const cv::Mat& image, const std::string& source = "", const std::string& mask_dir = "") {
  ChromaKeySegment stage;
  const Contract contract = ChromaKeySegment::contract();
  Params p = Params::defaults(contract.params);
  p.set("mask_dir", mask_dir);
  EXPECT_TRUE(stage.open(p).is_ok());
  std::vector<std::vector<Packet>> in{{Packet::make(Image{image, source}, 0, Clock::now())}};
  FrameContext ctx(contract, 0, Clock::now(), std::move(in), nullptr);
  EXPECT_TRUE(stage.process(ctx).is_ok());
  return ctx.outputs()[0].empty() ? Foreground{} : ctx.outputs()[0].get<Foreground>();
}

TEST(ChromaKey, MaskIsTheClothAndTheSpeckIsDropped) {
  const Foreground fg = segment(scene());
  cv::Mat truth = cv::Mat::zeros(800, 1200, CV_8U);
  cv::fillConvexPoly(truth, kCloth, cv::Scalar(255));
  const double both = cv::countNonZero(truth & fg.mask), either = cv::countNonZero(truth | fg.mask);
  EXPECT_GT(both / either, 0.995);
  EXPECT_EQ(fg.mask.at<uchar>(80, 1100), 0) << "the speck is not the largest component";
  const cv::Rect box = cv::boundingRect(truth);
  EXPECT_LE(std::abs(fg.box.x - box.x) + std::abs(fg.box.y - box.y), 2);
  EXPECT_LE(std::abs(fg.box.width - box.width) + std::abs(fg.box.height - box.height), 2);
}

TEST(ChromaKey, BoundaryPointsLieOnTheEdgeWithInwardNormalsAndUnitTangents) {
  const Foreground fg = segment(scene());
  ASSERT_GT(fg.edges.size(), 2000u);
  for (size_t i = 0; i < fg.edges.size(); i += 37) {
    const EdgePoint& e = fg.edges[i];
    EXPECT_NEAR(cv::norm(e.direction), 1.0, 1e-4);
    EXPECT_NEAR(e.direction.dot(e.inward), 0.0, 1e-4);
    // Within a pixel or two of the drawn outline (the corners are rounded by the smoothing).
    EXPECT_LT(std::abs(cv::pointPolygonTest(kCloth, e.position, true)), 3.0);
    const cv::Point inside(cvRound(e.position.x + 6 * e.inward.x), cvRound(e.position.y + 6 * e.inward.y));
    EXPECT_EQ(fg.mask.at<uchar>(inside), 255) << "the inward normal points into the cloth";
  }
}

TEST(ChromaKey, NoForegroundCarriesNothing) {
  const Foreground fg = segment(cv::Mat(200, 200, CV_8UC3, cv::Scalar(40, 170, 40)));
  EXPECT_TRUE(fg.mask.empty());
}

TEST(ChromaKey, MaskFilesReplaceKeying) {
  const auto dir = std::filesystem::temp_directory_path() / ("graspflow_masks_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  cv::Mat mask = cv::Mat::zeros(800, 1200, CV_8U);
  cv::rectangle(mask, cv::Rect(100, 100, 300, 200), cv::Scalar(255), -1);
  cv::imwrite((dir / "left_0007.png").string(), mask);
  const Foreground fg = segment(scene(), "/somewhere/left/left_0007.png", dir.string());
  EXPECT_EQ(fg.box, cv::Rect(100, 100, 300, 200));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace graspflow::vision
