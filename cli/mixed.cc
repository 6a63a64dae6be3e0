// graspflow synth --scene mixed, graspflow detector overlaps (docs/mixed-piles.md).
#include "cli/mixed.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "cli/progress.h"
#include "cli/threads.h"
#include "mixed/pile.h"
#include "rotated_box/overlap.h"
#include "sim/mixed_pile.h"
#include "stages/opencv_threads.h"

namespace graspflow::cli {

namespace fs = std::filesystem;

namespace {

// "700,100,200" as three counts.
bool parse_splits(const std::string& text, std::vector<int>& counts) {
  counts.clear();
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    char* end = nullptr;
    const long n = std::strtol(part.c_str(), &end, 10);
    if (part.empty() || *end != '\0' || n < 0 || n > 1000000) return false;
    counts.push_back(static_cast<int>(n));
  }
  return counts.size() == mixed::splits().size();
}

Status write_intrinsics(const fs::path& path, const cv::Matx33d& k, cv::Size size) {
  std::ofstream out(path);
  out << "# graspflow synth --scene mixed: the colour camera (depth is registered to it)\n"
      << "fx: " << k(0, 0) << "\nfy: " << k(1, 1) << "\ncx: " << k(0, 2) << "\ncy: " << k(1, 2) << "\nwidth: " << size.width
      << "\nheight: " << size.height << "\n";
  return out ? Status::ok() : Status::error(path.string() + ": cannot write it");
}

}  // namespace

int mixed_synth(const MixedSynthCommand& command) {
  std::vector<int> counts;
  if (!parse_splits(command.splits, counts)) {
    std::fprintf(stderr, "graspflow synth: --splits is three counts, train,val,test (e.g. 700,100,200), not '%s'\n",
                 command.splits.c_str());
    return 2;
  }
  std::error_code ec;
  for (const std::string& split : mixed::splits())
    for (const char* folder : {"color", "depth", "labels", "truth"}) fs::create_directories(fs::path(command.out) / split / folder, ec);
  if (ec) {
    std::fprintf(stderr, "graspflow synth: %s: %s\n", command.out.c_str(), ec.message().c_str());
    return 1;
  }
  // OpenCV fills its table of image codecs on first use, unguarded: fill it before the threads.
  if (!cv::haveImageWriter(".png")) {
    std::fprintf(stderr, "graspflow synth: this OpenCV cannot write .png files\n");
    return 1;
  }
  sim::MixedPileSettings settings;
  settings.size = {command.width, command.height};
  settings.towels = command.towels;
  vision::use_engine_threads_only();
  int total = 0;
  for (int n : counts) total += n;
  CountProgress progress("mixed piles", static_cast<uint64_t>(total), "images");
  std::vector<cv::Matx33d> intrinsics(counts.size());
  // Image i of split s is drawn from its own seed: any number of jobs gives the same set.
  const Status s = for_each_index(total, threads_or_cores(command.jobs), [&](int index) -> Status {
    size_t split = 0;
    int i = index;
    while (i >= counts[split]) i -= counts[split++];
    std::mt19937_64 rng(command.seed * 1000003ull + split * 10000019ull + static_cast<uint64_t>(i));
    Result<sim::MixedPileView> view = sim::render_mixed_pile(settings, rng);
    if (!view) return view.status();
    char name[32];
    std::snprintf(name, sizeof name, "%06d", i);
    const fs::path dir = fs::path(command.out) / mixed::splits()[split];
    cv::Mat depth_mm;
    view->depth_m.convertTo(depth_mm, CV_16U, 1000);
    const std::vector<std::pair<std::string, const cv::Mat*>> images{
        {"color", &view->bgr}, {"depth", &depth_mm}, {"labels", &view->labels}};
    for (const auto& [folder, image] : images) {
      const std::string path = (dir / folder / (std::string(name) + ".png")).string();
      if (!cv::imwrite(path, *image)) return Status::error(path + ": cannot write it");
    }
    if (Status w = mixed::write_truth((dir / "truth" / (std::string(name) + ".yml")).string(), view->truth); !w.is_ok())
      return w;
    if (i == 0) intrinsics[split] = view->intrinsics;
    progress.step();
    return Status::ok();
  });
  if (!s.is_ok()) {
    std::fprintf(stderr, "graspflow synth: %s\n", s.message().c_str());
    return 1;
  }
  for (size_t split = 0; split < counts.size(); ++split) {
    if (counts[split] == 0) continue;
    if (Status w = write_intrinsics(fs::path(command.out) / mixed::splits()[split] / "intrinsics.yml", intrinsics[split],
                                    settings.size);
        !w.is_ok()) {
      std::fprintf(stderr, "graspflow synth: %s\n", w.message().c_str());
      return 1;
    }
  }
  std::ofstream meta(fs::path(command.out) / "dataset.yml");
  meta << "# graspflow synth --scene mixed (docs/mixed-piles.md)\n"
       << "kind: mixed_piles\nseed: " << command.seed << "\ntrain: " << counts[0] << "\nval: " << counts[1]
       << "\ntest: " << counts[2] << "\nwidth: " << command.width << "\nheight: " << command.height
       << "\ntowels: " << (command.towels ? "true" : "false") << "\n";
  std::printf("wrote %d mixed piles (train %d, val %d, test %d) to %s\n", total, counts[0], counts[1], counts[2],
              command.out.c_str());
  return 0;
}

