// graspflow eval: the detector and the paper's baselines scored on a data set (section V).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/optflow.hpp>

#include "cli/progress.h"
#include "cli/synth.h"
#include "engine/graph.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "engine/scheduler.h"
#include "eval/dataset.h"
#include "eval/flow_error.h"
#include "eval/harris.h"
#include "eval/matching.h"
#include "eval/outline.h"
#include "stages/corners/ransac.h"
#include "stages/flow/truth.h"
#include "stages/paper_scale.h"
#include "stages/payload/border.h"
#include "stages/payload/corners.h"
#include "stages/payload/flow.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"

namespace graspflow::cli {

namespace fs = std::filesystem;

namespace {

constexpr double kDownscale = 0.25;           // of the maps the Harris response is computed on
constexpr double kMatchPx = 150;              // at 3312x4416 (section V): about 3 cm
const double kHarrisK[] = {0.04, 0.1, 0.2};  // the grid searched, as in section V
const double kHarrisB[] = {75, 150, 250};  // reaching below the paper's: the towels are smaller in the frame
const double kHarrisR[] = {225, 450, 600};
constexpr int kSettings = 3 * 3 * 3;

eval::HarrisSetting setting(int i) { return {kHarrisK[i / 9], kHarrisB[(i / 3) % 3], kHarrisR[i % 3]}; }

enum Map { EdgeMap = 0, BorderMap = 1 };

/// What eval keeps of one frame: every method's detections (Harris ones with their response).
struct FrameResult {
  std::vector<cv::Point2f> bc_ransac, ransac;
  // The outline E_t, each point's disk-averaged score and whether it is in B_t: scored against
  // the hem maps where the data set has them.
  std::vector<cv::Point2f> edges;
  std::vector<float> edge_score;
  std::vector<uint8_t> edge_border;
  std::vector<eval::Peak> harris[2][kSettings];
  cv::Size size;
  // The graph's flow against the true flow, where the data set has it: on the towel, and on
  // the band E'_t that border classification carries its score across.
  eval::FlowError flow_towel, flow_band;
};

// eval.collect: the stage eval adds to the graph; it sees each frame's corners, foreground and
// border map and computes the baselines on them, in the engine's workers. Given the graph's
// flow and the image (eval_graph links both where the data set has the true flow), it scores
// that flow against the true flow beside the image too.
class Collect : public Stage {
 public:
  /// `corners`: the settings of the graph's corners.ransac, which the RANSAC baseline runs with.
  Collect(std::map<uint64_t, FrameResult>* out, std::mutex* mutex, vision::RansacCorners::Settings corners)
      : out_(out), mutex_(mutex), corners_(std::move(corners)) {}
  static Contract contract() {
    Contract c("eval.collect", "graspflow eval's recorder (added by eval, not for graph files)");
    c.optional_input<vision::Corners2D>("corners", "the detector's corners");
    c.input<vision::Foreground>("foreground", "the foreground and its edge map");
    c.input<vision::BorderMap>("border", "the border points");
    c.optional_input<vision::FrameInfo>("info", "where the gripper holds the cloth");
    c.optional_input<vision::FlowField>("flow", "the flow border classification ran on");
    c.optional_input<vision::Image>("image", "the left image, whose file names its true flow's");
    return c;
  }
  Status process(FrameContext& frame) override {
    FrameResult r;
    const auto& fg = frame.in<vision::Foreground>("foreground");
    const auto& border = frame.in<vision::BorderMap>("border");
    r.size = fg.mask.size();
    if (const auto* corners = frame.in_optional<vision::Corners2D>("corners"))
      for (const auto& c : *corners) r.bc_ransac.push_back(c.tip);
    // RANSAC on the raw edge map: every edge point is a border point; the detector's own
    // search, scaling and seed.
    for (const auto& c : vision::fit_corners(fg.edges, corners_.search_at(r.size), corners_.sample_seed(frame.seq())))
      r.ransac.push_back(c.tip);
    for (const auto& e : fg.edges) r.edges.push_back(e.position);
    r.edge_score = border.edge_score;  // both per point of E_t, in its order
    r.edge_border = border.edge_border;
    std::vector<cv::Point2f> border_points;
    for (const auto& e : border.points) border_points.push_back(e.position);
    const cv::Mat maps[2] = {eval::point_map(r.edges, r.size, kDownscale),
                             eval::point_map(border_points, r.size, kDownscale)};
    for (int m = 0; m < 2; ++m)
      for (int i = 0; i < kSettings; ++i) r.harris[m][i] = eval::harris_peaks(maps[m], r.size, kDownscale, setting(i));
    // The detector drops corners where the gripper holds the cloth (grip_radius_px); the
    // baselines get the same knowledge, so that only the method differs.
    const auto* info = frame.in_optional<vision::FrameInfo>("info");
    if (info && corners_.grip_radius_px > 0) {
      const double radius = corners_.grip_radius_at(r.size);
      const auto at_grip = [&](const cv::Point2f& p) { return info->near_grip(p, radius); };
      std::erase_if(r.ransac, at_grip);
      for (auto& per_map : r.harris)
        for (auto& peaks : per_map) std::erase_if(peaks, [&](const eval::Peak& p) { return at_grip(p.position); });
    }
    const auto* flow = frame.in_optional<vision::FlowField>("flow");
    const auto* image = frame.in_optional<vision::Image>("image");
    if (flow && image) {
      const fs::path path = vision::true_flow_path(image->source);
      const cv::Mat truth = cv::readOpticalFlow(path.string());
      if (truth.empty() || truth.size() != r.size)
        return Status::error(path.string() + ": missing, or not a flow of the frame's size");
      r.flow_towel.add(flow->to_previous, truth, fg.mask);
      r.flow_band.add(flow->to_previous, truth, border.score > 0);
    }
    std::lock_guard lock(*mutex_);
    (*out_)[frame.seq()] = std::move(r);
    return Status::ok();
  }

