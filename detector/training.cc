#include "detector/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>


#include "detector/inference.h"
#include "detector/tensor_math.h"

namespace graspflow::detector {

namespace fs = std::filesystem;
using rotated_box::Box;
using rotated_box::Measure;

const char* to_string(BoxLoss loss) {
  switch (loss) {
    case BoxLoss::mse: return "mse";
    case BoxLoss::gariou: return "gariou";
    case BoxLoss::griou: return "griou";
  }
  return "?";
}

bool parse_box_loss(const std::string& text, BoxLoss& loss) {
  for (BoxLoss l : {BoxLoss::mse, BoxLoss::gariou, BoxLoss::griou})
    if (text == to_string(l)) return loss = l, true;
  return false;
}

Result<std::vector<TrainingImage>> load_split(const std::string& dir, const std::string& split,
                                              const DetectorConfig& config, int limit) {
  Result<std::vector<mixed::PileSample>> samples = mixed::read_split(dir, split);
  if (!samples) return samples.status();
  std::vector<TrainingImage> out;
  for (const mixed::PileSample& s : *samples) {
    if (limit > 0 && static_cast<int>(out.size()) >= limit) break;
    cv::Mat bgr, depth_m;
    if (Status read = mixed::read_images(s, bgr, depth_m); !read.is_ok()) return read;
    TrainingImage image;
    image.input = make_input(bgr, depth_m, config)[0];
    const double scale = static_cast<double>(config.input_width) / bgr.cols;
    for (mixed::PileObject o : s.truth.objects) {
      o.box.x *= scale, o.box.y *= scale, o.box.w *= scale, o.box.h *= scale;
      image.truth.push_back(o);
    }
    out.push_back(std::move(image));
  }
  if (out.empty()) return Status::error(dir + "/" + split + ": no images");
  return out;
}

namespace {

Box anchor_box(const Box& truth, const DetectorConfig& c, size_t a) {
  return {truth.x, truth.y, c.prior_w, c.prior_h, c.anchor_deg[a] * CV_PI / 180};
}

double wrapped(double d) { return d - CV_PI * std::round(d / CV_PI); }

// The overlaps of predictions [N] with truths [M] as an [N, M] tensor, by `measure` (ArIoU or
// RIoU; the exact IoU is not differentiable here and is not a training measure), a nearly
// square truth measured both ways as rotated_box::overlap does.
torch::Tensor overlap_matrix(const rotated_box::TensorBoxes& p, const std::vector<Box>& truths, Measure measure) {
  const auto column = [&](auto field) {
    std::vector<float> v;
    for (const Box& b : truths) v.push_back(static_cast<float>(field(b)));
    return torch::tensor(v).view({1, -1});
  };
  const rotated_box::TensorBoxes g{column([](const Box& b) { return b.x; }), column([](const Box& b) { return b.y; }),
                                   column([](const Box& b) { return b.w; }), column([](const Box& b) { return b.h; }),
                                   column([](const Box& b) { return b.theta; })};
  const torch::Tensor square = column([](const Box& b) { return rotated_box::nearly_square(b) ? 1.0 : 0.0; }) > 0.5;
  const auto measured = [&](const rotated_box::TensorBoxes& q) {
    const auto o = rotated_box::overlaps<torch::Tensor>(q, g);
    return measure == Measure::ariou ? o.ariou : o.riou;
  };
  const rotated_box::TensorBoxes turned{p.x, p.y, p.h, p.w, p.theta + CV_PI / 2};
  const torch::Tensor plain = measured(p);
  return torch::where(square, torch::maximum(plain, measured(turned)), plain);
}

}  // namespace

int responsible_anchor(const Box& truth, const DetectorConfig& config, Measure measure) {
  int best = 0;
  double best_overlap = -1;
  for (size_t a = 0; a < config.anchor_deg.size(); ++a) {
    const double o = rotated_box::overlap(measure, anchor_box(truth, config, a), truth);
    if (o > best_overlap) best_overlap = o, best = static_cast<int>(a);
  }
  return best;
}

LossTerms batch_loss(const torch::Tensor& raw, const std::vector<const std::vector<mixed::PileObject>*>& truths,
                     const DetectorConfig& c, BoxLoss loss, Measure measure) {
  const int64_t batch = raw.size(0), gh = raw.size(1), gw = raw.size(2), anchors = raw.size(3);
  const DecodedBoxes d = decode(raw, c);
  torch::Tensor objectness_target = torch::zeros({batch, gh, gw, anchors});
  torch::Tensor objectness_weight = torch::ones({batch, gh, gw, anchors});
  struct Positive {
    int64_t b, j, i, a;
    Box truth;  // as the anchor sees it: a nearly square truth turned to the anchor's side
    int kind;
  };
  std::vector<Positive> positives;
  for (int64_t b = 0; b < batch; ++b) {
    const std::vector<mixed::PileObject>& objects = *truths[static_cast<size_t>(b)];
    // The background near any truth, asked for or not, is not punished (YOLOv3's ignore rule).
    if (!objects.empty()) {
      torch::NoGradGuard no_grad;
      std::vector<Box> boxes;
      for (const auto& o : objects) boxes.push_back(o.box);
      const rotated_box::TensorBoxes p{d.x[b].reshape({-1, 1}), d.y[b].reshape({-1, 1}), d.w[b].reshape({-1, 1}),
                                       d.h[b].reshape({-1, 1}), d.theta[b].reshape({-1, 1})};
      const torch::Tensor best = std::get<0>(overlap_matrix(p, boxes, measure).max(1)).view({gh, gw, anchors});
      objectness_weight[b].masked_fill_(best > 0.5, 0.0);
    }
    // Larger objects first: when two share a cell and an anchor, the larger keeps it.
    std::vector<size_t> order(objects.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t l, size_t r) { return objects[l].box.w * objects[l].box.h > objects[r].box.w * objects[r].box.h; });
    for (size_t k : order) {
      const mixed::PileObject& o = objects[k];
      if (!o.detectable(mixed::kMaxHidden)) continue;
      const int64_t i = std::clamp<int64_t>(static_cast<int64_t>(o.box.x / c.stride), 0, gw - 1);
      const int64_t j = std::clamp<int64_t>(static_cast<int64_t>(o.box.y / c.stride), 0, gh - 1);
      const int a = responsible_anchor(o.box, c, measure);
      if (objectness_target[b][j][i][a].item<float>() > 0) continue;
      Box truth = o.box;
      if (rotated_box::nearly_square(truth)) {
        const double anchor = c.anchor_deg[static_cast<size_t>(a)] * CV_PI / 180;
        const Box turned = rotated_box::quarter_turned(truth);
        if (std::abs(wrapped(turned.theta - anchor)) < std::abs(wrapped(truth.theta - anchor))) truth = turned;
      }
      objectness_target[b][j][i][a] = 1.0;
      objectness_weight[b][j][i][a] = 1.0;
      positives.push_back({b, j, i, a, truth, static_cast<int>(o.kind)});
    }
  }
  LossTerms terms;
  terms.positives = static_cast<int>(positives.size());
  terms.objectness = torch::binary_cross_entropy_with_logits(raw.select(-1, 5), objectness_target, objectness_weight,
                                                             {}, at::Reduction::Sum);
  if (positives.empty()) {
    terms.box = torch::zeros({});
    terms.kinds = torch::zeros({});
  } else {
    std::vector<int64_t> flat;
    std::vector<float> tx, ty, tw, th, tt, gx, gy, gwv, ghv, gtheta;
    std::vector<int64_t> kinds;
    for (const Positive& p : positives) {
      flat.push_back(((p.b * gh + p.j) * gw + p.i) * anchors + p.a);
      const double anchor = c.anchor_deg[static_cast<size_t>(p.a)] * CV_PI / 180;
      tx.push_back(static_cast<float>(p.truth.x / c.stride - p.i));
      ty.push_back(static_cast<float>(p.truth.y / c.stride - p.j));
      tw.push_back(static_cast<float>(std::log(p.truth.w / c.prior_w)));
      th.push_back(static_cast<float>(std::log(p.truth.h / c.prior_h)));
      tt.push_back(static_cast<float>(std::clamp(wrapped(p.truth.theta - anchor) / (20 * CV_PI / 180) + 0.5, 0.02, 0.98)));
      gx.push_back(static_cast<float>(p.truth.x)), gy.push_back(static_cast<float>(p.truth.y));
      gwv.push_back(static_cast<float>(p.truth.w)), ghv.push_back(static_cast<float>(p.truth.h));
      // The truth's angle beside the anchor's, so that a box at 178 degrees is 8 from the anchor at 170.
      gtheta.push_back(static_cast<float>(anchor + wrapped(p.truth.theta - anchor)));
      kinds.push_back(p.kind);
    }
    const torch::Tensor index = torch::tensor(flat);
    const torch::Tensor rp = raw.reshape({-1, raw.size(4)}).index_select(0, index);
    const auto pick = [&](const torch::Tensor& t) { return t.reshape({-1}).index_select(0, index); };
    if (loss == BoxLoss::mse) {
      terms.box = (torch::sigmoid(rp.select(1, 0)) - torch::tensor(tx)).pow(2).sum() +
                  (torch::sigmoid(rp.select(1, 1)) - torch::tensor(ty)).pow(2).sum() +
                  (rp.select(1, 2) - torch::tensor(tw)).pow(2).sum() + (rp.select(1, 3) - torch::tensor(th)).pow(2).sum();
      if (c.angle_offset) terms.box = terms.box + (torch::sigmoid(rp.select(1, 4)) - torch::tensor(tt)).pow(2).sum();
    } else {
      const rotated_box::TensorBoxes p{pick(d.x), pick(d.y), pick(d.w), pick(d.h), pick(d.theta)};
      const rotated_box::TensorBoxes g{torch::tensor(gx), torch::tensor(gy), torch::tensor(gwv), torch::tensor(ghv),
                                       torch::tensor(gtheta)};
      terms.box = (loss == BoxLoss::griou ? rotated_box::loss_griou<torch::Tensor>(p, g)
                                          : rotated_box::loss_gariou<torch::Tensor>(p, g))
                      .sum();
    }
    const torch::Tensor one_hot = torch::one_hot(torch::tensor(kinds), c.kinds).to(torch::kFloat);
    terms.kinds = torch::binary_cross_entropy_with_logits(rp.narrow(1, 6, c.kinds), one_hot, {}, {}, at::Reduction::Sum);
  }
  const double n = static_cast<double>(batch);
  terms.box = terms.box / n;
  terms.objectness = terms.objectness / n;
  terms.kinds = terms.kinds / n;
  terms.total = 5 * terms.box + terms.objectness + terms.kinds;
  return terms;
}

