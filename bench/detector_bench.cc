// detector_bench: source 004's rotated-box detector on one core (docs/mixed-piles.md): one
// 640x480 RGB-D frame of a simulated pile through detect() with the shipped model (the input
// made, the network, Eq. 1 to 5, NMS by RIoU), median of N calls; the goal is under 50 ms.
//
//   detector_bench [--repeats N] [--json FILE] [--model FILE]
#include <chrono>
#include <cstring>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "bench/measure.h"
#include "detector/inference.h"
#include "sim/mixed_pile.h"
#include "stages/opencv_threads.h"

using namespace graspflow;

int main(int argc, char** argv) {
  int repeats = 30;
  std::string json_path, model = std::string(GRASPFLOW_SOURCE_DIR) + "/models/mixed_detector.pt";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--model") && i + 1 < argc) model = argv[++i];
    else {
      std::fprintf(stderr, "usage: detector_bench [--repeats N] [--json FILE] [--model FILE]\n");
      return 2;
    }
  }
  vision::use_engine_threads_only();
  detector::use_one_torch_thread();  // one core, as the stage runs it
  Result<detector::RotatedYolo> net = detector::load_model(model);
  if (!net) {
    std::fprintf(stderr, "detector_bench: %s\n", net.message().c_str());
    return 2;
  }
  std::mt19937_64 rng(4242);
  const Result<sim::MixedPileView> pile = sim::render_mixed_pile({}, rng);
  detector::DetectOptions options;
  size_t found = 0;
  (void)detector::detect(*net, pile->bgr, pile->depth_m, options);  // the first call allocates
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto begin = std::chrono::steady_clock::now();
    found = detector::detect(*net, pile->bgr, pile->depth_m, options).size();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
  }
  const bench::Spread t = bench::spread(ms);
  const bool met = t.median < 50;
  std::printf("detector_bench: one core, median of %d calls\n  detect() on a %dx%d RGB-D frame (network input %dx%d): "
              "%.1f ms (min %.1f, max %.1f), %zu boxes; goal < 50 ms: %s\n",
              repeats, pile->bgr.cols, pile->bgr.rows, (*net)->config.input_width, (*net)->config.input_height, t.median,
              t.min, t.max, found, met ? "met" : "NOT met");
  if (!json_path.empty())
    std::ofstream(json_path) << nlohmann::json{{"median_ms", t.median}, {"min_ms", t.min}, {"max_ms", t.max},
                                               {"repeats", repeats}, {"boxes", found}}.dump(2)
                             << "\n";
  return met ? 0 : 1;
}
