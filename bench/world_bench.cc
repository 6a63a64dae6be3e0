// world_bench: the simulated robot cell's two costs on one core (docs/world.md).
//   physics  simulated seconds per wall second of the hanging scene (a towel held by a point
//            and swinging, the other gripper idle), no camera rendering, at several cloth
//            resolutions: the one with about 40 nodes is issue 16's bar (10x real time);
//   cameras  the stereo pair at 1632x1224 (2 Mpx each eye), rendered, blurred and noised:
//            milliseconds per pair (bar: 150 ms).
// One core: OpenCV's own threads are off (cv::setNumThreads(1)).
//
//   world_bench [--repeats N] [--json FILE] [--markdown FILE]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bench/measure.h"
#include "engine/allocator.h"
#include "world/cell.h"

using namespace graspflow;
using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  std::string json_path, markdown_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--markdown") && i + 1 < argc) markdown_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: world_bench [--repeats N] [--json FILE] [--markdown FILE]\n");
      return 2;
    }
  }
  keep_freed_memory();  // as graspflow-world does
  cv::setNumThreads(1);
  nlohmann::json out;
  std::string md = "### The cell's physics: the hanging scene, no camera, one core, 5 simulated s per run\n\n";
  md += "| resolution | nodes | simulated s per wall s (median) | min | max |\n|---:|---:|---:|---:|---:|\n";
  char line[256];
  for (int resolution : {8, 20, 30}) {
    std::vector<double> factor;
    int nodes = 0;
    for (int r = 0; r < repeats; ++r) {
      world::CellSpec spec = world::CellSpec::standard();
      spec.scene = world::SceneKind::Hanging;
      spec.towel.resolution = resolution;
      spec.cameras.clear();
      spec.start_settle_s = 0.5;
      spec.seed = static_cast<uint64_t>(r + 1);
      world::Cell cell(spec);
      nodes = cell.physics().nodes(0);
      const double start_s = cell.simulated_s();
      const auto t = Clock::now();
      while (cell.simulated_s() - start_s < 5.0) cell.step();
      factor.push_back((cell.simulated_s() - start_s) / seconds_since(t));
    }
    const bench::Spread f = bench::spread(factor);
    out["physics"].push_back({{"resolution", resolution}, {"nodes", nodes}, {"real_time_factor_median", f.median},
                              {"min", f.min}, {"max", f.max}});
    std::snprintf(line, sizeof line, "| %d | %d | %.1f | %.1f | %.1f |\n", resolution, nodes, f.median, f.min, f.max);
    md += line;
  }

  md += "\n### The cell's stereo pair at 1632x1224, one core\n\n";
  md += "| scene | ms per pair (median) | min | max |\n|---|---:|---:|---:|\n";
  for (world::SceneKind scene : {world::SceneKind::Hanging, world::SceneKind::Pile}) {
    world::CellSpec spec = world::CellSpec::standard();
    spec.scene = scene;
    spec.start_settle_s = 0.5;
    world::Cell cell(spec);
    const int stereo = cell.camera_index("stereo");
    std::vector<double> ms;
    for (int r = 0; r < repeats + 2; ++r) {
      const auto t = Clock::now();
      const world::CameraImages images = cell.render(stereo, r + 1);
      ms.push_back(seconds_since(t) * 1000);
      if (images.right.empty()) return 1;
    }
    const bench::Spread m = bench::spread(ms);
    out["stereo_render"].push_back({{"scene", world::to_string(scene)}, {"ms_median", m.median}, {"ms_min", m.min},
                                    {"ms_max", m.max}});
    std::snprintf(line, sizeof line, "| %s | %.0f | %.0f | %.0f |\n", world::to_string(scene), m.median, m.min, m.max);
    md += line;
  }
  std::printf("%s", md.c_str());
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
  return 0;
}