 private:
  std::map<uint64_t, FrameResult>* out_;
  std::mutex* mutex_;
  vision::RansacCorners::Settings corners_;
};

/// The first stage of `g` whose type gives a T (a Corners2D, a BorderMap, ...), and the name
/// of that output: eval finds the detector's parts by what they produce, through the registry.
template <class T>
std::pair<const StageSpec*, std::string> producer_of(const GraphFile& g) {
  for (const auto& s : g.stages)
    if (const StageType* t = StageRegistry::global().find(s.type.text))
      for (const auto& out : t->contract.outputs)
        if (out.type.index == PortType::of<T>().index) return {&s, out.name};
  return {nullptr, ""};
}

/// The input of stage `s` that reads a T, or nullptr.
template <class T>
const InputSpec* input_of(const StageSpec& s) {
  const StageType* t = StageRegistry::global().find(s.type.text);
  if (!t) return nullptr;
  for (const InputSpec& in : s.inputs)
    if (const PortSpec* p = t->contract.find_input(in.port); p && p->type.index == PortType::of<T>().index) return &in;
  return nullptr;
}

/// The type of the stage whose flow border classification reads; empty if it reads none.
std::string border_flow_type(const GraphFile& g) {
  const StageSpec* border = producer_of<vision::BorderMap>(g).first;
  const InputSpec* flow = border ? input_of<vision::FlowField>(*border) : nullptr;
  if (!flow) return "";
  for (const StageSpec& s : g.stages)
    if (s.name == flow->from_stage) return s.type.text;
  return "";
}

/// The graph file, with its source swapped for capture.stereo_dir on `dir`, the collector
/// added, and the stages the collector does not need left out (stereo, the plane fit and the
/// grasp are the filtering section V leaves out). With `score_flow`, the collector also gets
/// the flow the border stage runs on, and the left image for the name of its true flow.
Status eval_graph(const GraphFile& original, const std::string& dir, bool score_flow, GraphFile& out) {
  out = original;
  const auto [corners, corners_port] = producer_of<vision::Corners2D>(out);
  const auto [border, border_port] = producer_of<vision::BorderMap>(out);
  const auto [segment, foreground_port] = producer_of<vision::Foreground>(out);
  if (!corners || !border || !segment)
    return Status::error(original.file + ": eval needs stages that give a foreground, a border map and corners");
  StageSpec* source = nullptr;
  for (auto& s : out.stages)
    if (s.inputs.empty()) source = &s;
  if (!source) return Status::error(original.file + ": no source stage");
  source->type.text = "capture.stereo_dir";
  source->params.clear();
  source->set_param("dir", Written{dir, source->where});
  StageSpec collect;
  collect.name = "eval_collect";
  collect.where = source->where;
  collect.type = Written{"eval.collect", source->where};
  const auto link = [&](const std::string& port, const StageSpec* from, const std::string& from_port) {
    InputSpec in;
    in.port = port;
    in.from_stage = from->name;
    in.from_port = from_port;
    in.where = in.from_where = from->where;
    collect.inputs.push_back(in);
  };
  link("corners", corners, corners_port);
  link("foreground", segment, foreground_port);
  link("border", border, border_port);
  link("info", source, "info");  // capture.stereo_dir's: frames.yml's grips
  if (score_flow) {
    link("image", source, "left");
    if (const InputSpec* in = input_of<vision::FlowField>(*border)) {
      InputSpec flow = *in;
      flow.port = "flow";
      flow.queue.clear();
      collect.inputs.push_back(flow);
    }
  }
  out.stages.push_back(collect);
  // Pictures the graph file asks for are the main job's; eval writes them only when --set asks.
  for (StageSpec& s : out.stages)
    std::erase_if(s.params, [](const WrittenSetting& p) { return p.name == "debug_dir" && p.value.where.line > 0; });
  // Keep the collector's ancestors only.
  std::set<std::string> needed{"eval_collect"};
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& s : out.stages)
      if (needed.count(s.name))
        for (const auto& in : s.inputs) grew |= needed.insert(in.from_stage).second;
  }
  std::erase_if(out.stages, [&](const StageSpec& s) { return !needed.count(s.name); });
  return Status::ok();
}