namespace {

// A flip of one training image and its truth: 1 left-right, 2 upside down, 3 both (a half turn).
void flip(torch::Tensor& input, std::vector<mixed::PileObject>& truth, int how, const DetectorConfig& c) {
  if (how == 0) return;
  std::vector<int64_t> dims;
  if (how & 1) dims.push_back(2);
  if (how & 2) dims.push_back(1);
  input = input.flip(dims);
  for (mixed::PileObject& o : truth) {
    if (how & 1) o.box.x = c.input_width - 1 - o.box.x;
    if (how & 2) o.box.y = c.input_height - 1 - o.box.y;
    if (how == 1 || how == 2) o.box.theta = rotated_box::angle_mod_pi(CV_PI - o.box.theta);
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct HistoryRow {
  int epoch;
  double loss, box, objectness, kinds, val_ap, learning_rate, seconds;
};

std::string history_path(const std::string& out) { return out + ".history.tsv"; }
std::string optimizer_path(const std::string& out) { return out + ".optimizer"; }

Result<std::vector<HistoryRow>> read_history(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot read it (nothing to resume)");
  std::vector<HistoryRow> rows;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    HistoryRow r{};
    if (!(fields >> r.epoch >> r.loss >> r.box >> r.objectness >> r.kinds >> r.val_ap >> r.learning_rate >> r.seconds))
      return Status::error(path + ":" + std::to_string(number) + ": not a history row (8 numbers)");
    rows.push_back(r);
  }
  return rows;
}

void plot_history(const std::string& history, const std::string& png) {
  const std::string script = "set terminal pngcairo size 800,480 noenhanced; set output '" + png +
                             "'; set xlabel 'epoch'; set ylabel 'loss per image'; set y2label 'validation AP (%)'; "
                             "set y2tics; set ytics nomirror; set grid; set key top center; "
                             "plot '" + history + "' using 1:2 with linespoints title 'loss', '' using 1:3 with lines "
                             "title 'box term', '' using 1:4 with lines title 'objectness', '' using 1:6 axes x1y2 "
                             "with linespoints title 'validation AP'";
  const std::string call = "gnuplot -e \"" + script + "\" 2>/dev/null";
  if (std::system(call.c_str()) == 0) std::printf("loss curve: %s\n", png.c_str());
}

}  // namespace

Result<TrainSummary> train(const TrainOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  at::set_num_threads(o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  DetectorConfig config;
  config.angle_offset = o.angle_offset;
  Result<std::vector<TrainingImage>> train_images = load_split(o.data, "train", config, o.limit);
  if (!train_images) return train_images.status();
  std::vector<TrainingImage> val_images;
  if (fs::is_directory(fs::path(o.data) / "val" / "color") && !fs::is_empty(fs::path(o.data) / "val" / "color")) {
    Result<std::vector<TrainingImage>> v = load_split(o.data, "val", config);
    if (!v) return v.status();
    val_images = std::move(*v);
  }
  // The prior: the training set's median sides.
  std::vector<double> ws, hs;
  for (const TrainingImage& image : *train_images)
    for (const mixed::PileObject& t : image.truth)
      if (t.detectable(mixed::kMaxHidden)) ws.push_back(t.box.w), hs.push_back(t.box.h);
  if (ws.empty()) return Status::error(o.data + "/train: no object to detect in any image");
  config.prior_w = median(ws);
  config.prior_h = median(hs);
  const Measure measure = o.loss == BoxLoss::gariou ? Measure::ariou : o.loss == BoxLoss::griou ? Measure::riou : o.measure;
  config.loss = to_string(o.loss);
  config.measure = rotated_box::measure_name(measure);

  torch::manual_seed(o.seed);
  RotatedYolo net{nullptr};
  std::vector<HistoryRow> history;
  if (o.resume) {
    Result<std::vector<HistoryRow>> h = read_history(history_path(o.out));
    if (!h) return h.status();
    history = std::move(*h);
    Result<RotatedYolo> saved = load_model(o.out);
    if (!saved) return saved.status();
    net = *saved;
    config = net->config;
  } else {
    net = RotatedYolo(config);
    std::ofstream(history_path(o.out)) << "# epoch\tloss\tbox\tobjectness\tkinds\tval_ap\tlearning_rate\tseconds\n";
  }
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(o.learning_rate).weight_decay(1e-4));
  if (o.resume) {
    try {
      torch::load(optimizer, optimizer_path(o.out));
    } catch (const c10::Error& e) {
      return Status::error(optimizer_path(o.out) + ": cannot read the optimiser's state: " + e.what_without_backtrace());
    }
  }
  const int first_epoch = history.empty() ? 0 : history.back().epoch + 1;
  const int images = static_cast<int>(train_images->size());
  const int batches = (images + o.batch - 1) / o.batch;
  const int last_epoch = o.stop_after > 0 ? std::min(o.epochs, first_epoch + o.stop_after) : o.epochs;
  if (o.on_start) o.on_start(static_cast<uint64_t>(batches) * static_cast<uint64_t>(std::max(0, last_epoch - first_epoch)));
  TrainSummary summary;
  for (const HistoryRow& r : history) summary.epoch_loss.push_back(r.loss);
  for (int epoch = first_epoch; epoch < last_epoch; ++epoch) {
    const auto epoch_start = std::chrono::steady_clock::now();
    // A cosine decay from the learning rate to a twentieth of it; the first epoch warms up.
    const double lr = o.learning_rate * (epoch == 0 ? 0.3 : 0.05 + 0.95 * 0.5 * (1 + std::cos(CV_PI * epoch / o.epochs)));
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    std::mt19937_64 rng(o.seed * 7919 + static_cast<uint64_t>(epoch));
    std::vector<int> order(static_cast<size_t>(images));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    net->train();
    double sum = 0, box = 0, objectness = 0, kinds = 0;
    for (int b = 0; b < batches; ++b) {
      std::vector<torch::Tensor> inputs;
      std::vector<std::vector<mixed::PileObject>> truths;
      for (int k = b * o.batch; k < std::min(images, (b + 1) * o.batch); ++k) {
        const TrainingImage& image = (*train_images)[static_cast<size_t>(order[static_cast<size_t>(k)])];
        torch::Tensor input = image.input;
        std::vector<mixed::PileObject> truth = image.truth;
        flip(input, truth, std::uniform_int_distribution<int>(0, 3)(rng), config);
        inputs.push_back(input);
        truths.push_back(std::move(truth));
      }
      std::vector<const std::vector<mixed::PileObject>*> refs;
      for (const auto& t : truths) refs.push_back(&t);
      const torch::Tensor raw = net->forward(torch::stack(inputs));
      LossTerms terms = batch_loss(raw, refs, config, o.loss, measure);
      optimizer.zero_grad();
      terms.total.backward();
      optimizer.step();
      sum += terms.total.item<double>();
      box += terms.box.item<double>();
      objectness += terms.objectness.item<double>();
      kinds += terms.kinds.item<double>();
      if (o.on_batch) o.on_batch();
    }
    double val_ap = -1;
    if (!val_images.empty()) {
      torch::NoGradGuard no_grad;
      net->eval();
      std::vector<mixed::ScoredImage> scored;
      DetectOptions low;
      low.score_threshold = 0.05;  // AP integrates the whole precision-recall curve
      for (const TrainingImage& image : val_images) {
        const torch::Tensor raw = net->forward(image.input.unsqueeze(0));
        scored.push_back({detections_from(raw[0], config, 1.0, low), image.truth});
      }
      val_ap = mixed::evaluate(scored, measure).ap;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    const HistoryRow row{epoch, sum / batches, box / batches, objectness / batches, kinds / batches, val_ap, lr, seconds};
    history.push_back(row);
    summary.epoch_loss.push_back(row.loss);
    summary.last_val_ap = val_ap;
    if (Status s = save_model(o.out, net); !s.is_ok()) return s;
    try {
      torch::save(optimizer, optimizer_path(o.out));
    } catch (const c10::Error& e) {
      return Status::error(optimizer_path(o.out) + ": cannot write it: " + e.what_without_backtrace());
    }
    std::ofstream h(history_path(o.out), std::ios::app);
    h << row.epoch << '\t' << row.loss << '\t' << row.box << '\t' << row.objectness << '\t' << row.kinds << '\t'
      << row.val_ap << '\t' << row.learning_rate << '\t' << row.seconds << '\n';
    if (!h) return Status::error(history_path(o.out) + ": cannot write it");
    ++summary.epochs_run;
  }
  if (o.plot) plot_history(history_path(o.out), o.out + ".loss.png");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace graspflow::detector
