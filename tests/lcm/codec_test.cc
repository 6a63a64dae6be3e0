// The payloads as LCM messages and back.
#include <gtest/gtest.h>

#include <chrono>

#include "stages/lcm_codec.h"
#include "tests/lcm/lcm_test_support.h"

namespace graspflow {
namespace {

using namespace graspflow::testing;
using namespace std::chrono_literals;

// --- codecs -----------------------------------------------------------------------------------

TEST(Codec, ImagesComeBackPixelForPixelInPngAndBgr8) {
  vision::Image image;
  image.bgr = cv::Mat(31, 47, CV_8UC3);
  cv::randu(image.bgr, 0, 255);
  for (const std::string enc : {"png", "bgr8"}) {
    const auto m = vision::to_message(image, vision::make_header(5, "t"), enc);
    EXPECT_EQ(m.size, static_cast<int>(m.data.size()));
    auto back = vision::from_message(m);
    ASSERT_TRUE(back) << enc << ": " << back.message();
    EXPECT_EQ(cv::norm(back->bgr, image.bgr, cv::NORM_INF), 0) << enc;
  }
  auto bad = vision::to_message(image, vision::make_header(5, "t"), "bgr8");
  bad.data.pop_back();
  const auto short_data = vision::from_message(bad);
  ASSERT_FALSE(short_data);
  EXPECT_NE(short_data.message().find("carries 4370 bytes, not 4371"), std::string::npos) << short_data.message();
  bad.encoding = "yuv";
  const auto unknown = vision::from_message(bad);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.message().find("unknown encoding 'yuv'"), std::string::npos) << unknown.message();
}

TEST(Codec, CornersAndGraspPlansKeepEveryField) {
  vision::Corners2D corners(1);
  corners[0].tip = {10, 20};
  corners[0].ray_a = {1, 0};
  corners[0].ray_b = {0, 1};
  corners[0].size = 33;
  corners[0].inliers = 44;
  const auto m = vision::to_message(corners, vision::make_header(9, "me"));
  EXPECT_EQ(m.header.seq, 9);
  EXPECT_EQ(m.header.sender, "me");
  EXPECT_NEAR(static_cast<double>(m.header.utime), static_cast<double>(bus::now_utime()), 5e6);
  const auto back = vision::from_message(m);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].tip, corners[0].tip);
  EXPECT_EQ(back[0].inliers, 44);

  vision::GraspCandidates grasps(2);
  grasps[1].feasible = true;
  grasps[1].checked = true;
  grasps[0].rejected_because = "table: ...";
  grasps[1].base_position = {1, 2, 3};
  const auto plan = vision::to_message(grasps, vision::make_header(1, "me"));
  ASSERT_EQ(plan.num_candidates, 2);
  EXPECT_EQ(plan.candidates[0].rejected_because, "table: ...");
  EXPECT_TRUE(plan.candidates[1].feasible);
  EXPECT_EQ(plan.candidates[1].base_position[2], 3);
}

TEST(Codec, RotatedBoxesKeepTheirKindAngleAndCentre) {
  vision::RotatedBoxes boxes;
  boxes.image = {640, 480};
  vision::RotatedBoxDetection d;
  d.detection.box = {320.5, 200.25, 120, 40, 1.25};
  d.detection.kind = mixed::ObjectKind::bottle;
  d.detection.score = 0.875;
  d.centre_m = {0.01, -0.02, 0.7};
  d.has_centre = true;
  boxes.boxes = {d, vision::RotatedBoxDetection{}};
  const auto m = vision::to_message(boxes, vision::make_header(3, "me"));
  // Through the wire and back, as lcm-spy and any subscriber see it.
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  ASSERT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  graspflow_msgs::rotated_boxes_t back;
  ASSERT_EQ(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  EXPECT_EQ(back.width, 640);
  ASSERT_EQ(back.num_boxes, 2);
  EXPECT_EQ(back.boxes[0].kind, "bottle");
  EXPECT_DOUBLE_EQ(back.boxes[0].score, 0.875);
  EXPECT_DOUBLE_EQ(back.boxes[0].centre_px[1], 200.25);
  EXPECT_DOUBLE_EQ(back.boxes[0].size_px[0], 120);
  EXPECT_DOUBLE_EQ(back.boxes[0].angle_rad, 1.25);
  EXPECT_TRUE(back.boxes[0].has_centre);
  EXPECT_DOUBLE_EQ(back.boxes[0].centre_m[2], 0.7);
  EXPECT_FALSE(back.boxes[1].has_centre);
  EXPECT_EQ(back.boxes[1].kind, "box");
}

TEST(Codec, AFramesProvenanceTravelsInTheHeaderAndComesBackWithItsSendTime) {
  Provenance p{1000, "graspflow/camera", {}};
  for (int i = 0; i < 300; ++i) p.stages.push_back({"graspflow/camera", "s" + std::to_string(i), 2000 + i, 2001 + i});
  const graspflow_msgs::header_t h = vision::make_header(7, "graspflow/camera/publish", p);
  EXPECT_EQ(h.seq, 7);
  EXPECT_EQ(h.provenance.capture_utime, 1000);
  // More calls than a message holds: the newest 256, which the limits take.
  ASSERT_EQ(h.provenance.num_stages, 256);
  EXPECT_EQ(h.provenance.stages.front().stage, "s44");
  EXPECT_EQ(h.provenance.stages.back().stage, "s299");
  EXPECT_TRUE(bus::within_limits(h).is_ok());

  const Provenance back = vision::arrived_with(h);
  EXPECT_EQ(back.capture_utime, 1000);
  EXPECT_EQ(back.origin, "graspflow/camera");
  ASSERT_EQ(back.stages.size(), 256u);
  EXPECT_EQ(back.stages.back().end_utime, 2300);
  EXPECT_EQ(back.sent_utime, h.utime) << "when the message was made: the hop's start";

  // A message of no frame, or from a sender that keeps none, starts a fresh record.
  const Provenance none = vision::arrived_with(vision::make_header(8, "camera"));
  EXPECT_EQ(none.capture_utime, 0);
  EXPECT_TRUE(none.stages.empty());
  EXPECT_EQ(none.sent_utime, 0);
}

}  // namespace
}  // namespace graspflow
