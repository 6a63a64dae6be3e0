// Training and evaluating a fabric classifier on recordings (graspflow tactile train / eval,
// docs/tactile.md).
//
// The split is by recording and per material: each material's recordings are shuffled with the
// seed and the first `train_fraction` of them (source 003: 60 %) train, the rest test. The
// number of features k and the SVM's C and gamma are chosen on the training recordings alone,
// by cross-validation over folds of whole recordings, in which the p-value ranking is redone on
// each fold's training part (so that the held-out fold never influences which features are
// kept). The model file is an OpenCV FileStorage YAML file: the data generation settings, the
// features' names, the classifier and which recordings trained it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tactile/biotac_csv.h"
#include "tactile/classifier.h"
#include "tactile/contact.h"
#include "tactile/ranking.h"

namespace graspflow::tactile {

/// One recording, ready to classify.
struct Sample {
  RecordingFile file;
  bool contact = false;       ///< false: no steady slide in it (`why` says what)
  std::string why;
  std::vector<float> features;
};

/// Reads every file and computes its features (on `threads` threads). A file that cannot be
/// read is an error naming it; a recording without contact is kept, marked.
Result<std::vector<Sample>> load_samples(const std::vector<RecordingFile>& files, const ContactSettings& contact,
                                         int threads);

struct Split {
  std::vector<size_t> train, test;  ///< indices into the files
};
/// Per material, `train_fraction` of its recordings (rounded, at least one each way when it has
/// two or more) to train, seeded; `per_material` > 0 keeps only that many of the training share.
Split split_by_recording(const std::vector<RecordingFile>& files, double train_fraction, uint64_t seed,
                         int per_material);

struct TrainingOptions {
  ContactSettings contact;
  double train_fraction = 0.6;
  uint64_t seed = 1;
  int per_material = 0;
  int folds = 5;
  std::vector<int> ks = {16, 24, 32, 48, 64, 96, 128, 0};  ///< 0: all features
  std::vector<double> max_correlations = {0.9, 0.98, 1.0};  ///< 1: no redundancy filter
  std::vector<double> cs = {3, 10, 30, 100};
  std::vector<double> gamma_scales = {0.125, 0.25, 0.5, 1, 2};
  int threads = 2;
};

struct Model {
  ContactSettings contact;
  std::vector<int> class_ids;  ///< the data set's material number of each class
  FabricClassifier classifier;
  std::vector<RecordingFile> trained_on;
  std::vector<RecordingFile> training_share;  ///< all the split set aside for training (eval skips them)
  std::vector<FeatureRank> ranking;  ///< on all training recordings, most telling first
  double cv_accuracy = 0;            ///< of the chosen (k, C, gamma)
  uint64_t seed = 0;
  double train_fraction = 0;

  Status save(const std::string& path) const;
  static Result<Model> load(const std::string& path);
  /// The class of a window: its vote, or an error when it holds no steady slide.
  Result<Vote> classify(const TactileWindow& w) const;
};

/// Trains on the `split.train` samples; `log` gets one line per stage of the search.
Result<Model> train_model(const std::vector<Sample>& samples, const Split& split, const TrainingOptions& options,
                          const std::function<void(const std::string&)>& log);

struct Evaluation {
  std::vector<std::string> class_names;
  std::vector<int> class_ids;
  std::vector<std::vector<int>> confusion;  ///< [true class][predicted class]
  int recordings = 0;                       ///< evaluated
  int correct = 0;
  int no_contact = 0;                       ///< recordings without a steady slide: counted as wrong
  int unknown_class = 0;                    ///< recordings of a material the model does not know: skipped
  int ties = 0;
  std::vector<std::string> mistakes;        ///< "FILE: TRUE as PREDICTED"
  double accuracy() const { return recordings ? double(correct) / recordings : 0.0; }
  double accuracy_of(const std::vector<int>& ids) const;  ///< over the classes with these data-set ids
};

/// Classifies `samples[i]` for i in `which` with `model`.
Evaluation evaluate(const Model& model, const std::vector<Sample>& samples, const std::vector<size_t>& which);

}  // namespace graspflow::tactile
