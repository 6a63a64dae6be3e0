// The fabric classifier's mechanisms on known answers (docs/tactile.md): each feature on a
// synthetic signal, the Kruskal-Wallis ranking, the vote with its ties, the contact finder, the
// recording reader's errors, the LCM message, the model file, and a train / eval round trip on
// a slice of the real recordings.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "tactile/biotac_csv.h"
#include "tactile/classifier.h"
#include "tactile/contact.h"
#include "tactile/features.h"
#include "tactile/message.h"
#include "tactile/ranking.h"
#include "tactile/training.h"
#include "tests/stages/shared_data.h"

namespace graspflow::tactile {
namespace {

namespace fs = std::filesystem;
using std::numbers::pi;

std::vector<float> sine(double hz, double rate, int n, double amplitude = 1, double offset = 0) {
  std::vector<float> x(n);
  for (int i = 0; i < n; ++i) x[i] = static_cast<float>(offset + amplitude * std::sin(2 * pi * hz * i / rate));
  return x;
}

TEST(TactileFeatures, MomentsOfKnownSamples) {
  const std::vector<float> x = {1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(feature::mean(x), 3);
  EXPECT_NEAR(feature::stddev(x), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(feature::skewness(x), 0, 1e-12);
  EXPECT_NEAR(feature::kurtosis(x), 1.7 - 3, 1e-12);  // m4 / m2^2 = 6.8 / 4
  const std::vector<float> skewed = {0, 0, 0, 0, 10};
  EXPECT_GT(feature::skewness(skewed), 1);
  const std::vector<float> flat(50, 7.f);
  EXPECT_EQ(feature::skewness(flat), 0);
  EXPECT_EQ(feature::kurtosis(flat), 0);
  EXPECT_EQ(feature::hjorth_mobility(flat), 0);
  EXPECT_EQ(feature::correlation(flat, x), 0);
}

TEST(TactileFeatures, HjorthParametersOfASine) {
  // For a sampled sine of frequency f, the first difference is a sine of amplitude 2 sin(pi f / fs):
  // mobility is that ratio, and complexity (mobility of the difference over mobility) is 1.
  const auto x = sine(50, 1000, 4000);
  EXPECT_NEAR(feature::hjorth_mobility(x), 2 * std::sin(pi * 50 / 1000), 1e-3);
  EXPECT_NEAR(feature::hjorth_complexity(x), 1.0, 1e-3);
  // White noise is far more complex than a sine of its mobility.
  std::mt19937 rng(3);
  std::normal_distribution<float> noise;
  std::vector<float> white(4000);
  for (auto& v : white) v = noise(rng);
  EXPECT_GT(feature::hjorth_complexity(white), 1.1);
}

TEST(TactileFeatures, TrendCrossingsAndDifferences) {
  std::vector<float> line(100);
  for (int i = 0; i < 100; ++i) line[i] = 3.f + 0.5f * i;  // 0.5 a sample at 100 Hz: 50 a second
  EXPECT_NEAR(feature::slope_per_s(line, 100), 50, 1e-9);
  EXPECT_NEAR(feature::mean_abs_diff(line), 0.5, 1e-6);
  // A 5 Hz sine crosses its mean 10 times a second: 99 times in 10 s, the ends not counted (a
  // quarter-sample phase keeps the samples off the mean).
  std::vector<float> s(10000);
  for (int i = 0; i < 10000; ++i) s[i] = static_cast<float>(std::sin(2 * pi * 5 * (i + 0.25) / 1000));
  EXPECT_NEAR(feature::mean_crossings_per_s(s, 1000), 9.9, 1e-9);
}

TEST(TactileFeatures, WelchSpectrumFindsATone) {
  const double rate = 2200;
  const auto x = sine(275, rate, 13200, 100, 500);  // 275 Hz = bin 32 of 256-sample segments
  const auto psd = feature::welch_psd(x, 256);
  ASSERT_EQ(psd.size(), 129u);
  const auto peak = std::max_element(psd.begin() + 1, psd.end()) - psd.begin();
  EXPECT_EQ(peak, 32);
  const double bin = rate / 256;
  EXPECT_NEAR(feature::spectral_centroid_hz(psd, bin), 275, 10);
  EXPECT_GT(feature::band_power(psd, bin, 250, 300), 0.95 * feature::band_power(psd, bin, 0, 1101));
  EXPECT_NEAR(feature::spectral_rolloff_hz(psd, bin, 0.85), 275, 2 * bin);
  EXPECT_LT(feature::spectral_flatness(psd), 0.05);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise;
  std::vector<float> white(13200);
  for (auto& v : white) v = noise(rng);
  EXPECT_GT(feature::spectral_flatness(feature::welch_psd(white, 256)), 0.5);
}

TactileWindow synthetic_window(int rows, int pressed_from, int pressed_to, int transient_rows) {
  TactileWindow w;
  std::mt19937 rng(11);
  std::normal_distribution<float> noise;
  for (int r = 0; r < rows; ++r) {
    const bool pressed = r >= pressed_from && r < pressed_to;
    w.pdc.push_back(pressed ? 60.f : 0.f);
    w.tdc.push_back(1);
    w.tac.push_back(50);
    const float vibration = pressed ? (r < pressed_from + transient_rows ? 200.f : 20.f) : 1.f;
    for (int i = 0; i < kPacPerRow; ++i) w.pac.push_back(vibration * noise(rng));
    for (int e = 0; e < kElectrodes; ++e) w.electrodes.push_back(pressed ? 30.f + e : 0.f);
  }
  return w;
}

TEST(TactileContact, CutsApproachTransientAndLiftOff) {
  const TactileWindow w = synthetic_window(600, 50, 550, 30);
  const ContactSpan span = find_contact(w, ContactSettings{});
  ASSERT_TRUE(span.found) << span.why;
  EXPECT_EQ(span.pressed_begin, 50);
  EXPECT_EQ(span.pressed_end, 550);
  // The transient's 30 rows are cut, give or take the smoothing's half width.
  EXPECT_NEAR(span.begin, 80, 6);
  EXPECT_EQ(span.end, 550);
  ContactSettings first;
  first.first_s = 1;
  const ContactSpan short_touch = find_contact(w, first);
  ASSERT_TRUE(short_touch.found);
  EXPECT_EQ(short_touch.end - short_touch.begin, 100);
  // A finger that never presses has no contact, and says so.
  const ContactSpan none = find_contact(synthetic_window(300, 0, 0, 0), ContactSettings{});
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.why.find("never presses"), std::string::npos);
}

TEST(TactileContact, ASingleRowGlitchIsMendedAndARealStepKept) {
  TactileWindow w = synthetic_window(200, 0, 200, 0);
  // A read error: one row where nine electrodes jump by about 3000 counts (as in cotton's 10).
  for (int e = 6; e < 15; ++e) w.electrodes[100 * kElectrodes + e] = 3100;
  // A real change: electrode 0 steps up by 500 counts and stays there.
  for (int r = 120; r < 200; ++r) w.electrodes[r * kElectrodes] += 500;
  const float pac_before = w.pac[100 * kPacPerRow];
  EXPECT_EQ(mend_glitches(w, 400), 9);
  for (int e = 6; e < 15; ++e) EXPECT_FLOAT_EQ(w.electrode(100, e), 30.f + e);
  EXPECT_FLOAT_EQ(w.electrode(150, 0), 530.f);
  EXPECT_EQ(w.pac[100 * kPacPerRow], pac_before) << "the vibration is not touched";
  EXPECT_EQ(mend_glitches(w, 0), 0) << "0: off";
}

TEST(TactileRanking, KruskalWallisOfATinyExample) {
  // Two groups {1,2,3} and {4,5,6}: rank sums 6 and 15, H = 12/42 (36/3 + 225/3) - 21 = 27/7.
  const FeatureRank r = kruskal_wallis({1, 2, 3, 4, 5, 6}, {0, 0, 0, 1, 1, 1}, 2);
  EXPECT_NEAR(r.h, 27.0 / 7, 1e-9);
  EXPECT_NEAR(r.p, 0.0495, 5e-4);  // chi-squared, 1 degree of freedom
  const FeatureRank same = kruskal_wallis({4, 4, 4, 4}, {0, 0, 1, 1}, 2);
  EXPECT_EQ(same.h, 0);
  EXPECT_EQ(same.p, 1);
}

TEST(TactileRanking, InformativeFeatureAboveNoise) {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise;
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < 15; ++i) {
      rows.push_back({noise(rng), static_cast<float>(c) + 0.3f * noise(rng), noise(rng)});
      labels.push_back(c);
    }
  const auto ranks = rank_features(rows, labels, 4);
  ASSERT_EQ(ranks.size(), 3u);
  EXPECT_EQ(ranks[0].feature, 1);
  EXPECT_LT(ranks[0].p, 1e-6);
  EXPECT_GT(ranks[1].p, 1e-3);
}

TEST(TactileVote, MostVotesWin) {
  // Three classes: 2 beats 0 and 1, 0 beats 1.
  const Vote v = vote({{0, 1, 0, 1.0}, {0, 2, 2, 0.5}, {1, 2, 2, 0.5}}, 3);
  EXPECT_EQ(v.votes, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(v.winner, 2);
  EXPECT_FALSE(v.tie);
}

TEST(TactileVote, TiesGoToTheSurerWinsThenTheLowerClass) {
  // A cycle: 0 beats 1, 1 beats 2, 2 beats 0. One vote each; the margins decide.
  const Vote by_margin = vote({{0, 1, 0, 0.2}, {1, 2, 1, 0.9}, {0, 2, 2, 0.4}}, 3);
  EXPECT_TRUE(by_margin.tie);
  EXPECT_EQ(by_margin.winner, 1);
  const Vote by_index = vote({{0, 1, 0, 0.5}, {1, 2, 1, 0.5}, {0, 2, 2, 0.5}}, 3);
  EXPECT_TRUE(by_index.tie);
  EXPECT_EQ(by_index.winner, 0);
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("graspflow_tactile_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string header() {
  std::string h = "timestamp,tdc,tac,pdc";
  for (int i = 1; i <= 22; ++i) h += ",pac" + std::to_string(i);
  for (int i = 1; i <= 19; ++i) h += ",ele" + std::to_string(i);
  return h + "\n";
}

std::string row(double t, int fill = 7) {
  std::string r = std::to_string(t);
  for (int i = 0; i < 44; ++i) r += "," + std::to_string(fill);
  return r + ",\n";  // the data set ends rows with a comma
}

TEST(TactileRecording, ReadsTheRealDataSet) {
  const std::string path = graspflow::testing::shared_data("biotac-slide/mat3/mat3_1_bio.csv");
  auto w = read_biotac_csv(path);
  ASSERT_TRUE(w) << w.message();
  EXPECT_EQ(w->material, 3);
  EXPECT_EQ(w->trial, 1);
  EXPECT_GT(w->rows(), 500);
  EXPECT_EQ(w->pac.size(), static_cast<size_t>(w->rows()) * kPacPerRow);
  EXPECT_EQ(w->electrodes.size(), static_cast<size_t>(w->rows()) * kElectrodes);
  const auto names = feature_names();
  const auto f = features(*w);
  ASSERT_EQ(f.size(), names.size());
  for (float v : f) EXPECT_TRUE(std::isfinite(v));
}

TEST(TactileRecording, ErrorsNameTheFileAndLine) {
  const auto cut = write_file("mat1_1_bio.csv", header() + row(0.00) + row(0.01) + "0.02,1,2,3\n");
  auto a = read_biotac_csv(cut);
  ASSERT_FALSE(a);
  EXPECT_NE(a.message().find(cut + ":4:"), std::string::npos) << a.message();
  EXPECT_NE(a.message().find("cut short"), std::string::npos) << a.message();

  std::string bad = row(0.01);
  bad.replace(bad.find(",7,"), 3, ",x7,");
  const auto word = write_file("mat1_2_bio.csv", header() + row(0.00) + bad);
  auto b = read_biotac_csv(word);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find(word + ":3:"), std::string::npos) << b.message();
  EXPECT_NE(b.message().find("not a finite number"), std::string::npos);

  std::string no_pdc = header();
  no_pdc.replace(no_pdc.find(",pdc"), 4, ",pxx");
  const auto column = write_file("mat1_3_bio.csv", no_pdc + row(0));
  auto c = read_biotac_csv(column);
  ASSERT_FALSE(c);
  EXPECT_NE(c.message().find(column + ":1: the header has no 'pdc' column"), std::string::npos) << c.message();

  const auto backwards = write_file("mat1_4_bio.csv", header() + row(0.02) + row(0.01));
  auto d = read_biotac_csv(backwards);
  ASSERT_FALSE(d);
  EXPECT_NE(d.message().find(backwards + ":3: the timestamp goes backwards"), std::string::npos) << d.message();
}

TEST(TactileMessage, RoundTripAndInconsistentCounts) {
  const TactileWindow w = synthetic_window(40, 0, 40, 0);
  graspflow_msgs::header_t h;
  h.seq = 3;
  const auto m = to_message(w, h, "test/fingertip");
  EXPECT_EQ(m.rows, 40);
  auto back = from_message(m);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->rows(), 40);
  EXPECT_EQ(back->source, "test/fingertip");
  for (size_t i = 0; i < w.pac.size(); ++i) ASSERT_EQ(back->pac[i], std::lround(w.pac[i]));
  auto short_pac = m;
  short_pac.pac.pop_back();
  short_pac.pac_count--;
  auto e = from_message(short_pac);
  ASSERT_FALSE(e);
  EXPECT_NE(e.message().find("pac holds 879 values"), std::string::npos) << e.message();
  auto no_rate = m;
  no_rate.row_hz = 0;
  EXPECT_FALSE(from_message(no_rate));
}

// Four materials of the real data set, ten recordings each: a slice that trains in seconds.
std::vector<RecordingFile> slice() {
  auto all = list_biotac_recordings(graspflow::testing::shared_data("biotac-slide"));
  EXPECT_TRUE(all) << all.message();
  std::vector<RecordingFile> out;
  if (!all) return out;
  for (const auto& f : *all)
    if ((f.material == 2 || f.material == 3 || f.material == 13 || f.material == 20) && f.trial <= 10) out.push_back(f);
  return out;
}

TEST(TactileTraining, SplitIsByRecordingPerMaterialAndSeeded) {
  const auto files = slice();
  ASSERT_EQ(files.size(), 40u);
  const Split a = split_by_recording(files, 0.6, 1, 0), b = split_by_recording(files, 0.6, 1, 0),
              c = split_by_recording(files, 0.6, 2, 0);
  EXPECT_EQ(a.train, b.train);
  EXPECT_NE(a.train, c.train);
  EXPECT_EQ(a.train.size(), 24u);
  EXPECT_EQ(a.test.size(), 16u);
  for (size_t i : a.train) EXPECT_EQ(std::count(a.test.begin(), a.test.end(), i), 0);
  const Split few = split_by_recording(files, 0.6, 1, 2);
  EXPECT_EQ(few.train.size(), 8u);
  EXPECT_EQ(few.test, a.test);  // the learning curve's smaller sets share one test set
}

TEST(TactileTraining, TrainEvalRoundTripBeatsChance) {
  const auto files = slice();
  TrainingOptions options;
  options.ks = {8, 32};
  options.max_correlations = {0.9, 1.0};
  options.cs = {10};
  options.gamma_scales = {0.5};
  auto samples = load_samples(files, options.contact, 2);
  ASSERT_TRUE(samples) << samples.message();
  const Split split = split_by_recording(files, 0.6, 1, 0);
  auto model = train_model(*samples, split, options, [](const std::string&) {});
  ASSERT_TRUE(model) << model.message();
  EXPECT_EQ(model->classifier.classes(), 4);
  const Evaluation e = evaluate(*model, *samples, split.test);
  ASSERT_EQ(e.recordings, 16);
  // Chance is 1 in 4; 13 or more of 16 right by luck has probability below 1e-5.
  EXPECT_GE(e.correct, 13) << e.mistakes.size() << " mistakes, first: " << (e.mistakes.empty() ? "" : e.mistakes[0]);

  // The model file gives back the same classifier: the same vote on every held-out recording.
  const std::string path = write_file("model.yml", "");
  ASSERT_TRUE(model->save(path).is_ok());
  auto loaded = Model::load(path);
  ASSERT_TRUE(loaded) << loaded.message();
  EXPECT_EQ(loaded->class_ids, model->class_ids);
  EXPECT_EQ(loaded->trained_on.size(), model->trained_on.size());
  for (size_t i : split.test) {
    const auto& s = (*samples)[i];
    if (!s.contact) continue;
    const Vote v1 = model->classifier.classify(s.features), v2 = loaded->classifier.classify(s.features);
    EXPECT_EQ(v1.winner, v2.winner);
    EXPECT_EQ(v1.votes, v2.votes);
  }
}

TEST(TactileTraining, ModelFileErrorsSayWhat) {
  const std::string other = write_file("other.yml", "%YAML:1.0\n---\nformat: \"something else\"\n");
  auto a = Model::load(other);
  ASSERT_FALSE(a);
  EXPECT_NE(a.message().find("not a graspflow tactile model"), std::string::npos) << a.message();
  auto missing = Model::load("/nonexistent/model.yml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("/nonexistent/model.yml"), std::string::npos);
  const std::string cut = write_file("cut.yml", "%YAML:1.0\n---\nformat: \"graspflow tactile model 1\"\nfeatures: [ a, b");
  auto c = Model::load(cut);
  ASSERT_FALSE(c);
  EXPECT_NE(c.message().find(cut), std::string::npos) << c.message();
}

}  // namespace
}  // namespace graspflow::tactile
