#include "tactile/training.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "tactile/features.h"

namespace graspflow::tactile {

namespace {

constexpr const char* kFormat = "graspflow tactile model 1";

Sample sample_of(const RecordingFile& file, const TactileWindow& w, const ContactSettings& contact) {
  Sample s;
  s.file = file;
  ContactSpan span;
  const TactileWindow slide = steady_slide(w, contact, span);
  if (!span.found) {
    s.why = span.why;
    return s;
  }
  s.contact = true;
  s.features = features(slide);
  return s;
}

}  // namespace

Result<std::vector<Sample>> load_samples(const std::vector<RecordingFile>& files, const ContactSettings& contact,
                                         int threads) {
  std::vector<Sample> out(files.size());
  std::vector<std::string> errors(files.size());
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i; (i = next++) < files.size();) {
      Result<TactileWindow> w = read_biotac_csv(files[i].path);
      if (!w) {
        errors[i] = w.message();
        continue;
      }
      out[i] = sample_of(files[i], *w, contact);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (!e.empty()) return Status::error(e);
  return out;
}

Split split_by_recording(const std::vector<RecordingFile>& files, double train_fraction, uint64_t seed,
                         int per_material) {
  std::map<int, std::vector<size_t>> by_material;
  for (size_t i = 0; i < files.size(); ++i) by_material[files[i].material].push_back(i);
  Split split;
  for (auto& [material, indices] : by_material) {
    // Each material its own stream, so that adding a material does not reshuffle the others.
    std::mt19937_64 rng(seed * 1000003u + static_cast<uint64_t>(material));
    std::shuffle(indices.begin(), indices.end(), rng);
    const size_t n = indices.size();
    size_t train = static_cast<size_t>(std::lround(train_fraction * n));
    if (n >= 2) train = std::clamp<size_t>(train, 1, n - 1);
    const size_t kept = per_material > 0 ? std::min<size_t>(train, per_material) : train;
    split.train.insert(split.train.end(), indices.begin(), indices.begin() + kept);
    split.test.insert(split.test.end(), indices.begin() + train, indices.end());
  }
  std::sort(split.train.begin(), split.train.end());
  std::sort(split.test.begin(), split.test.end());
  return split;
}

namespace {

// The k best features by p-value, skipping one that repeats a feature already kept (|Pearson
// correlation| over the training rows above `max_correlation`): source 003's filters "rank and
// eliminate redundant features". k <= 0: every feature that survives.
std::vector<int> best_features(const std::vector<FeatureRank>& ranking, const std::vector<std::vector<float>>& rows,
                               int k, double max_correlation) {
  std::vector<int> out;
  std::vector<std::vector<float>> kept;
  const size_t want = k <= 0 ? ranking.size() : static_cast<size_t>(k);
  std::vector<float> column(rows.size());
  for (const FeatureRank& r : ranking) {
    if (out.size() >= want) break;
    for (size_t i = 0; i < rows.size(); ++i) column[i] = rows[i][r.feature];
    bool repeats = false;
    if (max_correlation < 1)
      for (const auto& other : kept)
        if (std::abs(feature::correlation(column, other)) > max_correlation) {
          repeats = true;
          break;
        }
    if (repeats) continue;
    out.push_back(r.feature);
    kept.push_back(column);
  }
  return out;
}

}  // namespace

Result<Model> train_model(const std::vector<Sample>& samples, const Split& split, const TrainingOptions& options,
                          const std::function<void(const std::string&)>& log) {
  // Classes: the materials among the training recordings, in the data set's order.
  std::vector<int> ids;
  for (size_t i : split.train) ids.push_back(samples[i].file.material);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids.size() < 2) return Status::error("the training recordings hold fewer than two materials");
  std::map<int, int> class_of;
  for (size_t c = 0; c < ids.size(); ++c) class_of[ids[c]] = static_cast<int>(c);
  std::vector<std::string> names;
  for (int id : ids) names.push_back(biotac_material_name(id));

  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  std::vector<int> position;  // within its material, for the folds
  std::map<int, int> seen;
  int skipped = 0;
  for (size_t i : split.train) {
    if (!samples[i].contact) {
      ++skipped;
      continue;
    }
    rows.push_back(samples[i].features);
    labels.push_back(class_of[samples[i].file.material]);
    position.push_back(seen[samples[i].file.material]++);
  }
  if (skipped) log(std::to_string(skipped) + " training recordings hold no steady slide and are left out");
  const int classes = static_cast<int>(ids.size());

