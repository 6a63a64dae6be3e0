// graspflow synth --scene spread_garments, graspflow garments train / eval (docs/garments.md).
#include "cli/garments.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/progress.h"
#include "cli/threads.h"
#include "garment/contour.h"
#include "garment/dataset.h"
#include "garment/matching.h"
#include "sim/spread_garment.h"
#include "stages/garment/landmarks.h"
#include "stages/opencv_threads.h"
#include "stages/segment/table.h"

namespace graspflow::cli {

namespace fs = std::filesystem;

namespace {

/// Source 003's Table 1: displacement of the vertices, cm.
struct PaperRow {
  const char* category;
  double median, mean, sd;
};
constexpr PaperRow kTable1[] = {{"towel", 0.31, 0.35, 0.03},
                                {"trousers", 0.46, 0.52, 0.11},
                                {"short_sleeved_shirt", 0.49, 0.88, 1.17},
                                {"long_sleeved_shirt", 0.50, 1.03, 2.14}};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/// A model as a picture: the training outline that fits it best, its vertices named with their
/// angle class (Greek letters, as Fig. 13) and its edges with their length class (Latin), and a
/// legend of every class's learned mean and standard deviation.
cv::Mat draw_model(const garment::GarmentModel& model, const garment::LabelledOutline& shape) {
  const int size = 640, legend = 300;
  cv::Mat img(size, size + legend, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Rect2d box = cv::boundingRect(std::vector<cv::Point2f>(shape.outline.begin(), shape.outline.end()));
  const double k = (size - 120) / std::max(box.width, box.height);
  auto at = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>((p.x - box.x) * k + 60 + (size - 120 - box.width * k) / 2),
                     static_cast<int>((p.y - box.y) * k + 60 + (size - 120 - box.height * k) / 2));
  };
  std::vector<cv::Point> outline;
  for (const cv::Point2d& p : shape.outline) outline.push_back(at(p));
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(235, 225, 215));
  cv::polylines(img, outline, true, cv::Scalar(160, 150, 140), 1, cv::LINE_AA);
  const char* greek[] = {"alpha", "beta", "gamma", "delta", "epsilon", "zeta"};
  const int m = model.vertices();
  for (int v = 0; v < m; ++v) {
    const cv::Point a = at(shape.landmarks[v]), b = at(shape.landmarks[(v + 1) % m]);
    cv::line(img, a, b, cv::Scalar(200, 90, 30), 2, cv::LINE_AA);
    const std::string edge(1, static_cast<char>('a' + model.topology().length_class[v]));
    cv::putText(img, edge, (a + b) / 2 + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(200, 90, 30), 2,
                cv::LINE_AA);
  }
  for (int v = 0; v < m; ++v) {
    const cv::Point p = at(shape.landmarks[v]);
    cv::circle(img, p, 6, cv::Scalar(30, 30, 200), cv::FILLED, cv::LINE_AA);
    cv::putText(img, model.vertex_name(v) + " (" + greek[model.topology().angle_class[v] % 6] + ")",
                p + cv::Point(8, 16), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(30, 30, 160), 1, cv::LINE_AA);
  }
  int y = 40;
  cv::putText(img, model.category(), {size, y}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  y += 30;
  char line[96];
  for (size_t c = 0; c < model.angle_classes().size(); ++c, y += 22) {
    std::snprintf(line, sizeof line, "%s: %.1f +- %.1f deg", greek[c % 6], model.angle_classes()[c].mean * 180 / CV_PI,
                  std::sqrt(model.angle_classes()[c].variance) * 180 / CV_PI);
    cv::putText(img, line, {size, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(30, 30, 160), 1, cv::LINE_AA);
  }
  y += 10;
  for (size_t c = 0; c < model.length_classes().size(); ++c, y += 22) {
    std::snprintf(line, sizeof line, "%c: %.3f +- %.3f of perimeter", static_cast<char>('a' + c),
                  model.length_classes()[c].mean, std::sqrt(model.length_classes()[c].variance));
    cv::putText(img, line, {size, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(200, 90, 30), 1, cv::LINE_AA);
  }
  std::snprintf(line, sizeof line, "N = %d contour points", model.topology().contour_points);
  cv::putText(img, line, {size, y + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

}  // namespace

int garment_synth(const GarmentSynthCommand& command) {
  if (command.format != "png" && command.format != "jpg") {
    std::fprintf(stderr, "graspflow synth: --format is png or jpg, not '%s'\n", command.format.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(fs::path(command.out) / "images", ec);
  fs::create_directories(fs::path(command.out) / "truth", ec);
  if (ec) {
    std::fprintf(stderr, "graspflow synth: %s: %s\n", command.out.c_str(), ec.message().c_str());
    return 1;
  }
  // OpenCV fills its table of image codecs on first use, unguarded (ThreadSanitizer saw two
  // threads' first imwrite race on it, as in graspflow synth's towels): fill it here, before the
  // threads start.
  if (!cv::haveImageWriter("." + command.format)) {
    std::fprintf(stderr, "graspflow synth: this OpenCV cannot write .%s files\n", command.format.c_str());
    return 1;
  }
  const std::vector<std::string>& categories = garment::categories();
  const int total = command.per_category * static_cast<int>(categories.size());
  sim::SpreadGarmentCamera camera;
  camera.size = {command.width, command.height};
  camera.cm_per_px = command.cm_per_px;
  vision::use_engine_threads_only();
  CountProgress progress("spread garments", static_cast<uint64_t>(total), "images");
  // Image i is the category i mod 4, drawn from its own seed: any number of jobs gives the same set.
  const Status s = for_each_index(total, threads_or_cores(command.jobs), [&](int i) -> Status {
    std::mt19937_64 rng(command.seed * 1000003ull + static_cast<uint64_t>(i));
    const std::string& category = categories[i % categories.size()];
    auto view = sim::render_spread_garment(category, camera, rng);
    if (!view) return view.status();
    char name[32];
    std::snprintf(name, sizeof name, "%06d", i);
    const std::string image = (fs::path(command.out) / "images" / (std::string(name) + "." + command.format)).string();
    const std::vector<int> options =
        command.format == "jpg" ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 95} : std::vector<int>{};
    if (!cv::imwrite(image, view->bgr, options)) return Status::error(image + ": cannot write it");
    garment::GarmentSample sample;
    sample.shape = view->truth;
    sample.cm_per_px = view->cm_per_px;
    sample.cloth = view->cloth;
    if (Status w = garment::write_truth((fs::path(command.out) / "truth" / (std::string(name) + ".yml")).string(), sample);
        !w.is_ok())
      return w;
    progress.step();
    return Status::ok();
  });
  if (!s.is_ok()) {
    std::fprintf(stderr, "graspflow synth: %s\n", s.message().c_str());
    return 1;
  }
  std::ofstream meta(fs::path(command.out) / "dataset.yml");
  meta << "# graspflow synth --scene spread_garments (docs/garments.md)\n"
       << "kind: spread_garments\nseed: " << command.seed << "\nper_category: " << command.per_category
       << "\nwidth: " << command.width << "\nheight: " << command.height << "\ncm_per_px: " << command.cm_per_px << "\n";
  std::printf("wrote %d spread garments (%d of each of %zu categories) to %s\n", total, command.per_category,
              categories.size(), command.out.c_str());
  return 0;
}

int garment_train(const GarmentTrainCommand& command) {
  auto samples = garment::read_dataset(command.data);
  if (!samples) {
    std::fprintf(stderr, "graspflow garments train: %s\n", samples.message().c_str());
    return 2;
  }
  std::vector<garment::LabelledOutline> shapes;
  for (const auto& s : *samples) shapes.push_back(s.shape);
  garment::GarmentModels models;
  for (const std::string& category : garment::categories()) {
    auto model = garment::learn(*garment::topology(category), shapes);
    if (!model) {
      std::fprintf(stderr, "graspflow garments train: %s: %s\n", command.data.c_str(), model.message().c_str());
      return 1;
    }
    int count = 0;
    for (const auto& s : shapes) count += s.category == category;
    std::printf("%-20s %3d outlines: ", category.c_str(), count);
    for (const garment::Normal& n : model->angle_classes())
      std::printf("%.1f+-%.1f ", n.mean * 180 / CV_PI, std::sqrt(n.variance) * 180 / CV_PI);
    std::printf("deg\n");
    if (!command.pictures.empty()) {
      // The training outline that fits the model best: its own landmarks cost the least.
      const garment::LabelledOutline* best = nullptr;
      double best_cost = 1e300;
      for (const auto& s : shapes) {
        if (s.category != category) continue;
        const std::vector<cv::Point2d> simple = garment::simplify(s.outline, model->topology().contour_points);
        const garment::MatchResult r = garment::match(*model, simple);
        if (r.found && r.cost < best_cost) best_cost = r.cost, best = &s;
      }
      fs::create_directories(command.pictures);
      const std::string png = (fs::path(command.pictures) / ("model_" + category + ".png")).string();
      if (best && !cv::imwrite(png, draw_model(*model, *best))) {
        std::fprintf(stderr, "graspflow garments train: %s: cannot write it\n", png.c_str());
        return 1;
      }
    }
    models.add(std::move(*model));
  }
  const std::string comment = "Polygonal models of spread garments (source 003, section 4.2.1), learned by\n"
                              "graspflow garments train --data " + command.data + " --out " + command.out +
                              "\nfrom " + std::to_string(shapes.size()) + " labelled outlines (docs/garments.md).";
  if (Status s = models.write(command.out, comment); !s.is_ok()) {
    std::fprintf(stderr, "graspflow garments train: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("wrote %s\n", command.out.c_str());
  return 0;
}

int garment_eval(const GarmentEvalCommand& command) {
  auto models = garment::GarmentModels::read(command.models);
  if (!models) {
    std::fprintf(stderr, "graspflow garments eval: %s\n", models.message().c_str());
    return 2;
  }
  auto samples = garment::read_dataset(command.data);
  if (!samples) {
    std::fprintf(stderr, "graspflow garments eval: %s\n", samples.message().c_str());
    return 2;
  }
  if (!command.pictures.empty()) fs::create_directories(command.pictures);
  vision::use_engine_threads_only();
  (void)cv::haveImageWriter(".jpg");  // the codecs' table filled before the threads read and write (synth says why)
  struct Outcome {
    bool segmented = false;
    double iou = 0;
    std::vector<double> errors_cm;  // per vertex, with the true category's model
    std::string recognised;
    double segment_ms = 0, match_ms = 0;
  };
  std::vector<Outcome> outcomes(samples->size());
  const vision::TableSegment::Settings segment_settings;
  const vision::GarmentLandmarksStage::Settings find_settings;
  CountProgress progress("garments", samples->size(), "images");
  const Status run = for_each_index(static_cast<int>(samples->size()), threads_or_cores(command.threads), [&](int i) {
    const garment::GarmentSample& s = (*samples)[i];
    Outcome& o = outcomes[i];
    const cv::Mat image = cv::imread(s.image, cv::IMREAD_COLOR);
    if (image.empty()) return Status::error(s.image + ": cannot be decoded");
    auto t0 = std::chrono::steady_clock::now();
    auto mask = vision::TableSegment::segment(image, nullptr, segment_settings);
    if (!mask) return Status::error(s.image + ": " + mask.message());
    o.segment_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const cv::Mat truth = garment::outline_mask(s.shape, image.size());
    o.iou = static_cast<double>(cv::countNonZero(*mask & truth)) / std::max(1, cv::countNonZero(*mask | truth));
    const std::vector<cv::Point2d> outline =
        vision::GarmentLandmarksStage::garment_outline(*mask, find_settings.min_area_px);
    if (outline.empty()) {
      progress.step();
      return Status::ok();
    }
    o.segmented = true;
    // Table 1: with the model of the garment's own category.
    vision::GarmentLandmarksStage::Settings known = find_settings;
    known.category = s.shape.category;
    t0 = std::chrono::steady_clock::now();
    auto found = vision::GarmentLandmarksStage::find(outline, *models, known, image.size());
    o.match_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!found) return Status::error(s.image + ": " + found.message());
    std::vector<cv::Point2d> points;
    for (const auto& l : found->landmarks) points.push_back(l.pixel);
    for (double e : garment::landmark_errors(*models->find(s.shape.category), points, s.shape.landmarks))
      o.errors_cm.push_back(e * s.cm_per_px);
    // Recognition: the model of lowest cost.
    auto any = vision::GarmentLandmarksStage::find(outline, *models, find_settings, image.size());
    if (any) o.recognised = any->category;
    if (!command.pictures.empty()) {
      cv::Mat picture = image.clone();
      std::vector<cv::Point> poly;
      for (const cv::Point2d& p : s.shape.outline) poly.emplace_back(cv::Point(p));
      cv::polylines(picture, poly, true, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
      for (size_t m = 0; m < points.size(); ++m) {
        cv::circle(picture, s.shape.landmarks[m], 7, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
        cv::circle(picture, points[m], 4, cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_AA);
      }
      cv::putText(picture, s.shape.category + " (recognised: " + o.recognised + ")", {20, 40},
                  cv::FONT_HERSHEY_SIMPLEX, 1.0, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
      cv::imwrite((fs::path(command.pictures) / (fs::path(s.image).stem().string() + ".jpg")).string(), picture,
                  {cv::IMWRITE_JPEG_QUALITY, 85});
    }
    progress.step();
    return Status::ok();
  });
  if (!run.is_ok()) {
    std::fprintf(stderr, "graspflow garments eval: %s\n", run.message().c_str());
    return 1;
  }
  nlohmann::json json;
  json["models"] = command.models;
  json["data"] = command.data;
  std::printf("\nTable 1 of source 003 on %s: displacement of the vertices found, cm (the category's own model)\n",
              command.data.c_str());
  std::printf("%-20s %7s %6s | %7s %7s %7s | %7s %7s %7s | %10s %8s\n", "category", "images", "segm.", "median",
              "mean", "sd", "paper", "paper", "paper", "recognised", "seg IoU");
  const std::vector<std::string>& categories = garment::categories();
  int total_images = 0, total_found = 0;
  double match_ms = 0, segment_ms = 0;
  std::map<std::string, std::map<std::string, int>> confusion;
  for (const PaperRow& row : kTable1) {
    std::vector<double> errors;
    int images = 0, segmented = 0, recognised = 0;
    double iou = 0;
    for (size_t i = 0; i < samples->size(); ++i) {
      if ((*samples)[i].shape.category != row.category) continue;
      const Outcome& o = outcomes[i];
      ++images;
      iou += o.iou;
      segment_ms += o.segment_ms;
      if (!o.segmented) continue;
      ++segmented;
      match_ms += o.match_ms;
      recognised += o.recognised == row.category;
      ++confusion[row.category][o.recognised.empty() ? "none" : o.recognised];
      errors.insert(errors.end(), o.errors_cm.begin(), o.errors_cm.end());
    }
    total_images += images;
    total_found += segmented;
    double mean = 0, sd = 0;
    for (double e : errors) mean += e;
    mean /= std::max<size_t>(1, errors.size());
    for (double e : errors) sd += (e - mean) * (e - mean);
    sd = errors.size() > 1 ? std::sqrt(sd / static_cast<double>(errors.size() - 1)) : 0;
    const double med = median(errors);
    std::printf("%-20s %7d %6d | %7.2f %7.2f %7.2f | %7.2f %7.2f %7.2f | %4d of %-3d %8.3f\n", row.category, images,
                segmented, med, mean, sd, row.median, row.mean, row.sd, recognised, segmented,
                images ? iou / images : 0.0);
    json["categories"][row.category] = {{"images", images},       {"segmented", segmented},
                                        {"median_cm", med},       {"mean_cm", mean},
                                        {"sd_cm", sd},            {"paper_median_cm", row.median},
                                        {"paper_mean_cm", row.mean}, {"paper_sd_cm", row.sd},
                                        {"recognised", recognised}, {"segmentation_iou", images ? iou / images : 0.0},
                                        {"vertices", errors.size()}};
  }
  // Which landmarks are hard: the mean displacement of each, per category.
  std::printf("\nmean displacement per landmark, cm\n");
  for (const std::string& category : categories) {
    const garment::GarmentModel* model = models->find(category);
    if (!model) continue;
    std::vector<double> sum(model->vertices(), 0);
    int n = 0;
    for (size_t i = 0; i < samples->size(); ++i)
      if ((*samples)[i].shape.category == category && outcomes[i].errors_cm.size() == sum.size()) {
        for (size_t v = 0; v < sum.size(); ++v) sum[v] += outcomes[i].errors_cm[v];
        ++n;
      }
    std::printf("  %-20s", category.c_str());
    for (int v = 0; v < model->vertices(); ++v) {
      const double mean = n ? sum[v] / n : 0;
      std::printf(" %s %.2f", model->vertex_name(v).c_str(), mean);
      json["per_landmark_cm"][category][model->vertex_name(v)] = mean;
    }
    std::printf("\n");
  }
  std::printf("\nrecognised as (rows: the true category)\n%-20s", "");
  for (const std::string& c : categories) std::printf(" %9.9s", c.c_str());
  std::printf(" %9s\n", "none");
  for (const std::string& r : categories) {
    std::printf("%-20s", r.c_str());
    for (const std::string& c : categories) std::printf(" %9d", confusion[r][c]);
    std::printf(" %9d\n", confusion[r]["none"]);
  }
  json["confusion"] = confusion;
  for (size_t i = 0; i < samples->size(); ++i) {
    const Outcome& o = outcomes[i];
    double mean = 0;
    for (double e : o.errors_cm) mean += e / static_cast<double>(o.errors_cm.size());
    json["images"].push_back({{"image", (*samples)[i].image},
                              {"category", (*samples)[i].shape.category},
                              {"segmented", o.segmented},
                              {"segmentation_iou", o.iou},
                              {"mean_cm", mean},
                              {"recognised", o.recognised}});
  }
  std::printf("\nper image: segmentation %.1f ms; landmarks with one model (simplify, match, edge grasps) %.2f ms "
              "(mean, %d threads; bench/garment_bench times the matching alone)\n",
              segment_ms / std::max(1, total_images), match_ms / std::max(1, total_found),
              threads_or_cores(command.threads));
  json["segment_ms"] = segment_ms / std::max(1, total_images);
  json["match_ms"] = match_ms / std::max(1, total_found);
  if (!command.json.empty()) std::ofstream(command.json) << json.dump(2) << "\n";
  if (total_found == 0) {
    std::fprintf(stderr, "graspflow garments eval: no garment was segmented in any of the %d images\n", total_images);
    return 1;
  }
  return 0;
}

}  // namespace graspflow::cli
