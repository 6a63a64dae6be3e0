// graspflow tactile train / eval (docs/tactile.md).
#include "cli/tactile.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/threads.h"
#include "tactile/features.h"
#include "tactile/training.h"

namespace graspflow::cli {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The confusion matrix as a picture: rows the true class, columns the predicted one, each cell
// shaded by its share of the row and labelled with its count.
cv::Mat draw_confusion(const tactile::Evaluation& e) {
  const int n = static_cast<int>(e.class_names.size()), cell = 34, left = 190, top = 60;
  const bool any_unclassified = e.no_contact > 0;
  const int columns = n + (any_unclassified ? 1 : 0);
  cv::Mat img(top + n * cell + 40, left + columns * cell + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int r = 0; r < n; ++r) {
    int row_total = 0;
    for (int v : e.confusion[r]) row_total += v;
    const std::string name = std::to_string(e.class_ids[r]) + " " + e.class_names[r];
    cv::putText(img, name, {6, top + r * cell + cell / 2 + 5}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    for (int c = 0; c < columns; ++c) {
      const int count = e.confusion[r][c];
      const double share = row_total ? double(count) / row_total : 0.0;
      const double mistake = 0.4 + 0.6 * share;  // a single mistake still shows
      const cv::Rect box(left + c * cell, top + r * cell, cell - 1, cell - 1);
      const cv::Scalar colour = c == r ? cv::Scalar(255 - 155 * share, 255 - 90 * share, 255 - 205 * share)
                                       : cv::Scalar(255 - 200 * mistake, 255 - 200 * mistake, 255);
      cv::rectangle(img, box, count ? colour : cv::Scalar(245, 245, 245), cv::FILLED);
      if (count) {
        const std::string text = std::to_string(count);
        cv::putText(img, text, {box.x + (text.size() > 1 ? 6 : 11), box.y + 22}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
      }
    }
  }
  for (int c = 0; c < columns; ++c) {
    const std::string label = c < n ? std::to_string(e.class_ids[c]) : "none";
    cv::putText(img, label, {left + c * cell + 6, top - 10}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::putText(img, "true material (rows) / classified as (columns)", {left, 22}, font, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  char footer[160];
  std::snprintf(footer, sizeof footer, "%d of %d held-out recordings correct (%.2f %%)", e.correct, e.recordings,
                100 * e.accuracy());
  cv::putText(img, footer, {left, top + n * cell + 26}, font, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  return img;
}

}  // namespace

int tactile_train(const TactileTrainCommand& command) {
  const auto t0 = std::chrono::steady_clock::now();
  auto files = tactile::list_biotac_recordings(command.data);
  if (!files) {
    std::fprintf(stderr, "graspflow tactile train: %s\n", files.message().c_str());
    return 2;
  }
  tactile::TrainingOptions options;
  options.seed = command.seed;
  options.train_fraction = command.train_fraction;
  options.per_material = command.per_material;
  options.contact.first_s = command.first_s;
  options.threads = threads_or_cores(command.threads);
  auto samples = tactile::load_samples(*files, options.contact, options.threads);
  if (!samples) {
    std::fprintf(stderr, "graspflow tactile train: %s\n", samples.message().c_str());
    return 1;
  }
  const tactile::Split split =
      tactile::split_by_recording(*files, options.train_fraction, options.seed, options.per_material);
  std::fprintf(stderr, "graspflow tactile train: %zu recordings read in %.1f s; training on %zu (seed %llu)\n",
               files->size(), seconds_since(t0), split.train.size(), static_cast<unsigned long long>(options.seed));
  auto model = tactile::train_model(*samples, split, options,
                                    [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); });
  if (!model) {
    std::fprintf(stderr, "graspflow tactile train: %s\n", model.message().c_str());
    return 1;
  }
  // The whole training share, used or not, so that eval never scores a recording set aside
  // for training (the learning curve's smaller sets share one test set).
  const tactile::Split share = tactile::split_by_recording(*files, options.train_fraction, options.seed, 0);
  for (size_t i : share.train) model->training_share.push_back((*files)[i]);
  if (Status s = model->save(command.out); !s.is_ok()) {
    std::fprintf(stderr, "graspflow tactile train: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("model: %s\n  %d materials, %zu training recordings, %zu of %zu features (best by Kruskal-Wallis p)\n",
              command.out.c_str(), model->classifier.classes(), model->trained_on.size(),
              model->classifier.selected().size(), tactile::feature_names().size());
  std::printf("  SVM C %g, gamma %g / k; cross-validated accuracy %.2f %%\n  most telling features:",
              model->classifier.params().c, model->classifier.params().gamma_scale, 100 * model->cv_accuracy);
  for (size_t i = 0; i < std::min<size_t>(5, model->ranking.size()); ++i)
    std::printf(" %s (H %.0f)", tactile::feature_names()[model->ranking[i].feature].c_str(), model->ranking[i].h);
  std::printf("\n  %.1f s\n", seconds_since(t0));
  return 0;
}

int tactile_eval(const TactileEvalCommand& command) {
  const auto t0 = std::chrono::steady_clock::now();
  auto model = tactile::Model::load(command.model);
  if (!model) {
    std::fprintf(stderr, "graspflow tactile eval: %s\n", model.message().c_str());
    return 2;
  }
  auto files = tactile::list_biotac_recordings(command.data);
  if (!files) {
    std::fprintf(stderr, "graspflow tactile eval: %s\n", files.message().c_str());
    return 2;
  }
  auto samples = tactile::load_samples(*files, model->contact, threads_or_cores(command.threads));
  if (!samples) {
    std::fprintf(stderr, "graspflow tactile eval: %s\n", samples.message().c_str());
    return 1;
  }
  std::set<std::pair<int, int>> set_aside;
  for (const auto& f : model->training_share) set_aside.insert({f.material, f.trial});
  for (const auto& f : model->trained_on) set_aside.insert({f.material, f.trial});
  std::vector<size_t> held_out;
  for (size_t i = 0; i < files->size(); ++i)
    if (!set_aside.count({(*files)[i].material, (*files)[i].trial})) held_out.push_back(i);
  const auto classify_t0 = std::chrono::steady_clock::now();
  const tactile::Evaluation e = tactile::evaluate(*model, *samples, held_out);
  const double classify_s = seconds_since(classify_t0);
  if (e.recordings == 0) {
    std::fprintf(stderr,
                 "graspflow tactile eval: no held-out recording of a material the model knows in %s (%zu files, %zu "
                 "set aside for training, %d of unknown materials)\n",
                 command.data.c_str(), files->size(), files->size() - held_out.size(), e.unknown_class);
    return 1;
  }
  std::printf("%-24s %8s %8s\n", "material", "correct", "of");
  for (size_t c = 0; c < e.class_names.size(); ++c) {
    int total = 0;
    for (int v : e.confusion[c]) total += v;
    std::printf("%2d %-21s %8d %8d%s\n", e.class_ids[c], e.class_names[c].c_str(), e.confusion[c][c], total,
                tactile::biotac_is_textile(e.class_ids[c]) ? "   textile" : "");
  }
  std::vector<int> textiles;
  for (int id : e.class_ids)
    if (tactile::biotac_is_textile(id)) textiles.push_back(id);
  std::printf("accuracy: %.2f %% (%d of %d held-out recordings)", 100 * e.accuracy(), e.correct, e.recordings);
  if (!textiles.empty()) std::printf("; textiles %.2f %%", 100 * e.accuracy_of(textiles));
  std::printf("\n  %d without a steady slide (counted wrong), %d ties broken by margin, %d of unknown materials skipped\n",
              e.no_contact, e.ties, e.unknown_class);
  for (const auto& m : e.mistakes) std::printf("  wrong: %s\n", m.c_str());
  std::printf("  %.1f s (reading and features included; the votes alone %.2f ms a recording)\n", seconds_since(t0),
              1000 * classify_s / e.recordings);
  if (!command.confusion_png.empty() && !cv::imwrite(command.confusion_png, draw_confusion(e))) {
    std::fprintf(stderr, "graspflow tactile eval: cannot write %s\n", command.confusion_png.c_str());
    return 1;
  }
  if (!command.json.empty()) {
    nlohmann::json j;
    j["model"] = command.model;
    j["recordings"] = e.recordings;
    j["correct"] = e.correct;
    j["accuracy"] = e.accuracy();
    j["textile_accuracy"] = textiles.empty() ? nlohmann::json() : nlohmann::json(e.accuracy_of(textiles));
    j["no_contact"] = e.no_contact;
    j["ties"] = e.ties;
    j["classes"] = e.class_names;
    j["class_ids"] = e.class_ids;
    j["confusion"] = e.confusion;
    j["mistakes"] = e.mistakes;
    std::ofstream(command.json) << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace graspflow::cli