  // Cross-validation over (k, C, gamma): whole recordings per fold, ranking redone per fold.
  const int folds = std::max(2, options.folds);
  struct Candidate {
    int k;
    double r, c, g;
    int correct = 0, total = 0;
    double support = 0;  // summed share of the pairs that voted for the true class
  };
  std::vector<Candidate> candidates;
  for (int k : options.ks)
    for (double r : options.max_correlations)
      for (double c : options.cs)
        for (double g : options.gamma_scales) candidates.push_back({k, r, c, g});
  for (int f = 0; f < folds; ++f) {
    std::vector<std::vector<float>> fit_rows, held_rows;
    std::vector<int> fit_labels, held_labels;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (position[i] % folds == f) held_rows.push_back(rows[i]), held_labels.push_back(labels[i]);
      else fit_rows.push_back(rows[i]), fit_labels.push_back(labels[i]);
    }
    if (held_rows.empty()) continue;
    const std::vector<FeatureRank> ranking = rank_features(fit_rows, fit_labels, classes);
    std::map<std::pair<int, double>, std::vector<int>> selections;  // per (k, max_correlation)
    for (const Candidate& c : candidates)
      if (!selections.count({c.k, c.r})) selections[{c.k, c.r}] = best_features(ranking, fit_rows, c.k, c.r);
    std::atomic<size_t> next{0};
    std::string failure;
    std::mutex failure_mutex;
    const auto work = [&] {
      for (size_t ci; (ci = next++) < candidates.size();) {
        Candidate& cand = candidates[ci];
        auto model = FabricClassifier::train(fit_rows, fit_labels, names, selections.at({cand.k, cand.r}), {cand.c, cand.g});
        if (!model) {
          std::lock_guard lock(failure_mutex);
          failure = model.message();
          continue;
        }
        for (size_t i = 0; i < held_rows.size(); ++i) {
          const Vote v = model->classify(held_rows[i]);
          cand.correct += v.winner == held_labels[i];
          cand.support += double(v.votes[held_labels[i]]) / (classes - 1);
          ++cand.total;
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, options.threads); ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (!failure.empty()) return Status::error("cross-validation: " + failure);
  }
  // Best accuracy; near 100 % many settings tie, so then the most support for the true class
  // (how many of its pairs voted for it: a margin against drift), then fewer features, the
  // smaller C and the smaller gamma.
  const auto key = [](const Candidate& c) { return c.k <= 0 ? 1 << 30 : c.k; };
  const Candidate* best = nullptr;
  for (const Candidate& c : candidates) {
    const auto better = [&] {
      if (!best) return true;
      const long lhs = long(c.correct) * best->total, rhs = long(best->correct) * c.total;
      if (lhs != rhs) return lhs > rhs;
      if (std::abs(c.support - best->support) > 1e-9) return c.support > best->support;
      if (key(c) != key(*best)) return key(c) < key(*best);
      if (c.r != best->r) return c.r < best->r;
      if (c.c != best->c) return c.c < best->c;
      return c.g < best->g;
    };
    if (better()) best = &c;
  }
  std::ostringstream line;
  line << "cross-validation (" << folds << " folds of whole recordings, " << candidates.size()
       << " settings): best k=" << (best->k <= 0 ? int(rows[0].size()) : best->k) << " C=" << best->c
       << " max_correlation=" << best->r << " gamma_scale=" << best->g << " at " << best->correct << "/" << best->total;
  log(line.str());

  Model model;
  model.contact = options.contact;
  model.class_ids = ids;
  model.seed = options.seed;
  model.train_fraction = options.train_fraction;
  model.cv_accuracy = best->total ? double(best->correct) / best->total : 0.0;
  model.ranking = rank_features(rows, labels, classes);
  auto classifier = FabricClassifier::train(rows, labels, names, best_features(model.ranking, rows, best->k, best->r), {best->c, best->g});
  if (!classifier) return classifier.status();
  model.classifier = std::move(*classifier);
  for (size_t i : split.train) model.trained_on.push_back(samples[i].file);
  return model;
}

Result<Vote> Model::classify(const TactileWindow& w) const {
  ContactSpan span;
  const TactileWindow slide = steady_slide(w, contact, span);
  if (!span.found) return Status::error(w.source + ": no steady slide to classify: " + span.why);
  return classifier.classify(features(slide));
}

Status Model::save(const std::string& path) const {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::WRITE)) return Status::error(path + ": cannot write the model");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": cannot write the model: " + e.msg);
  }
  fs << "format" << kFormat;
  fs << "contact" << "{" << "press_counts" << contact.press_counts << "transient_ratio" << contact.transient_ratio
     << "smooth_rows" << contact.smooth_rows << "max_transient_s" << contact.max_transient_s << "first_s"
     << contact.first_s << "min_s" << contact.min_s << "glitch_counts" << contact.glitch_counts << "}";
  fs << "features" << feature_names();
  fs << "class_ids" << class_ids;
  fs << "seed" << static_cast<double>(seed) << "train_fraction" << train_fraction << "cv_accuracy" << cv_accuracy;
  for (auto [key, list] : {std::pair{"trained_on", &trained_on}, std::pair{"training_share", &training_share}}) {
    fs << key << "[";
    for (const auto& f : *list) fs << "{" << "material" << f.material << "trial" << f.trial << "}";
    fs << "]";
  }
  fs << "classifier" << "{";
  classifier.write(fs);
  fs << "}";
  return Status::ok();
}

