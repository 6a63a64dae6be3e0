#include "stages/detect/rotated_boxes.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "mixed/draw.h"
#include "stages/opencv_threads.h"
#include "stages/payload/depth.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

Contract RotatedBoxesStage::contract() {
  Contract c("detect.rotated_boxes", "Rigid objects of a mixed pile as rotated boxes, by source 004's RGB-D detector");
  c.implements("source 004, section III-B (YOLOv3 with rotational anchors, Eq. 1-5; NMS by RIoU, Eq. 7)");
  c.input<Image>("image", "the colour image (capture.rgbd_dir's left)");
  c.input<DepthImage>("depth", "the depth registered to it");
  c.output<RotatedBoxes>("boxes", "the objects, best score first, in image px, with the 3-D point at each centre; "
                                  "nothing when none scores above the threshold");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void RotatedBoxesStage::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::model, "model", "", "the model file, from graspflow detector train");
  s.add(&Settings::score_threshold, "score_threshold", "", "objectness times the kind's probability").range(0, 1);
  s.add(&Settings::nms_overlap, "nms_overlap", "", "a box overlapping a better one by more than this is dropped")
      .range(0, 1);
  s.add_choice(&Settings::nms_measure, "nms_measure", "the overlap of the suppression",
               {{"riou", rotated_box::Measure::riou}, {"ariou", rotated_box::Measure::ariou}, {"iou", rotated_box::Measure::iou}});
  s.add(&Settings::max_boxes, "max_boxes", "", "at most this many boxes per frame").range(1, 1000);
}

Status RotatedBoxesStage::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  detector::use_one_torch_thread();
  Result<detector::RotatedYolo> net = detector::load_model(settings_.model);
  if (!net) return net.status();
  net_ = *net;
  options_.score_threshold = settings_.score_threshold;
  options_.nms_overlap = settings_.nms_overlap;
  options_.nms_measure = settings_.nms_measure;
  options_.max_detections = static_cast<int>(settings_.max_boxes);
  // One blank frame now, on the opening thread: libtorch and oneDNN build their kernels and
  // caches on a first call, which would otherwise make the first frame slow and happen on
  // whichever workers come first, at once.
  const cv::Size input(net_->config.input_width, net_->config.input_height);
  (void)detector::detect(net_, cv::Mat(input, CV_8UC3, cv::Scalar::all(0)), cv::Mat(input, CV_32F, cv::Scalar(0)), options_);
  return debug_.open(p);
}

namespace {

// The median reading of the middle half of the box, as a 3-D point.
bool centre_point(const DepthImage& depth, const rotated_box::Box& box, cv::Vec3d& out) {
  rotated_box::Box middle = box;
  middle.w /= 2;
  middle.h /= 2;
  std::vector<cv::Point2f> corners;
  for (const cv::Point2d& p : rotated_box::corners(middle)) corners.emplace_back(p);
  const cv::Rect bounds = cv::boundingRect(corners) & cv::Rect(0, 0, depth.metres.cols, depth.metres.rows);
  const double c = std::cos(box.theta), s = std::sin(box.theta);
  std::vector<float> readings;
  for (int y = bounds.y; y < bounds.y + bounds.height; ++y)
    for (int x = bounds.x; x < bounds.x + bounds.width; ++x) {
      const double dx = x - box.x, dy = y - box.y;
      if (std::abs(dx * c + dy * s) > middle.w / 2 || std::abs(-dx * s + dy * c) > middle.h / 2 || !depth.has(x, y)) continue;
      readings.push_back(depth.metres.at<float>(y, x));
    }
  if (readings.empty()) return false;
  std::nth_element(readings.begin(), readings.begin() + static_cast<long>(readings.size() / 2), readings.end());
  const double z = readings[readings.size() / 2];
  out = {(box.x - depth.cx) * z / depth.fx, (box.y - depth.cy) * z / depth.fy, z};
  return true;
}

}  // namespace

Status RotatedBoxesStage::process(FrameContext& frame) {
  const Image& image = frame.in<Image>("image");
  const DepthImage& depth = frame.in<DepthImage>("depth");
  if (image.bgr.size() != depth.metres.size())
    return Status::error("frame " + std::to_string(frame.seq()) + ": the colour image is " +
                         std::to_string(image.bgr.cols) + "x" + std::to_string(image.bgr.rows) + ", its depth " +
                         std::to_string(depth.metres.cols) + "x" + std::to_string(depth.metres.rows) +
                         ": the detector needs the depth registered to the colour");
  const std::vector<mixed::Detection> found = detector::detect(net_, image.bgr, depth.metres, options_);
  ++frames_;
  if (found.empty()) {
    ++empty_;
    return Status::ok();
  }
  RotatedBoxes out;
  out.image = image.bgr.size();
  for (const mixed::Detection& d : found) {
    RotatedBoxDetection r;
    r.detection = d;
    r.has_centre = centre_point(depth, d.box, r.centre_m);
    out.boxes.push_back(r);
  }
  boxes_ += out.boxes.size();
  if (debug_.enabled()) {
    cv::Mat picture = image.bgr.clone();
    for (const RotatedBoxDetection& r : out.boxes) mixed::draw_detection(picture, r.detection);
    debug_.png("boxes", frame.seq(), picture);
  }
  frame.out("boxes", std::move(out));
  return Status::ok();
}

std::string RotatedBoxesStage::report() const {
  std::string out = std::to_string(boxes_.load()) + " boxes on " + std::to_string(frames_.load() - empty_.load()) + " of " +
                    std::to_string(frames_.load()) + " frames";
  const std::string pictures = debug_.report();
  return pictures.empty() ? out : out + "; " + pictures;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::RotatedBoxesStage)
