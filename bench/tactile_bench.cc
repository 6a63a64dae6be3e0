// tactile_bench: what classifying one recording costs on one core (docs/tactile.md; issue 22's
// bar: under 5 ms). A model is trained on 60 % of ../shared/data/biotac-slide (seed 1) with the
// settings cross-validation picks there (k 32, redundancy 0.9, C 30, gamma 0.25 / k), so the
// setup takes seconds rather than the full search's half minute; every held-out recording is
// then read, mended and cut to its steady slide, turned into features and voted on, each step timed.
//
//   tactile_bench [--repeats N] [--data DIR] [--json FILE] [--markdown FILE]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bench/measure.h"
#include "tactile/features.h"
#include "tactile/training.h"

using namespace graspflow;
using Clock = std::chrono::steady_clock;

namespace {
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  std::string data = std::string(GRASPFLOW_SOURCE_DIR) + "/../shared/data/biotac-slide", json_path, markdown_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--data") && i + 1 < argc) data = argv[++i];
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--markdown") && i + 1 < argc) markdown_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: tactile_bench [--repeats N] [--data DIR] [--json FILE] [--markdown FILE]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);
  auto files = tactile::list_biotac_recordings(data);
  if (!files) {
    std::fprintf(stderr, "tactile_bench: %s\n", files.message().c_str());
    return 1;
  }
  tactile::TrainingOptions options;
  options.ks = {32};
  options.max_correlations = {0.9};
  options.cs = {30};
  options.gamma_scales = {0.25};
  options.threads = 1;
  auto samples = tactile::load_samples(*files, options.contact, 1);
  if (!samples) {
    std::fprintf(stderr, "tactile_bench: %s\n", samples.message().c_str());
    return 1;
  }
  const tactile::Split split = tactile::split_by_recording(*files, 0.6, 1, 0);
  auto model = tactile::train_model(*samples, split, options, [](const std::string&) {});
  if (!model) {
    std::fprintf(stderr, "tactile_bench: %s\n", model.message().c_str());
    return 1;
  }
  std::vector<double> read_ms, feature_ms, vote_ms, classify_ms;
  int correct = 0, total = 0;
  for (int r = 0; r < repeats; ++r)
    for (size_t i : split.test) {
      auto t = Clock::now();
      auto w = tactile::read_biotac_csv((*files)[i].path);
      read_ms.push_back(ms_since(t));
      if (!w) continue;
      t = Clock::now();
      tactile::ContactSpan span;
      const tactile::TactileWindow slide = tactile::steady_slide(*w, model->contact, span);
      if (!span.found) continue;
      const std::vector<float> f = tactile::features(slide);
      feature_ms.push_back(ms_since(t));
      const auto t_vote = Clock::now();
      const tactile::Vote v = model->classifier.classify(f);
      vote_ms.push_back(ms_since(t_vote));
      classify_ms.push_back(ms_since(t));
      if (r == 0) correct += v.winner >= 0 && model->class_ids[v.winner] == (*files)[i].material, ++total;
    }
  nlohmann::json out;
  std::string md = "### Classifying one recording, one core (" + std::to_string(total) +
                   " held-out recordings, 20 materials, 190 pairs)\n\n| step | ms per recording (median) | min | max |\n"
                   "|---|---:|---:|---:|\n";
  char line[200];
  for (auto [name, v] : {std::pair{"reading the CSV", &read_ms}, std::pair{"glitches, contact and features", &feature_ms},
                         std::pair{"190 SVMs voting", &vote_ms}, std::pair{"classifying (features + votes)", &classify_ms}}) {
    const bench::Spread s = bench::spread(*v);
    std::snprintf(line, sizeof line, "| %s | %.3f | %.3f | %.3f |\n", name, s.median, s.min, s.max);
    md += line;
    out[name] = {{"median_ms", s.median}, {"min_ms", s.min}, {"max_ms", s.max}};
  }
  std::snprintf(line, sizeof line, "\n(%d of %d right with this model.)\n", correct, total);
  md += line;
  out["correct"] = correct;
  out["total"] = total;
  std::printf("%s", md.c_str());
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
  return 0;
}
