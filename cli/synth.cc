#include "cli/synth.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <vector>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/optflow.hpp>

#include "cli/progress.h"
#include "cli/threads.h"
#include "engine/log.h"
#include "eval/dataset.h"
#include "sim/catalogue.h"
#include "sim/scene.h"
#include "stages/flow/truth.h"

namespace graspflow::cli {

namespace fs = std::filesystem;

namespace {

struct Job {
  eval::SequenceEntry entry;
  sim::SceneSpec spec;
};

Status write_sequence(const fs::path& dir, const Job& job, const SynthCommand& command, CountProgress& progress) {
  std::error_code ec;
  for (const char* sub : {"left", "right", "depth", "hem"}) fs::create_directories(dir / sub, ec);
  if (command.flow_truth) fs::create_directories(dir / "flow", ec);
  if (ec) return Status::error((dir / "left").string() + ": cannot be made: " + ec.message());
  sim::Scene scene(job.spec);
  scene.settle();
  std::vector<eval::FrameTruth> truth;
  cv::FileStorage frames((dir / "frames.yml").string(), cv::FileStorage::WRITE);
  frames << "frames" << "[";
  const std::vector<int> jpeg{cv::IMWRITE_JPEG_QUALITY, 95};
  sim::Pose previous_pose;
  sim::ViewTruth previous_truth;
  for (int k = 0; k < command.views; ++k) {
    if (k > 0) scene.turn(command.step_deg);
    const sim::Pose pose = scene.pose();
    const sim::View view = scene.render_view(pose, k);
    char name[32];
    std::snprintf(name, sizeof name, "%06d", k);
    const std::string ext = "." + command.format;
    const auto& params = command.format == "jpg" ? jpeg : std::vector<int>{};
    const fs::path left = dir / "left" / (name + ext);
    if (!cv::imwrite(left.string(), view.left, params) ||
        !cv::imwrite((dir / "right" / (name + ext)).string(), view.right, params))
      return Status::error(left.string() + ": cannot be written");
    cv::Mat depth_mm;
    view.truth.depth.convertTo(depth_mm, CV_16U, 1000.0);
    cv::imwrite((dir / "depth" / (std::string(name) + ".png")).string(), depth_mm);
    cv::imwrite((dir / "hem" / (std::string(name) + ".png")).string(), eval::hem_to_png(view.truth.hem_m));
    if (command.flow_truth && k > 0) {
      const cv::Mat flow = scene.flow_truth(pose, view.truth, previous_pose, previous_truth);
      const fs::path path = vision::true_flow_path(left);
      if (!cv::writeOpticalFlow(path.string(), flow)) return Status::error(path.string() + ": cannot be written");
    }
    if (command.flow_truth) {
      previous_pose = pose;
      previous_truth = view.truth;
    }
    std::vector<float> grips;  // x, y of each held place in the left image: the robot's knowledge
    for (const cv::Point2d& g : view.grips_left) grips.insert(grips.end(), {static_cast<float>(g.x), static_cast<float>(g.y)});
    frames << "{" << "index" << k << "rotation_deg" << view.truth.rotation_deg << "grips" << grips << "}";
    eval::FrameTruth f;
    f.index = k;
    f.rotation_deg = view.truth.rotation_deg;
    for (const sim::CornerTruth& c : view.truth.corners)
      f.corners.push_back({{c.position[0], c.position[1], c.position[2]},
                           {static_cast<float>(c.left.x), static_cast<float>(c.left.y)},
                           {static_cast<float>(c.right.x), static_cast<float>(c.right.y)},
                           c.against_background,
                           c.held});
    truth.push_back(std::move(f));
    progress.step();
  }
  frames << "]";
  // Rectified calibration, as capture.stereo_dir reads it: P2's fourth column is -f * baseline.
  const sim::Camera& left = scene.left_camera();
  const double f = left.focal_px;
  cv::FileStorage calibration((dir / "calibration.yml").string(), cv::FileStorage::WRITE);
  calibration << "image_width" << left.size.width << "image_height" << left.size.height;
  calibration << "P1" << (cv::Mat_<double>(3, 4) << f, 0, left.cx, 0, 0, f, left.cy, 0, 0, 0, 1, 0);
  calibration << "P2"
              << (cv::Mat_<double>(3, 4) << f, 0, left.cx, -f * scene.right_camera().eye_x, 0, f, left.cy, 0, 0, 0, 1, 0);
  cv::FileStorage towel((dir / "scene.yml").string(), cv::FileStorage::WRITE);
  const sim::TowelSpec& t = job.spec.towel;
  towel << "towel_width_m" << t.width_m << "towel_length_m" << t.length_m << "mass_kg" << t.mass_kg << "stretch"
        << t.stretch << "bending_length_m" << t.bending_length_m << "hem" << t.hem << "pattern" << sim::to_string(t.pattern) << "colour_a"
        << cv::Vec3i(t.colour_a) << "colour_b" << cv::Vec3i(t.colour_b) << "grip" << sim::to_string(job.spec.grip.kind)
        << "corner" << job.spec.grip.corner << "grip_uv" << cv::Vec2d(job.spec.grip.point_uv) << "seed"
        << static_cast<int>(job.spec.seed);
  return eval::write_truth((dir / "truth.yml").string(), truth);
}

}  // namespace

int synth(const SynthCommand& command) {
  if (command.format != "jpg" && command.format != "png") {
    log_note("--format must be jpg or png, not '" + command.format + "'");
    return 2;
  }
  if (command.towels < 1 || command.trials < 1 || command.views < 1) {
    log_note("--towels, --trials and --views must be at least 1");
    return 2;
  }
  std::vector<Job> jobs;
  for (int towel = 0; towel < command.towels; ++towel) {
    const uint64_t towel_seed = command.seed * 100003ull + static_cast<uint64_t>(towel);
    const sim::TowelSpec spec = sim::random_towel(towel_seed);
    for (int trial = 0; trial < command.trials; ++trial) {
      Job job;
      job.spec.towel = spec;
      job.spec.rig.size = cv::Size(command.width, command.height);
      job.spec.rig.focal_px = 1400.0 * command.width / 1632.0;
      job.spec.seed = towel_seed * 31 + static_cast<uint64_t>(trial);
      job.spec.truth_maps = true;
      const sim::GripKind kind = trial % 2 == 0 ? sim::GripKind::Point : sim::GripKind::Corner;
      job.spec.grip = sim::random_grip(kind, spec, job.spec.seed);
      job.spec.grip.position = cv::Vec3d(0, -0.42, 1.1);
      char dir[64];
      std::snprintf(dir, sizeof dir, "towel_%03d_trial_%d", towel, trial);
      job.entry = {dir, sim::to_string(kind), towel, trial};
      jobs.push_back(job);
    }
  }
  std::error_code ec;
  fs::create_directories(command.out, ec);
  if (ec) {
    log_note(command.out + ": cannot be made: " + ec.message());
    return 1;
  }
  // OpenCV fills its table of image codecs on first use, unguarded (ThreadSanitizer saw two
  // threads' first imwrite race on it): fill it here, before the threads start.
  if (!cv::haveImageWriter("." + command.format)) {
    log_note("this OpenCV cannot write ." + command.format + " files");
    return 1;
  }
  CountProgress progress("synth", jobs.size() * static_cast<uint64_t>(command.views), "views");
  std::atomic<size_t> next{0};
  std::vector<std::string> errors(jobs.size());
  const int threads = threads_or_cores(command.jobs);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (size_t i = next++; i < jobs.size(); i = next++) {
        const Status s = write_sequence(fs::path(command.out) / jobs[i].entry.dir, jobs[i], command, progress);
        if (!s.is_ok()) errors[i] = s.message();
      }
    });
  for (auto& t : pool) t.join();
  int status = 0;
  for (const auto& e : errors)
    if (!e.empty()) log_note(e), status = 1;
  std::vector<eval::SequenceEntry> entries;
  for (const Job& j : jobs) entries.push_back(j.entry);
  if (const Status s = eval::write_dataset_index((fs::path(command.out) / "dataset.yml").string(), entries); !s.is_ok())
    log_note(s.message()), status = 1;
  if (status == 0)
    std::printf("%s: %zu sequences of %d views (%d towels x %d trials)\n", command.out.c_str(), jobs.size(),
                command.views, command.towels, command.trials);
  return status;
}

}  // namespace graspflow::cli