struct Scored {
  std::string method, parameters;
  eval::Counts counts;
};

/// The detections of frame `r` for a method, those of a Harris setting at or above `threshold`.
std::vector<cv::Point2f> harris_at(const FrameResult& r, int map, int i, float threshold) {
  std::vector<cv::Point2f> out;
  for (const auto& p : r.harris[map][i])
    if (p.response >= threshold) out.push_back(p.position);
  return out;
}

/// Section V, second evaluation: the bottommost corner leaves the detections and the truth.
void drop_bottommost(std::vector<cv::Point2f>& points) {
  if (points.empty()) return;
  points.erase(std::max_element(points.begin(), points.end(),
                                [](const cv::Point2f& a, const cv::Point2f& b) { return a.y < b.y; }));
}

struct Item {
  const FrameResult* result;
  const eval::FrameTruth* truth;
  bool train;
  bool second;  // held by one corner: in the second-corner evaluation
};

std::vector<cv::Point2f> positives(const eval::FrameTruth& t, bool second) {
  std::vector<cv::Point2f> out;
  const eval::CornerLabel* bottom = nullptr;
  for (const auto& c : t.corners)
    if (!c.held && (!bottom || c.left.y > bottom->left.y)) bottom = &c;
  for (const auto& c : t.corners)
    if (c.visible && !(second && &c == bottom)) out.push_back(c.left);
  return out;
}

eval::Counts score(const std::vector<Item>& items, bool train, bool second,
                   const std::function<std::vector<cv::Point2f>(const FrameResult&)>& detect) {
  eval::Counts counts;
  for (const Item& it : items) {
    if (it.train != train || (second && !it.second)) continue;
    std::vector<cv::Point2f> d = detect(*it.result);
    if (second) drop_bottommost(d);
    counts.add(d, positives(*it.truth, second), kMatchPx * vision::paper_scale(it.result->size));
  }
  return counts;
}

std::vector<Scored> evaluate_case(const std::vector<Item>& items, bool second) {
  std::vector<Scored> out;
  out.push_back({"BC+RANSAC", "", score(items, false, second, [](const FrameResult& r) { return r.bc_ransac; })});
  out.push_back({"RANSAC", "", score(items, false, second, [](const FrameResult& r) { return r.ransac; })});
  for (int map : {BorderMap, EdgeMap}) {
    // Grid search on the training split: every setting at every threshold among its responses.
    double best_f = -1;
    int best_i = 0;
    float best_t = 0;
    for (int i = 0; i < kSettings; ++i) {
      std::vector<float> responses;
      for (const Item& it : items)
        if (it.train && (!second || it.second))
          for (const auto& p : it.result->harris[map][i]) responses.push_back(p.response);
      std::sort(responses.begin(), responses.end());
      std::vector<float> thresholds;
      const size_t n = responses.size();
      for (size_t q = 0; q < 100 && n > 0; ++q) thresholds.push_back(responses[q * n / 100]);
      for (float t : thresholds) {
        const double f = score(items, true, second, [&](const FrameResult& r) { return harris_at(r, map, i, t); }).f_beta();
        if (f > best_f) best_f = f, best_i = i, best_t = t;
      }
    }
    const eval::HarrisSetting s = setting(best_i);
    char params[128];
    std::snprintf(params, sizeof params, "K=%.2g B=%.0f R=%.0f threshold=%.3g", s.k, s.block_px, s.radius_px, best_t);
    out.push_back({map == BorderMap ? "BC+Harris" : "Harris", params,
                   score(items, false, second, [&](const FrameResult& r) { return harris_at(r, map, best_i, best_t); })});
  }
  return out;
}

