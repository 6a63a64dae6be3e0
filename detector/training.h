// Training the rotated-box detector on a mixed-pile data set (graspflow detector train), with the
// losses Table 1 of source 004 compares:
//   mse     YOLOv3's squared errors on (sigma(t_x), sigma(t_y), t_w, t_h[, sigma(t_theta)]),
//           the anchors chosen and the background's predictions ignored by `measure` (ArIoU or
//           RIoU: Table 1's first two rows);
//   gariou  L_GArIoU = 1 - GArIoU of the decoded box and its truth, ArIoU choosing (row 3);
//   griou   L_GRIoU = 1 - GRIoU, RIoU choosing (row 4, source 004's).
// The objectness and the kinds are binary cross-entropies, as in YOLOv3, whatever the box loss.
//
// A truth is the responsibility of the cell holding its centre and of the anchor whose box (the
// prior's sides at the anchor's angle, on the truth's centre) overlaps it most by `measure`; a
// prediction of the background that overlaps any truth by more than 0.5 is not punished for its
// objectness (YOLOv3's ignore rule). Objects more hidden than kMaxHidden are never positives and
// silence the background round them the same way.
//
// Seeded (the weights' initialisation, the order of the images, the flips) and resumable: each
// epoch ends by writing the model, the optimiser's state (MODEL.optimizer) and the history
// (MODEL.history.tsv: epoch, the loss and its terms, the validation AP, the learning rate, the
// seconds); --resume goes on from the last epoch written.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "detector/network.h"
#include "mixed/pile.h"
#include "rotated_box/overlap.h"

namespace graspflow::detector {

enum class BoxLoss { mse, gariou, griou };
const char* to_string(BoxLoss loss);
bool parse_box_loss(const std::string& text, BoxLoss& loss);

/// One image as the network sees it: the input, and the truth in px of the input.
struct TrainingImage {
  torch::Tensor input;  ///< [4, H, W]
  std::vector<mixed::PileObject> truth;
};

/// A split of the data set at the network's input size.
Result<std::vector<TrainingImage>> load_split(const std::string& dir, const std::string& split,
                                              const DetectorConfig& config, int limit = 0);

/// The loss of a batch and its terms, each summed over the batch and divided by its size.
struct LossTerms {
  torch::Tensor total, box, objectness, kinds;
  int positives = 0;
};
LossTerms batch_loss(const torch::Tensor& raw, const std::vector<const std::vector<mixed::PileObject>*>& truths,
                     const DetectorConfig& config, BoxLoss loss, rotated_box::Measure measure);

/// Which anchor of `config` takes a truth (px of the input): the best overlap by `measure`.
int responsible_anchor(const rotated_box::Box& truth, const DetectorConfig& config, rotated_box::Measure measure);

struct TrainOptions {
  std::string data;
  std::string out;
  BoxLoss loss = BoxLoss::griou;
  rotated_box::Measure measure = rotated_box::Measure::riou;  ///< only mse chooses; the G losses fix it
  int epochs = 30;
  int stop_after = 0;   ///< run at most this many epochs in this call (then --resume); 0: to the end
  int batch = 8;
  double learning_rate = 1e-3;
  uint64_t seed = 1;
  bool resume = false;
  int limit = 0;        ///< at most this many training images; 0 for all
  int threads = 0;      ///< libtorch's intra-op threads for training; 0: one per core
  bool angle_offset = true;
  bool plot = true;     ///< draw MODEL.loss.png from the history with gnuplot at the end
  /// Told the batches to come once, then each batch done: a progress bar's.
  std::function<void(uint64_t)> on_start;
  std::function<void()> on_batch;
};

struct TrainSummary {
  int epochs_run = 0;
  std::vector<double> epoch_loss;  ///< the mean batch loss of every epoch so far
  double last_val_ap = -1;         ///< by the training's measure, percent; -1 without a val split
  double seconds = 0;
};

Result<TrainSummary> train(const TrainOptions& options);

}  // namespace graspflow::detector