int overlap_curve(const OverlapCurveCommand& command) {
  // Fig. 4's scene: a grey box that stays, a blue one of other sides beside it that turns about
  // its own centre (docs/mixed-piles.md says the sizes).
  const rotated_box::Box grey{0, 0, 120, 50, 0};
  std::ofstream out(command.out);
  if (!out) {
    std::fprintf(stderr, "graspflow detector overlaps: %s: cannot write it\n", command.out.c_str());
    return 1;
  }
  out << "# graspflow detector overlaps: a 100 x 40 box centred (15, 8) px from a 120 x 50 box, turned\n"
      << "# angle_deg\tiou\tariou\triou\tgiou\tgriou\tgariou\n";
  for (int deg = 0; deg <= 180; ++deg) {
    const rotated_box::Box blue{15, 8, 100, 40, deg * CV_PI / 180};
    const rotated_box::Overlaps<double> o = rotated_box::overlaps(blue, grey);
    out << deg << '\t' << rotated_box::exact_iou(blue, grey) << '\t' << o.ariou << '\t' << o.riou << '\t'
        << rotated_box::exact_giou(blue, grey) << '\t' << o.griou << '\t' << o.gariou << '\n';
  }
  out.close();
  std::printf("wrote %s\n", command.out.c_str());
  if (command.plot.empty()) return 0;
  const std::string script = "set terminal pngcairo size 900,520 font 'sans,11'; set output '" + command.plot +
                             "'; set xlabel 'angle between the boxes (degrees)'; set ylabel 'overlap'; set grid; "
                             "set key outside right; set xrange [0:180]; set xtics 30; "
                             "plot '" + command.out + "' using 1:2 with lines lw 2 title 'IoU (exact)', "
                             "'' using 1:3 with lines lw 2 title 'ArIoU', '' using 1:4 with lines lw 2 title 'RIoU', "
                             "'' using 1:5 with lines lw 2 dt 2 title 'GIoU (exact)', "
                             "'' using 1:6 with lines lw 2 dt 2 title 'GRIoU'";
  const std::string call = "gnuplot -e \"" + script + "\"";
  if (std::system(call.c_str()) != 0) {
    std::fprintf(stderr, "graspflow detector overlaps: gnuplot failed; the table %s is written\n", command.out.c_str());
    return 1;
  }
  std::printf("wrote %s\n", command.plot.c_str());
  return 0;
}

}  // namespace graspflow::cli