void print_table(const char* title, size_t images, const std::vector<Scored>& rows) {
  std::printf("\n%s (test split: %zu images)\n", title, images);
  std::printf("  %-10s %9s %7s %6s %6s %6s %6s   %s\n", "method", "precision", "recall", "F0.5", "TP", "FP", "FN",
              "parameters (from the training split)");
  for (const auto& r : rows)
    std::printf("  %-10s %9.3f %7.3f %6.3f %6llu %6llu %6llu   %s\n", r.method.c_str(), r.counts.precision(),
                r.counts.recall(), r.counts.f_beta(), static_cast<unsigned long long>(r.counts.tp),
                static_cast<unsigned long long>(r.counts.fp), static_cast<unsigned long long>(r.counts.fn),
                r.parameters.c_str());
}

nlohmann::json to_json(size_t images, const std::vector<Scored>& rows) {
  nlohmann::json j;
  j["test_images"] = images;
  for (const auto& r : rows)
    j["methods"][r.method] = {{"precision", r.counts.precision()}, {"recall", r.counts.recall()},
                              {"f0_5", r.counts.f_beta()},        {"tp", r.counts.tp},
                              {"fp", r.counts.fp},                {"fn", r.counts.fn},
                              {"parameters", r.parameters}};
  return j;
}

void print_outline(const eval::OutlineCounts& o) {
  const auto share = [](uint64_t a, uint64_t b) { return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0; };
  std::printf("\nBorder classification against the hem truth (test split: %llu outline points on a hem, %llu on "
              "folds)\n",
              static_cast<unsigned long long>(o.hem), static_cast<unsigned long long>(o.fold));
  std::printf("  B_t: precision %.3f (its points on a hem), recall %.3f (hem points in it), fold points in it %.3f\n",
              o.precision(), o.recall(), share(o.fold_border, o.fold));
  std::printf("  %-22s", "disk-averaged S above");
  for (float t : eval::OutlineCounts::kThresholds) std::printf(" %6.1f", t);
  std::printf("\n  %-22s", "hem points");
  for (int k = 0; k < eval::OutlineCounts::kLevels; ++k) std::printf(" %6.3f", share(o.hem_above[k], o.hem));
  std::printf("\n  %-22s", "fold points");
  for (int k = 0; k < eval::OutlineCounts::kLevels; ++k) std::printf(" %6.3f", share(o.fold_above[k], o.fold));
  std::printf("\n");
}

nlohmann::json outline_json(const eval::OutlineCounts& o) {
  nlohmann::json j = {{"hem_points", o.hem},         {"fold_points", o.fold},
                      {"hem_in_border", o.hem_border}, {"fold_in_border", o.fold_border},
                      {"precision", o.precision()},  {"recall", o.recall()}};
  for (int k = 0; k < eval::OutlineCounts::kLevels; ++k)
    j["above"].push_back({{"score", eval::OutlineCounts::kThresholds[k]},
                          {"hem", o.hem_above[k]},
                          {"fold", o.fold_above[k]}});
  return j;
}

void print_flow(const eval::FlowError& towel, const eval::FlowError& band) {
  std::printf("\nThe graph's flow against the true flow (test split; end-point error, px)\n");
  std::printf("  %-30s %10s %8s %8s %8s %8s %8s %8s\n", "", "pixels", "missing", "median", "mean", "p90", "> 1 px",
              "> 3 px");
  for (const auto& [name, e] : {std::pair{"towel", &towel}, std::pair{"band E'_t (next to the outline)", &band}})
    std::printf("  %-30s %10llu %8.3f %8.2f %8.2f %8.2f %8.3f %8.3f\n", name, static_cast<unsigned long long>(e->pixels()),
                e->pixels() + e->missing() ? static_cast<double>(e->missing()) / (e->pixels() + e->missing()) : 0.0,
                e->quantile_px(0.5), e->mean_px(), e->quantile_px(0.9), e->share_above(1), e->share_above(3));
}

