#include "tactile/classifier.h"

#include <cmath>

namespace graspflow::tactile {

Vote vote(const std::vector<PairDecision>& decisions, int classes) {
  Vote v;
  v.votes.assign(classes, 0);
  v.margins.assign(classes, 0.0);
  for (const PairDecision& d : decisions) {
    if (d.winner < 0 || d.winner >= classes) continue;
    ++v.votes[d.winner];
    v.margins[d.winner] += std::abs(d.margin);
  }
  int most = -1, at_most = 0;
  for (int c = 0; c < classes; ++c) {
    if (v.votes[c] > most) {
      most = v.votes[c];
      at_most = 1;
      v.winner = c;
    } else if (v.votes[c] == most) {
      ++at_most;
      if (v.margins[c] > v.margins[v.winner]) v.winner = c;  // equal margins keep the lower index
    }
  }
  v.tie = at_most > 1;
  return v;
}

cv::Mat FabricClassifier::standardise(const std::vector<float>& all) const {
  cv::Mat row(1, static_cast<int>(selected_.size()), CV_32F);
  for (size_t i = 0; i < selected_.size(); ++i)
    row.at<float>(static_cast<int>(i)) = (all[selected_[i]] - mean_[i]) / scale_[i];
  return row;
}

Result<FabricClassifier> FabricClassifier::train(const std::vector<std::vector<float>>& rows,
                                                 const std::vector<int>& labels,
                                                 const std::vector<std::string>& class_names,
                                                 const std::vector<int>& selected, SvmParams params) {
  FabricClassifier m;
  m.class_names_ = class_names;
  m.selected_ = selected;
  m.params_ = params;
  const int k = static_cast<int>(selected.size());
  if (k == 0) return Status::error("no features selected");
  if (class_names.size() < 2) return Status::error("one-versus-one needs at least two classes");
  m.mean_.assign(k, 0.f);
  m.scale_.assign(k, 1.f);
  for (int i = 0; i < k; ++i) {
    double s = 0, sq = 0;
    for (const auto& r : rows) s += r[selected[i]], sq += double(r[selected[i]]) * r[selected[i]];
    const double mu = s / rows.size(), var = std::max(0.0, sq / rows.size() - mu * mu);
    m.mean_[i] = static_cast<float>(mu);
    m.scale_[i] = var > 1e-12 ? static_cast<float>(std::sqrt(var)) : 1.f;
  }
  std::vector<cv::Mat> standard(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) standard[i] = m.standardise(rows[i]);
  const int classes = static_cast<int>(class_names.size());
  for (int a = 0; a < classes; ++a)
    for (int b = a + 1; b < classes; ++b) {
      cv::Mat samples, responses;
      for (size_t i = 0; i < rows.size(); ++i)
        if (labels[i] == a || labels[i] == b) {
          samples.push_back(standard[i]);
          responses.push_back(labels[i] == a ? 0 : 1);
        }
      const int na = cv::countNonZero(responses == 0), nb = samples.rows - na;
      if (na == 0 || nb == 0)
        return Status::error("class '" + class_names[na == 0 ? a : b] + "' has no training recording");
      auto svm = cv::ml::SVM::create();
      svm->setType(cv::ml::SVM::C_SVC);
      svm->setKernel(cv::ml::SVM::RBF);
      svm->setC(params.c);
      svm->setGamma(params.gamma_scale / k);
      svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 10000, 1e-6));
      if (!svm->train(samples, cv::ml::ROW_SAMPLE, responses))
        return Status::error("the SVM of '" + class_names[a] + "' against '" + class_names[b] + "' did not train");
      m.pairs_.push_back({a, b, svm});
    }
  return m;
}

Vote FabricClassifier::classify(const std::vector<float>& all) const {
  const cv::Mat row = standardise(all);
  std::vector<PairDecision> decisions;
  decisions.reserve(pairs_.size());
  for (const Pair& p : pairs_) {
    const float label = p.svm->predict(row);
    const float raw = p.svm->predict(row, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    decisions.push_back({p.a, p.b, label < 0.5f ? p.a : p.b, std::abs(raw)});
  }
  return vote(decisions, classes());
}

void FabricClassifier::write(cv::FileStorage& fs) const {
  fs << "classes" << class_names_;
  fs << "selected" << selected_;
  fs << "mean" << mean_;
  fs << "scale" << scale_;
  fs << "svm_c" << params_.c;
  fs << "svm_gamma_scale" << params_.gamma_scale;
  fs << "pairs" << "[";
  for (const Pair& p : pairs_) {
    fs << "{" << "a" << p.a << "b" << p.b << "svm" << "{";
    p.svm->write(fs);
    fs << "}" << "}";
  }
  fs << "]";
}

Result<FabricClassifier> FabricClassifier::read(const cv::FileNode& node, size_t feature_count,
                                                const std::string& where) {
  FabricClassifier m;
  node["classes"] >> m.class_names_;
  node["selected"] >> m.selected_;
  node["mean"] >> m.mean_;
  node["scale"] >> m.scale_;
  node["svm_c"] >> m.params_.c;
  node["svm_gamma_scale"] >> m.params_.gamma_scale;
  const int classes = static_cast<int>(m.class_names_.size());
  if (classes < 2) return Status::error(where + ": fewer than two classes");
  if (m.selected_.empty() || m.mean_.size() != m.selected_.size() || m.scale_.size() != m.selected_.size())
    return Status::error(where + ": 'selected', 'mean' and 'scale' must be as long as each other, and not empty");
  for (int s : m.selected_)
    if (s < 0 || static_cast<size_t>(s) >= feature_count)
      return Status::error(where + ": selected feature " + std::to_string(s) + " does not exist (" +
                           std::to_string(feature_count) + " features)");
  for (float s : m.scale_)
    if (!(s > 0) || !std::isfinite(s)) return Status::error(where + ": a scale that is not positive");
  const cv::FileNode pairs = node["pairs"];
  if (!pairs.isSeq() || static_cast<int>(pairs.size()) != classes * (classes - 1) / 2)
    return Status::error(where + ": expected " + std::to_string(classes * (classes - 1) / 2) + " pairs for " +
                         std::to_string(classes) + " classes");
  std::vector<std::vector<bool>> seen(classes, std::vector<bool>(classes, false));
  for (const cv::FileNode& p : pairs) {
    Pair pair;
    p["a"] >> pair.a;
    p["b"] >> pair.b;
    if (pair.a < 0 || pair.b <= pair.a || pair.b >= classes || seen[pair.a][pair.b])
      return Status::error(where + ": a pair (" + std::to_string(pair.a) + ", " + std::to_string(pair.b) +
                           ") that is out of range or repeated");
    seen[pair.a][pair.b] = true;
    pair.svm = cv::ml::SVM::create();
    pair.svm->read(p["svm"]);
    if (!pair.svm->isTrained() || pair.svm->getVarCount() != static_cast<int>(m.selected_.size()))
      return Status::error(where + ": the SVM of pair (" + std::to_string(pair.a) + ", " + std::to_string(pair.b) +
                           ") is missing or not for " + std::to_string(m.selected_.size()) + " features");
    m.pairs_.push_back(pair);
  }
  return m;
}

}  // namespace graspflow::tactile
