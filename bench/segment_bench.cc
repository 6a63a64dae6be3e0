// segment_bench: segment.background on a real 2208x1242 frame of the shipped video (frame 720,
// the cloth hanging from the gripper), on one core, against segment.chroma_key on the same
// frame (the method it replaces, which keys the whole frame): milliseconds per frame, median of
// N calls, and the ratio. The goal: under 60 ms per frame on one core.
//
//   segment_bench [--repeats N] [--json FILE]
#include <chrono>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "bench/measure.h"
#include "engine/stage.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"
#include "stages/segment/background.h"
#include "stages/segment/chroma_key.h"

using namespace graspflow;
using namespace graspflow::vision;

namespace {

/// The median time of `repeats` calls of `stage.process` on one frame, in ms.
bench::Spread time_stage(Stage& stage, const Contract& contract, const std::vector<std::vector<Packet>>& in,
                         int repeats) {
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    FrameContext ctx(contract, static_cast<uint64_t>(r), Clock::now(), in, nullptr);
    const auto begin = std::chrono::steady_clock::now();
    const Status status = stage.process(ctx);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
    if (!status.is_ok()) {
      std::fprintf(stderr, "segment_bench: %s\n", status.message().c_str());
      std::exit(1);
    }
  }
  return bench::spread(ms);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 50;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: segment_bench [--repeats N] [--json FILE]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);  // one core, as the goal says
  const std::string video = std::string(GRASPFLOW_SOURCE_DIR) + "/../shared/data/real-hanging-cloth/episode.mp4";
  cv::VideoCapture capture(video, cv::CAP_FFMPEG);
  if (!capture.isOpened()) {
    std::fprintf(stderr, "segment_bench: cannot read %s\n", video.c_str());
    return 1;
  }
  BackgroundSegment background;
  const Contract bg_contract = BackgroundSegment::contract();
  Params p = Params::defaults(bg_contract.params);
  p.set("learn_every", int64_t{1});
  if (!background.open(p).is_ok()) return 1;
  cv::Mat image, judged;
  for (int i = 0; i <= 720 && capture.read(image); ++i) {
    if (i == 720) judged = image.clone();
    if (i < 60 || i > 220 || i % 10) continue;  // learn as graphs/real_hanging_cloth.yaml does
    FrameInfo without_grip;
    without_grip.index = i;
    std::vector<std::vector<Packet>> in = {{Packet::make<Image>(Image{image.clone(), video}, i, Clock::now())},
                                           {Packet::make<FrameInfo>(without_grip, i, Clock::now())}};
    FrameContext ctx(bg_contract, static_cast<uint64_t>(i), Clock::now(), std::move(in), nullptr);
    (void)background.process(ctx);
  }
  FrameInfo info;
  info.index = 720;
  info.grips.push_back({1122, 180});
  const std::vector<std::vector<Packet>> bg_in = {{Packet::make<Image>(Image{judged, video}, 0, Clock::now())},
                                                  {Packet::make<FrameInfo>(info, 0, Clock::now())}};
  const bench::Spread bg = time_stage(background, bg_contract, bg_in, repeats);

  ChromaKeySegment chroma;
  const Contract ck_contract = ChromaKeySegment::contract();
  if (!chroma.open(Params::defaults(ck_contract.params)).is_ok()) return 1;
  const std::vector<std::vector<Packet>> ck_in = {{Packet::make<Image>(Image{judged, video}, 0, Clock::now())}};
  const bench::Spread ck = time_stage(chroma, ck_contract, ck_in, repeats);

  std::printf("segment_bench: a %dx%d frame, one core, median of %d calls\n", judged.cols, judged.rows, repeats);
  std::printf("  segment.background  %7.2f ms (min %.2f, max %.2f)  goal < 60 ms: %s\n", bg.median, bg.min, bg.max,
              bg.median < 60 ? "met" : "NOT met");
  std::printf("  segment.chroma_key  %7.2f ms (min %.2f, max %.2f)  (keys the whole frame)\n", ck.median, ck.min,
              ck.max);
  std::printf("  ratio background / chroma_key: %.2f\n", bg.median / ck.median);
  if (!json_path.empty()) {
    nlohmann::json j = {{"frame", {judged.cols, judged.rows}},
                        {"repeats", repeats},
                        {"background_ms", {{"median", bg.median}, {"min", bg.min}, {"max", bg.max}}},
                        {"chroma_key_ms", {{"median", ck.median}, {"min", ck.min}, {"max", ck.max}}}};
    std::ofstream(json_path) << j.dump(2) << "\n";
  }
  return bg.median < 60 ? 0 : 1;
}