nlohmann::json flow_json(const eval::FlowError& e) {
  return {{"pixels", e.pixels()},         {"missing", e.missing()},           {"median_px", e.quantile_px(0.5)},
          {"mean_px", e.mean_px()},       {"p90_px", e.quantile_px(0.9)},     {"above_1px", e.share_above(1)},
          {"above_3px", e.share_above(3)}};
}

nlohmann::json points_json(const std::vector<cv::Point2f>& points) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& p : points) j.push_back({p.x, p.y});
  return j;
}

/// --detections: per frame, what BC+RANSAC and RANSAC found and the ground truth, so that a
/// miss or a false positive can be looked up and drawn. (Harris is left out: which of its
/// peaks count depends on the setting and threshold the grid search picks.)
Status write_detections(const std::string& path, const std::vector<eval::SequenceEntry>& sequences,
                        const std::vector<std::map<uint64_t, FrameResult>>& results,
                        const std::vector<std::vector<eval::FrameTruth>>& truths) {
  nlohmann::json frames = nlohmann::json::array();
  for (size_t i = 0; i < sequences.size(); ++i) {
    size_t k = 0;
    for (const auto& [seq, r] : results[i]) {
      const eval::FrameTruth& t = truths[i][k++];
      nlohmann::json corners = nlohmann::json::array();
      for (const auto& c : t.corners)
        corners.push_back({{"left", {c.left.x, c.left.y}}, {"visible", c.visible}, {"held", c.held}});
      frames.push_back({{"sequence", sequences[i].dir},
                        {"grip", sequences[i].grip},
                        {"index", t.index},
                        {"match_px", kMatchPx * vision::paper_scale(r.size)},
                        {"bc_ransac", points_json(r.bc_ransac)},
                        {"ransac", points_json(r.ransac)},
                        {"truth", corners}});
    }
  }
  std::ofstream out(path);
  out << nlohmann::json{{"frames", frames}}.dump(1) << "\n";
  return out ? Status::ok() : Status::error("cannot write " + path);
}

}  // namespace

