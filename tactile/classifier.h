// One-versus-one classification with voting (source 003 section 2.2.2, Fig. 5 and 6).
//
// One binary classifier for every pair of classes; each votes for one of its two classes and
// the most-voted class wins. Source 003 does not say how ties are broken: here, among the
// classes with the most votes, the one whose pairwise wins were the most confident (the largest
// sum of |decision value| over the pairs it won) wins, and if that ties too, the lower class
// index. The binary classifier is OpenCV's SVM (cv::ml::SVM, libsvm's C-SVC with an RBF
// kernel): it is already a dependency, it trains in well under a millisecond on a pair's few
// dozen recordings, and it writes itself into the same FileStorage file as the rest of the
// model. OpenCV's own multi-class SVM is one-versus-one as well, but hides the votes and
// breaks ties its own way; training the pairs here exposes both.
//
// Features are standardised with the training set's mean and standard deviation, and only the
// `selected` columns (the best k by p-value) are used.
#pragma once

#include <string>
#include <vector>

#include <opencv2/ml.hpp>

#include "engine/diagnostics.h"

namespace graspflow::tactile {

/// What one pair's classifier said.
struct PairDecision {
  int a = 0, b = 0;    ///< the pair's classes, a < b
  int winner = 0;      ///< a or b
  double margin = 0;   ///< |decision value|: how sure
};

struct Vote {
  std::vector<int> votes;       ///< per class
  std::vector<double> margins;  ///< per class: summed margins of the pairs it won
  int winner = -1;
  bool tie = false;             ///< more than one class had the most votes
};

/// Counts the decisions of every pair and picks the winner (ties as above).
Vote vote(const std::vector<PairDecision>& decisions, int classes);

struct SvmParams {
  double c = 10;
  double gamma_scale = 1;  ///< the RBF's gamma is gamma_scale / (number of selected features)
};

class FabricClassifier {
 public:
  /// Trains every pair on `rows` (samples x all features) of classes `labels` (0..names-1).
  static Result<FabricClassifier> train(const std::vector<std::vector<float>>& rows, const std::vector<int>& labels,
                                        const std::vector<std::string>& class_names, const std::vector<int>& selected,
                                        SvmParams params);

  /// The vote on one feature vector (all features, as features() returns them).
  Vote classify(const std::vector<float>& all_features) const;

  int classes() const { return static_cast<int>(class_names_.size()); }
  const std::vector<std::string>& class_names() const { return class_names_; }
  const std::vector<int>& selected() const { return selected_; }
  SvmParams params() const { return params_; }

  /// Into / from an open FileStorage (the model file writes more around it).
  void write(cv::FileStorage& fs) const;
  static Result<FabricClassifier> read(const cv::FileNode& node, size_t feature_count, const std::string& where);

 private:
  std::vector<std::string> class_names_;
  std::vector<int> selected_;
  std::vector<float> mean_, scale_;  // per selected feature
  SvmParams params_;
  struct Pair {
    int a = 0, b = 0;
    cv::Ptr<cv::ml::SVM> svm;
  };
  std::vector<Pair> pairs_;
  cv::Mat standardise(const std::vector<float>& all_features) const;
};

}  // namespace graspflow::tactile