Result<Model> Model::load(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) return Status::error(path + ": cannot open the model");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": not a model file (" + e.msg + ")");
  }
  try {
    std::string format;
    fs["format"] >> format;
    if (format != kFormat)
      return Status::error(path + ": not a graspflow tactile model (format '" + format + "', expected '" + kFormat + "')");
    std::vector<std::string> names;
    fs["features"] >> names;
    if (names != feature_names())
      return Status::error(path + ": made with other features (" + std::to_string(names.size()) + " named, this build has " +
                           std::to_string(feature_names().size()) + "): train it again");
    Model m;
    const cv::FileNode c = fs["contact"];
    c["press_counts"] >> m.contact.press_counts;
    c["transient_ratio"] >> m.contact.transient_ratio;
    c["smooth_rows"] >> m.contact.smooth_rows;
    c["max_transient_s"] >> m.contact.max_transient_s;
    c["first_s"] >> m.contact.first_s;
    c["min_s"] >> m.contact.min_s;
    c["glitch_counts"] >> m.contact.glitch_counts;
    fs["class_ids"] >> m.class_ids;
    double seed = 0;
    fs["seed"] >> seed;
    m.seed = static_cast<uint64_t>(seed);
    fs["train_fraction"] >> m.train_fraction;
    fs["cv_accuracy"] >> m.cv_accuracy;
    for (auto [key, list] : {std::pair{"trained_on", &m.trained_on}, std::pair{"training_share", &m.training_share}})
      for (const cv::FileNode& t : fs[key]) {
        RecordingFile f;
        t["material"] >> f.material;
        t["trial"] >> f.trial;
        list->push_back(f);
      }
    auto classifier = FabricClassifier::read(fs["classifier"], feature_names().size(), path);
    if (!classifier) return classifier.status();
    m.classifier = std::move(*classifier);
    if (m.class_ids.size() != static_cast<size_t>(m.classifier.classes()))
      return Status::error(path + ": 'class_ids' names " + std::to_string(m.class_ids.size()) + " classes, the classifier " +
                           std::to_string(m.classifier.classes()));
    return m;
  } catch (const cv::Exception& e) {
    return Status::error(path + ": a value OpenCV cannot read (a file cut short?): " + e.err);
  }
}

double Evaluation::accuracy_of(const std::vector<int>& ids) const {
  int correct_here = 0, total = 0;
  for (size_t c = 0; c < class_ids.size(); ++c) {
    if (std::find(ids.begin(), ids.end(), class_ids[c]) == ids.end()) continue;
    for (size_t p = 0; p < confusion[c].size(); ++p) total += confusion[c][p];
    correct_here += confusion[c][c];
  }
  return total ? double(correct_here) / total : 0.0;
}

Evaluation evaluate(const Model& model, const std::vector<Sample>& samples, const std::vector<size_t>& which) {
  Evaluation e;
  e.class_names = model.classifier.class_names();
  e.class_ids = model.class_ids;
  const int classes = model.classifier.classes();
  // The last column counts recordings that could not be classified (no steady slide).
  e.confusion.assign(classes, std::vector<int>(classes + 1, 0));
  std::map<int, int> class_of;
  for (int c = 0; c < classes; ++c) class_of[model.class_ids[c]] = c;
  for (size_t i : which) {
    const Sample& s = samples[i];
    const auto it = class_of.find(s.file.material);
    if (it == class_of.end()) {
      ++e.unknown_class;
      continue;
    }
    ++e.recordings;
    if (!s.contact) {
      ++e.no_contact;
      ++e.confusion[it->second][classes];
      e.mistakes.push_back(s.file.path + ": no steady slide (" + s.why + ")");
      continue;
    }
    const Vote v = model.classifier.classify(s.features);
    e.ties += v.tie;
    ++e.confusion[it->second][v.winner];
    if (v.winner == it->second) ++e.correct;
    else e.mistakes.push_back(s.file.path + ": " + e.class_names[it->second] + " taken for " + e.class_names[v.winner]);
  }
  return e;
}

}  // namespace graspflow::tactile