int evaluate(const EvalCommand& command) {
  std::vector<eval::SequenceEntry> sequences;
  if (Status s = eval::read_dataset_index((fs::path(command.dataset) / "dataset.yml").string(), sequences); !s.is_ok()) {
    log_note(s.message());
    return 2;
  }
  Diagnostics diags;
  GraphFile file = read_graph_file(command.graph, diags);
  Overrides overrides;
  overrides.sets = command.sets;
  if (diags.empty()) apply_overrides(file, overrides, diags);
  if (!diags.empty()) {
    std::cerr << diags.str();
    return 2;
  }
  // The detector's own corner settings, read by the stage's own declaration, for the RANSAC
  // baseline on the raw edge map.
  vision::RansacCorners::Settings corners;
  {
    auto graph = build_graph(file, StageRegistry::global(), diags);
    if (!graph) {
      std::cerr << diags.str();
      return 2;
    }
    for (const auto& s : graph->stages)
      if (s.type->contract.type == vision::RansacCorners::kType)
        corners = read_settings<vision::RansacCorners::Settings>(s.params);
  }
  std::vector<std::map<uint64_t, FrameResult>> results(sequences.size());
  std::vector<std::vector<eval::FrameTruth>> truths(sequences.size());
  std::mutex mutex;
  CountProgress progress("eval", sequences.size(), "sequences");
  for (size_t i = 0; i < sequences.size(); ++i) {
    const std::string dir = (fs::path(command.dataset) / sequences[i].dir).string();
    if (Status s = eval::read_truth((fs::path(dir) / "truth.yml").string(), truths[i]); !s.is_ok()) {
      log_note(s.message());
      return 1;
    }
    // The graph's flow is scored where the data set has the true flow, unless it is that flow.
    const bool score_flow = fs::is_directory(fs::path(dir) / "flow") && border_flow_type(file) != "flow.truth";
    GraphFile g;
    if (Status s = eval_graph(file, dir, score_flow, g); !s.is_ok()) {
      log_note(s.message());
      return 2;
    }
    StageRegistry registry = StageRegistry::global();
    auto* sink = &results[i];
    registry.add(Collect::contract(), [sink, &mutex, corners] { return std::make_unique<Collect>(sink, &mutex, corners); });
    auto graph = build_graph(g, registry, diags);
    if (!graph) {
      std::cerr << diags.str();
      return 2;
    }
    Scheduler scheduler(*graph, {});
    const RunResult run = scheduler.run();
    if (!run.status.is_ok()) {
      log_note(dir + ": " + run.status.message());
      return 1;
    }
    if (results[i].size() != truths[i].size()) {
      log_note(dir + ": " + std::to_string(results[i].size()) + " frames scored but truth.yml has " +
               std::to_string(truths[i].size()));
      return 1;
    }
    progress.step();
  }
  // The training split is every 1/train_fraction-th towel (both its trials).
  const auto in_training_split = [&](const eval::SequenceEntry& e) {
    return command.train_fraction > 0 &&
           e.towel % std::max(1, static_cast<int>(std::lround(1 / command.train_fraction))) == 0;
  };
  // Frames in sequence order.
  std::vector<Item> items;
  size_t test_first = 0, test_second = 0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const bool train = in_training_split(sequences[i]);
    const bool second = sequences[i].grip == "corner";
    size_t k = 0;
    for (const auto& [seq, r] : results[i]) {
      items.push_back({&r, &truths[i][k++], train, second});
      if (!train) ++test_first, test_second += second;
    }
  }
  // Border classification itself, point by point, where the data set has hem maps.
  eval::OutlineCounts outline;
  bool have_hems = false;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const fs::path hem_dir = fs::path(command.dataset) / sequences[i].dir / "hem";
    const bool train = in_training_split(sequences[i]);
    if (train || !fs::is_directory(hem_dir)) continue;
    size_t k = 0;
    for (const auto& [seq, r] : results[i]) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", truths[i][k++].index);
      const cv::Mat png = cv::imread((hem_dir / name).string(), cv::IMREAD_UNCHANGED);
      if (png.empty() || png.type() != CV_16U || png.size() != r.size) {
        log_note((hem_dir / name).string() + ": missing, or not a 16-bit image of the frame's size");
        return 1;
      }
      have_hems = true;
      const auto labels = eval::label_outline(r.edges, eval::hem_from_png(png));
      for (size_t e = 0; e < labels.size(); ++e) outline.add(labels[e], r.edge_score[e], r.edge_border[e] != 0);
    }
  }
  // The flow against the truth, where it was scored (test split, as the outline).
  eval::FlowError flow_towel, flow_band;
  for (size_t i = 0; i < sequences.size(); ++i)
    if (!in_training_split(sequences[i]))
      for (const auto& [seq, r] : results[i]) flow_towel.add(r.flow_towel), flow_band.add(r.flow_band);
  const bool have_flow = flow_towel.pixels() > 0;
  const auto first = evaluate_case(items, false);
  const auto second = evaluate_case(items, true);
  std::printf("%s on %s: %zu sequences, %zu images\n", command.graph.c_str(), command.dataset.c_str(),
              sequences.size(), items.size());
  print_table("First corner (any corner counts)", test_first, first);
  print_table("Second corner (bottommost excluded, towels held by a corner)", test_second, second);
  if (have_hems) print_outline(outline);
  if (have_flow) print_flow(flow_towel, flow_band);
  if (!command.detections.empty()) {
    if (Status s = write_detections(command.detections, sequences, results, truths); !s.is_ok()) {
      log_note(s.message());
      return 1;
    }
  }
  if (!command.json.empty()) {
    nlohmann::json j;
    j["graph"] = command.graph;
    j["dataset"] = command.dataset;
    j["sequences"] = sequences.size();
    j["images"] = items.size();
    j["match_px_at_3312x4416"] = kMatchPx;
    j["first_corner"] = to_json(test_first, first);
    j["second_corner"] = to_json(test_second, second);
    if (have_hems) j["outline"] = outline_json(outline);
    if (have_flow) j["flow_error"] = {{"towel", flow_json(flow_towel)}, {"band", flow_json(flow_band)}};
    std::ofstream out(command.json);
    out << j.dump(2) << "\n";
    if (!out) {
      log_note("cannot write " + command.json);
      return 1;
    }
  }
  return 0;
}

}  // namespace graspflow::cli
