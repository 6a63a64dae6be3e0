// hanging_bench: the graspability check of source 003 (section 4.3.3) on a towel simulated as
// cloth, hanging from one gripper and seen by the Kinect-like depth camera at 1632x1224: the
// exhaustive test (4 points, every orientation in 18-degree steps: 2200 per point) at the grasp
// grasp.lowest_point finds, on one core, median of N calls. Source 003: 5.6 s per candidate; the
// goal: under 0.5 s.
//
//   hanging_bench [--repeats N] [--json FILE]
#include <chrono>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bench/measure.h"
#include "stages/capture/synthetic_towel.h"
#include "stages/grasp/graspability.h"
#include "stages/grasp/lowest_point.h"
#include "stages/payload/depth.h"
#include "stages/segment/depth_cone.h"

using namespace graspflow;
using namespace graspflow::vision;

int main(int argc, char** argv) {
  int repeats = 5;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: hanging_bench [--repeats N] [--json FILE]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);
  SyntheticTowelSource source;
  const Contract contract = SyntheticTowelSource::contract();
  Params p = Params::defaults(contract.params);
  p.set("views", int64_t{1});
  p.set("depth_camera", true);
  if (!source.open(p).is_ok()) return 1;
  FrameContext view(contract, 0, Clock::now(), {}, nullptr);
  if (!source.process(view).is_ok()) return 1;
  const Packet& depth = view.outputs()[contract.output_index("depth")];
  const FrameInfo& info = view.outputs()[contract.output_index("info")].get<FrameInfo>();
  const DepthImage& d = depth.get<DepthImage>();
  const cv::Mat xyz = DepthConeSegment::points_of(d);
  const cv::Mat mask = DepthConeSegment::segment(xyz, info.grips.front(), DepthConeSegment::Settings{}, {0, 1, 0});
  std::vector<cv::Vec3f> cloud;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<uchar>(y, x) && d.has(x, y)) cloud.push_back(d.point(x, y));
  const auto lowest = LowestPointGrasp::find(cloud, {0, 1, 0}, 0.03, 0.01, {0.02, 0.03, 0.04, 0.05}, true);
  if (!lowest) {
    std::fprintf(stderr, "hanging_bench: no lowest point\n");
    return 1;
  }
  const auto build_begin = std::chrono::steady_clock::now();
  const Graspability graspability(cloud);
  const double build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - build_begin).count();
  std::vector<double> ms;
  GraspTrial best;
  bool found = false;
  for (int r = 0; r < repeats; ++r) {
    const auto begin = std::chrono::steady_clock::now();
    const auto checked = graspability.check(VirtualGripper{}, lowest->grasp.position, lowest->grasp.approach.cross(lowest->grasp.closing));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
    found = checked.has_value();
    if (found) best = *checked;
  }
  const bench::Spread s = bench::spread(ms);
  std::printf("hanging_bench: %zu cloth points; the k-d tree built in %.1f ms\n", cloud.size(), build_ms);
  std::printf("  graspability check (4 points x %zu orientations): %.1f ms per candidate (min %.1f, max %.1f), "
              "one core; source 003: 5600 ms; goal < 500 ms: %s\n",
              Graspability::orientations(18).size(), s.median, s.min, s.max, s.median < 500 ? "met" : "NOT met");
  if (found)
    std::printf("  best: cost %.3f, md %.1f mm, %d of %d points in the grasp area\n", best.cost, best.md * 1000, best.ga,
                best.fp);
  else
    std::printf("  best: no free orientation\n");
  if (!json_path.empty())
    std::ofstream(json_path) << nlohmann::json{{"cloud_points", cloud.size()},
                                               {"check_ms", {{"median", s.median}, {"min", s.min}, {"max", s.max}}},
                                               {"free", found}}
                                    .dump(2)
                             << "\n";
  return s.median < 500 ? 0 : 1;
}
