// graspflow detector train / eval (docs/mixed-piles.md).
#include "cli/detector.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/progress.h"
#include "detector/inference.h"
#include "detector/training.h"
#include "mixed/average_precision.h"
#include "mixed/draw.h"
#include "stages/opencv_threads.h"

namespace graspflow::cli {

namespace fs = std::filesystem;

int detector_train(const DetectorTrainCommand& command) {
  detector::TrainOptions o;
  o.data = command.data;
  o.out = command.out;
  if (!detector::parse_box_loss(command.loss, o.loss)) {
    std::fprintf(stderr, "graspflow detector train: --loss is mse, gariou or griou, not '%s'\n", command.loss.c_str());
    return 2;
  }
  if (!rotated_box::parse_measure(command.measure, o.measure) || o.measure == rotated_box::Measure::iou) {
    std::fprintf(stderr, "graspflow detector train: --measure is ariou or riou, not '%s'\n", command.measure.c_str());
    return 2;
  }
  o.epochs = command.epochs;
  o.batch = command.batch;
  o.limit = command.limit;
  o.threads = command.threads;
  o.stop_after = command.stop_after;
  o.learning_rate = command.learning_rate;
  o.seed = command.seed;
  o.resume = command.resume;
  o.angle_offset = !command.eq5_angles;
  vision::use_engine_threads_only();
  std::unique_ptr<CountProgress> progress;
  o.on_start = [&](uint64_t batches) {
    progress = std::make_unique<CountProgress>("training (" + command.loss + ")", batches, "batches");
  };
  o.on_batch = [&] { progress->step(); };
  Result<detector::TrainSummary> s = detector::train(o);
  progress.reset();
  if (!s) {
    std::fprintf(stderr, "graspflow detector train: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("trained %d epochs in %.0f s (%s); loss %.3f -> %.3f per image", s->epochs_run, s->seconds,
              command.loss.c_str(), s->epoch_loss.empty() ? 0.0 : s->epoch_loss.front(),
              s->epoch_loss.empty() ? 0.0 : s->epoch_loss.back());
  if (s->last_val_ap >= 0) std::printf("; validation AP %.1f", s->last_val_ap);
  std::printf("\nmodel: %s (history: %s.history.tsv)\n", command.out.c_str(), command.out.c_str());
  return 0;
}

namespace {

// Source 004's Table 1: AP and AP75 of each training, in percent.
struct PaperRow {
  const char* loss;
  const char* measure;
  const char* label;
  double ap, ap75;
};
constexpr PaperRow kTable1[] = {{"mse", "ariou", "MSE (IoU: ArIoU)", 70.106, 88.010},
                                {"mse", "riou", "MSE (IoU: RIoU)", 73.574, 91.336},
                                {"gariou", "ariou", "L_GArIoU (IoU: ArIoU)", 72.078, 89.176},
                                {"griou", "riou", "L_GRIoU (IoU: RIoU)", 76.732, 93.808}};

}  // namespace

int detector_eval(const DetectorEvalCommand& command) {
  Result<std::vector<mixed::PileSample>> samples = mixed::read_split(command.data, command.split);
  if (!samples) {
    std::fprintf(stderr, "graspflow detector eval: %s\n", samples.message().c_str());
    return 2;
  }
  if (command.limit > 0 && static_cast<int>(samples->size()) > command.limit) samples->resize(static_cast<size_t>(command.limit));
  if (!command.pictures.empty()) fs::create_directories(command.pictures);
  vision::use_engine_threads_only();
  detector::use_one_torch_thread();  // the time per frame is one core's
  nlohmann::json out;
  out["data"] = command.data;
  out["split"] = command.split;
  out["images"] = samples->size();
  struct Row {
    std::string model, loss, measure;
    mixed::ApResult by[3];
    double ms = 0;
  };
  std::vector<Row> rows;
  for (const std::string& path : command.models) {
    Result<detector::RotatedYolo> net = detector::load_model(path);
    if (!net) {
      std::fprintf(stderr, "graspflow detector eval: %s\n", net.message().c_str());
      return 2;
    }
    detector::DetectOptions options;
    options.score_threshold = command.score_threshold;
    std::vector<mixed::ScoredImage> scored;
    double seconds = 0;
    CountProgress progress("detecting (" + fs::path(path).filename().string() + ")", samples->size(), "images");
    for (const mixed::PileSample& s : *samples) {
      cv::Mat bgr, depth;
      if (Status read = mixed::read_images(s, bgr, depth); !read.is_ok()) {
        std::fprintf(stderr, "graspflow detector eval: %s\n", read.message().c_str());
        return 1;
      }
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<mixed::Detection> found = detector::detect(*net, bgr, depth, options);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!command.pictures.empty() && &path == &command.models.back()) {
        cv::Mat img = bgr.clone();
        for (const mixed::PileObject& t : s.truth.objects)
          if (t.detectable(mixed::kMaxHidden)) mixed::draw_box(img, t.box, cv::Scalar(255, 255, 255), 1);
        for (const mixed::Detection& d : found) mixed::draw_detection(img, d);
        cv::imwrite((fs::path(command.pictures) / fs::path(s.color).filename()).string(), img);
      }
      scored.push_back({std::move(found), s.truth.objects});
      progress.step();
    }
    Row row;
    row.model = path;
    row.loss = (*net)->config.loss;
    row.measure = (*net)->config.measure;
    row.ms = 1000 * seconds / static_cast<double>(samples->size());
    const rotated_box::Measure measures[3] = {rotated_box::Measure::riou, rotated_box::Measure::ariou, rotated_box::Measure::iou};
    for (int m = 0; m < 3; ++m) row.by[m] = mixed::evaluate(scored, measures[m]);
    rows.push_back(row);
  }
  std::printf("\n%zu images of %s/%s; objects to find: %d (more than %.0f %% hidden: not asked for)\n\n", samples->size(),
              command.data.c_str(), command.split.c_str(), rows.empty() ? 0 : rows[0].by[0].truths, 100 * mixed::kMaxHidden);
  std::printf("%-28s %-7s %-6s %8s %8s %8s %8s %8s %8s %9s\n", "model", "loss", "chose", "AP RIoU", "AP75", "AP ArIoU",
              "AP75", "AP IoU", "AP75", "ms/frame");
  for (const Row& r : rows)
    std::printf("%-28s %-7s %-6s %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %9.1f\n", fs::path(r.model).filename().c_str(),
                r.loss.c_str(), r.measure.c_str(), r.by[0].ap, r.by[0].ap75, r.by[1].ap, r.by[1].ap75, r.by[2].ap,
                r.by[2].ap75, r.ms);
  // Table 1: each training scored by the measure it was trained with, as source 004 does.
  const Row* baseline = nullptr;
  for (const Row& r : rows)
    if (r.loss == "mse" && r.measure == "ariou") baseline = &r;
  std::printf("\nTable 1 of source 004 (each row scored by its own measure; relative to MSE with ArIoU):\n");
  std::printf("%-24s %8s %8s %9s %9s   %8s %8s %9s %9s\n", "", "AP", "AP75", "rel. AP", "rel. AP75", "paper AP",
              "AP75", "rel. AP", "rel. AP75");
  nlohmann::json table = nlohmann::json::array();
  for (const PaperRow& p : kTable1) {
    const Row* r = nullptr;
    for (const Row& candidate : rows)
      if (candidate.loss == p.loss && candidate.measure == p.measure) r = &candidate;
    const int m = std::string(p.measure) == "riou" ? 0 : 1;
    const double paper_rel = 100 * (p.ap / kTable1[0].ap - 1), paper_rel75 = 100 * (p.ap75 / kTable1[0].ap75 - 1);
    if (!r) {
      std::printf("%-24s %8s %8s %9s %9s   %8.1f %8.1f %8.1f%% %8.1f%%\n", p.label, "-", "-", "", "", p.ap, p.ap75,
                  paper_rel, paper_rel75);
      continue;
    }
    const double ap = r->by[m].ap, ap75 = r->by[m].ap75;
    if (baseline) {
      const double rel = 100 * (ap / baseline->by[1].ap - 1), rel75 = 100 * (ap75 / baseline->by[1].ap75 - 1);
      std::printf("%-24s %8.1f %8.1f %8.1f%% %8.1f%%   %8.1f %8.1f %8.1f%% %8.1f%%\n", p.label, ap, ap75, rel, rel75,
                  p.ap, p.ap75, paper_rel, paper_rel75);
    } else {
      std::printf("%-24s %8.1f %8.1f %9s %9s   %8.1f %8.1f %8.1f%% %8.1f%%\n", p.label, ap, ap75, "", "", p.ap, p.ap75,
                  paper_rel, paper_rel75);
    }
    table.push_back({{"row", p.label}, {"model", r->model}, {"ap", ap}, {"ap75", ap75}, {"paper_ap", p.ap},
                     {"paper_ap75", p.ap75}});
  }
  out["table1"] = table;
  // The same rows on one yardstick: every training scored by RIoU, the strictest measure.
  std::printf("\nThe same trainings, every row scored by RIoU (relative to MSE with ArIoU):\n");
  std::printf("%-24s %8s %8s %9s %9s\n", "", "AP", "AP75", "rel. AP", "rel. AP75");
  nlohmann::json by_riou = nlohmann::json::array();
  for (const PaperRow& p : kTable1)
    for (const Row& r : rows) {
      if (r.loss != p.loss || r.measure != p.measure) continue;
      const double ap = r.by[0].ap, ap75 = r.by[0].ap75;
      if (baseline)
        std::printf("%-24s %8.1f %8.1f %8.1f%% %8.1f%%\n", p.label, ap, ap75, 100 * (ap / baseline->by[0].ap - 1),
                    100 * (ap75 / baseline->by[0].ap75 - 1));
      else
        std::printf("%-24s %8.1f %8.1f\n", p.label, ap, ap75);
      by_riou.push_back({{"row", p.label}, {"model", r.model}, {"ap", ap}, {"ap75", ap75}});
      break;
    }
  out["table1_by_riou"] = by_riou;
  for (const Row& r : rows) {
    nlohmann::json j{{"model", r.model}, {"loss", r.loss}, {"measure", r.measure}, {"ms_per_frame", r.ms}};
    const char* names[3] = {"riou", "ariou", "iou"};
    for (int m = 0; m < 3; ++m)
      j[names[m]] = {{"ap", r.by[m].ap}, {"ap50", r.by[m].ap50}, {"ap75", r.by[m].ap75}, {"per_kind_ap", r.by[m].per_kind_ap},
                     {"truths", r.by[m].truths}, {"detections", r.by[m].detections}};
    out["models"].push_back(j);
  }
  if (!command.json.empty()) {
    std::ofstream(command.json) << out.dump(2) << "\n";
    std::printf("\nwrote %s\n", command.json.c_str());
  }
  // Found nothing at all: say so with the exit status, not only in the table.
  for (const Row& r : rows)
    if (r.by[0].detections == 0) {
      std::fprintf(stderr, "graspflow detector eval: %s detected nothing in %zu images\n", r.model.c_str(), samples->size());
      return 1;
    }
  return 0;
}

}  // namespace graspflow::cli
