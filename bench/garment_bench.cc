// garment_bench: source 003's spread-garment pipeline on one core (docs/garments.md): the
// matching of one image's contour to each polygonal model (Algorithm 1 over every shift and r:
// the goal, under 20 ms at N = 20), with the count of evaluated costs beside N^5 M, and
// the segmentation of one 1280x1024 image on a wooden table (segment.table), median of N calls.
// The models are learned from 40 drawn outlines per category, as graspflow garments train does.
//
//   garment_bench [--repeats N] [--json FILE]
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/measure.h"
#include "garment/contour.h"
#include "garment/matching.h"
#include "garment/outlines.h"
#include "sim/spread_garment.h"
#include "stages/opencv_threads.h"
#include "stages/segment/table.h"

using namespace graspflow;

namespace {

template <class F>
bench::Spread time_ms(int repeats, F&& f) {
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto begin = std::chrono::steady_clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
  }
  return bench::spread(ms);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 20;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: garment_bench [--repeats N] [--json FILE]\n");
      return 2;
    }
  }
  vision::use_engine_threads_only();  // one core: OpenCV's own pool off
  nlohmann::json json;
  bool met = true;
  std::printf("garment_bench: one core, median of %d calls\n", repeats);
  std::printf("  %-20s %4s %3s %10s %12s %12s %8s\n", "matching", "N", "M", "ms", "evaluations", "N^5 M", "goal");
  for (const std::string& category : garment::categories()) {
    std::mt19937_64 rng(42);
    std::vector<garment::LabelledOutline> samples;
    for (int i = 0; i < 40; ++i) samples.push_back(garment::random_garment(category, rng)->shape);
    const garment::GarmentModel model = *garment::learn(*garment::topology(category), samples);
    // Every model at N = 20, the text's largest, whatever its own N: the goal's case.
    const int n = 20;
    const std::vector<cv::Point2d> contour = garment::simplify(garment::random_garment(category, rng)->shape.outline, n);
    garment::MatchResult result;
    const bench::Spread t = time_ms(repeats, [&] { result = garment::match(model, contour); });
    const double bound = std::pow(n, 5) * model.vertices();
    met = met && t.median < 20;
    std::printf("  %-20s %4d %3d %10.3f %12llu %12.0f %8s\n", category.c_str(), n, model.vertices(), t.median,
                static_cast<unsigned long long>(result.evaluations), bound, t.median < 20 ? "met" : "NOT met");
    json["matching"][category] = {{"n", n},         {"m", model.vertices()}, {"median_ms", t.median},
                                  {"min_ms", t.min}, {"max_ms", t.max},       {"evaluations", result.evaluations},
                                  {"n5m", bound}};
  }
  std::mt19937_64 rng(7);
  const auto view = sim::render_spread_garment("short_sleeved_shirt", {}, rng);
  vision::TableSegment::Settings s;
  const bench::Spread seg = time_ms(repeats, [&] { (void)vision::TableSegment::segment(view->bgr, nullptr, s); });
  std::printf("  segment.table on a %dx%d image (the table learned from its border each call): %.1f ms (min %.1f, max "
              "%.1f)\n",
              view->bgr.cols, view->bgr.rows, seg.median, seg.min, seg.max);
  json["segment_ms"] = {{"median", seg.median}, {"min", seg.min}, {"max", seg.max}};
  json["repeats"] = repeats;
  if (!json_path.empty()) std::ofstream(json_path) << json.dump(2) << "\n";
  return met ? 0 : 1;
}
