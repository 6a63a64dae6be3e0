// Spread garments (source 003, section 4.2): each cost on polygons whose answer is known by
// hand, Algorithm 1 against enumerating every mapping, learning and the model file, and
// matching outlines drawn at random back to their landmarks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "garment/contour.h"
#include "garment/dataset.h"
#include "garment/edge_grasp.h"
#include "garment/folded.h"
#include "garment/matching.h"
#include "garment/model.h"
#include "garment/outlines.h"

namespace graspflow::garment {
namespace {

constexpr double kPi = CV_PI;

GarmentModel towel_model(double side_ratio = 0.5) {
  // Sides of relative length 1/(2(1+q)) and q/(2(1+q)): a q:1 rectangle's edges over its perimeter.
  const double q = side_ratio;
  return GarmentModel(*topology("towel"), {{kPi / 2, 0.01}},
                      {{1 / (2 * (1 + q)), 0.0004}, {q / (2 * (1 + q)), 0.0004}});
}

/// The learned model of a category from `count` outlines drawn with `seed`.
GarmentModel learned(const std::string& category, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<LabelledOutline> samples;
  for (int i = 0; i < count; ++i) samples.push_back(random_garment(category, rng)->shape);
  Result<GarmentModel> model = learn(*topology(category), samples);
  EXPECT_TRUE(model.is_ok()) << model.message();
  return *model;
}

TEST(GarmentContour, InnerAnglesOfAClockwisePolygonAreBelowPiWhereConvexAndSumToNMinus2Pi) {
  // An L shape, clockwise on the image (y down): five convex corners and one turning inward.
  const std::vector<cv::Point2d> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  ASSERT_GT(signed_area2(l), 0);
  double sum = 0;
  for (size_t i = 0; i < l.size(); ++i) {
    const double a = inner_angle(l[(i + l.size() - 1) % l.size()], l[i], l[(i + 1) % l.size()]);
    sum += a;
    EXPECT_NEAR(a, i == 3 ? 3 * kPi / 2 : kPi / 2, 1e-12) << "corner " << i;
  }
  EXPECT_NEAR(sum, 4 * kPi, 1e-12);
  // Run the other way, it is put back clockwise.
  std::vector<cv::Point2d> reversed(l.rbegin(), l.rend());
  EXPECT_EQ(clockwise(reversed), l);
  EXPECT_EQ(clockwise(l), l);
  EXPECT_GT(signed_area2(clockwise(reversed)), 0);
  EXPECT_NEAR(perimeter(l), 8, 1e-12);
}

TEST(GarmentContour, SimplifyingKeepsTheCornersOfADenselySampledRectangle) {
  std::vector<cv::Point2d> dense;
  for (int x = 0; x < 40; ++x) dense.emplace_back(x, 0.01 * std::sin(x));
  for (int y = 0; y < 20; ++y) dense.emplace_back(40, y);
  for (int x = 40; x > 0; --x) dense.emplace_back(x, 20);
  for (int y = 20; y > 0; --y) dense.emplace_back(0, y);
  const std::vector<cv::Point2d> four = simplify(dense, 4);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_EQ(four[0], cv::Point2d(0, 0));
  EXPECT_EQ(four[1], cv::Point2d(40, 0));
  EXPECT_EQ(four[2], cv::Point2d(40, 20));
  EXPECT_EQ(four[3], cv::Point2d(0, 20));
  EXPECT_EQ(simplify(four, 10).size(), 4u) << "fewer points than asked: as they are";
}

TEST(GarmentCosts, EachCostHasTheValueOfItsEquationOnASquare) {
  // A unit square with one extra point in the middle of its top edge: p0 (0,0), p1 (0.5,0), p2
  // (1,0), p3 (1,1), p4 (0,1).
  const std::vector<cv::Point2d> c = {{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0, 1}};
  const GarmentModel model(*topology("towel"), {{kPi / 2, 0.04}}, {{0.25, 0.01}, {0.25, 0.01}});
  const MatchCosts costs(model, c);
  const double vertex_at_mean = 0.5 * std::log(2 * kPi * 0.04);  // -log N(mu; mu, sigma^2), lambda_V = 1
  EXPECT_NEAR(costs.vertex(0, 4, 0, 2), vertex_at_mean, 1e-12);
  // The angle at p2 between p0 and p3 is still pi/2; at p1 between p0 and p2 it is pi.
  EXPECT_NEAR(costs.vertex(1, 0, 2, 3), vertex_at_mean, 1e-12);
  EXPECT_NEAR(costs.vertex(1, 0, 1, 2), 0.5 * std::log(2 * kPi * 0.04) + (kPi / 2) * (kPi / 2) / (2 * 0.04), 1e-12);
  // Eq. 4: the top edge is 1 of the perimeter 4, the mean; lambda_E = 1/3.
  EXPECT_NEAR(costs.edge(0, 0, 2), 0.5 * std::log(2 * kPi * 0.01) / 3, 1e-12);
  EXPECT_NEAR(costs.edge(0, 0, 1), (0.5 * std::log(2 * kPi * 0.01) + 0.125 * 0.125 / 0.02) / 3, 1e-12);
  // Eq. 5: one straight point between p0 and p2 costs -log N(pi; pi, pi^2/16); none between p2 and p3.
  const double straight = 0.5 * std::log(2 * kPi * kPi * kPi / 16);
  EXPECT_NEAR(costs.segment(0, 2), straight, 1e-12);
  EXPECT_NEAR(costs.segment(2, 3), 0, 1e-12);
  // Around the end: from p4 to p2 passes p0 (a right angle) and p1 (straight).
  EXPECT_NEAR(costs.segment(4, 2), straight + straight + (kPi / 2) * (kPi / 2) / (2 * kPi * kPi / 16), 1e-12);
  // The best mapping puts the corners on the corners, and its cost is the sum above.
  const MatchResult best = match(model, c);
  ASSERT_TRUE(best.found);
  EXPECT_EQ(best.points, (std::vector<int>{0, 2, 3, 4}));
  EXPECT_NEAR(best.cost, 4 * vertex_at_mean + 4 * 0.5 * std::log(2 * kPi * 0.01) / 3 + straight, 1e-9);
}

TEST(GarmentMatching, DynamicProgrammingFindsWhatEnumeratingEveryMappingFinds) {
  // Noisy contours of towels and trousers with a few points more than the model has vertices:
  // the optimum is not obvious, and Eq. 2's N C(N-1, M-1) mappings are few enough to try all.
  std::mt19937_64 rng(7);
  const std::vector<std::string> which = {"towel", "trousers", "short_sleeved_shirt"};
  int compared = 0;
  for (const std::string& category : which) {
    const GarmentModel model = learned(category, 20, 3);
    for (int trial = 0; trial < 6; ++trial) {
      const int extra = 1 + trial % 4;
      SpreadGarment g = *random_garment(category, rng, 180);
      std::vector<cv::Point2d> contour = simplify(g.shape.outline, model.vertices() + extra);
      std::normal_distribution<double> noise(0, 1.5);
      for (cv::Point2d& p : contour) p += cv::Point2d(noise(rng), noise(rng));
      const MatchResult dp = match(model, contour), all = match_brute_force(model, contour);
      ASSERT_TRUE(dp.found && all.found);
      EXPECT_NEAR(dp.cost, all.cost, 1e-9 * std::abs(all.cost)) << category << " trial " << trial;
      EXPECT_NEAR(mapping_cost(MatchCosts(model, contour), dp.points), dp.cost, 1e-9 * std::abs(dp.cost));
      // Eq. 2: every mapping once.
      const int n = static_cast<int>(contour.size()), m = model.vertices();
      double mappings = n;
      for (int k = 1; k <= m - 1; ++k) mappings = mappings * (n - m + k) / k;
      EXPECT_EQ(all.evaluations, static_cast<uint64_t>(std::lround(mappings)));
      ++compared;
    }
  }
  EXPECT_EQ(compared, 18);
}

TEST(GarmentMatching, AContourWithFewerPointsThanTheModelHasVerticesFindsNothing) {
  const std::vector<cv::Point2d> three = {{0, 0}, {1, 0}, {1, 1}};
  EXPECT_FALSE(match(towel_model(), three).found);
  EXPECT_FALSE(match_brute_force(towel_model(), three).found);
}

TEST(GarmentModel, LearnedDistributionsAreThoseOfTheOutlines) {
  const GarmentModel towel = learned("towel", 40, 11);
  ASSERT_EQ(towel.angle_classes().size(), 1u);
  EXPECT_NEAR(towel.vertex_angle(0).mean, kPi / 2, 0.01) << "a towel's corners are right angles";
  EXPECT_NEAR(std::sqrt(towel.vertex_angle(0).variance), 0.05, 1e-9) << "the floor: drawn corners are right to a degree";
  // The two length classes: they sum to half the perimeter (about: the outline's waves lengthen it).
  const double sum = towel.edge_length(0).mean + towel.edge_length(1).mean;
  EXPECT_NEAR(sum, 0.5, 0.02);
  EXPECT_EQ(towel.symmetries(), (std::vector<int>{0, 2}));
  const GarmentModel shirt = learned("short_sleeved_shirt", 40, 11);
  EXPECT_GT(shirt.vertex_angle(1).mean, kPi) << "an armpit turns inward";
  EXPECT_EQ(shirt.vertex_angle(1).mean, shirt.vertex_angle(8).mean) << "the two armpits share one distribution";
  EXPECT_EQ(shirt.symmetries(), (std::vector<int>{0}));
  // Too few outlines, or outlines of another shape: errors that say so.
  std::mt19937_64 rng(1);
  LabelledOutline one = random_garment("towel", rng)->shape;
  EXPECT_EQ(learn(*topology("towel"), {one}).message(), "learning the towel model needs at least two outlines of it, got 1");
  one.landmarks.pop_back();
  EXPECT_EQ(learn(*topology("towel"), {one, one}).message(), "a towel outline (sample 0) has 3 landmarks, its model 4");
  EXPECT_EQ(topology("sock").message(),
            "unknown garment category 'sock' (known: towel, trousers, short_sleeved_shirt, long_sleeved_shirt)");
}

TEST(GarmentModel, SharedDistributionsFollowTheGarmentsLeftRightMirror) {
  // Mirrored left to right, a clockwise outline runs the other way: vertex v becomes c - v and
  // edge e (v to v+1) becomes c - e - 1, for some c. Every category's sharing must be left as
  // it is by one such mirror (source 003, Fig. 13), or a class mixes unlike edges.
  for (const std::string& category : categories()) {
    const Topology t = *topology(category);
    const int m = static_cast<int>(t.vertices.size());
    bool mirrored = false;
    for (int c = 0; c < m && !mirrored; ++c) {
      bool same = true;
      for (int v = 0; v < m; ++v)
        same = same && t.angle_class[v] == t.angle_class[((c - v) % m + m) % m] &&
               t.length_class[v] == t.length_class[((c - v - 1) % m + m) % m];
      mirrored = same;
    }
    EXPECT_TRUE(mirrored) << category;
  }
}

TEST(GarmentModel, TheModelFileIsWrittenAndReadBackAndAWrongOneNamesItsLine) {
  const auto dir = std::filesystem::temp_directory_path() / "graspflow_garment_models";
  std::filesystem::create_directories(dir);
  GarmentModels models;
  for (const std::string& c : categories()) models.add(learned(c, 10, 5));
  const std::string path = (dir / "models.yaml").string();
  ASSERT_TRUE(models.write(path, "test models").is_ok());
  Result<GarmentModels> back = GarmentModels::read(path);
  ASSERT_TRUE(back.is_ok()) << back.message();
  ASSERT_EQ(back->all().size(), 4u);
  for (const GarmentModel& m : models.all()) {
    const GarmentModel* b = back->find(m.category());
    ASSERT_NE(b, nullptr);
    for (int v = 0; v < m.vertices(); ++v) {
      // Six significant digits in the file.
      EXPECT_NEAR(b->vertex_angle(v).mean, m.vertex_angle(v).mean, 1e-5 * m.vertex_angle(v).mean);
      EXPECT_NEAR(b->edge_length(v).variance, m.edge_length(v).variance, 2e-5 * m.edge_length(v).variance);
    }
  }
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "models:\n"
                        "  - category: towel\n"
                        "    contour_points: 10\n"
                        "    vertices: [top_left, top_right, bottom_right, bottom_left]\n"
                        "    angle_class: [0, 0, 0, 0]\n"
                        "    length_class: [0, 1, 0, 1]\n"
                        "    angles: [[1.57, 0.05], [1.5, 0.1]]\n"
                        "    lengths: [[0.3, 0.01], [0.2, 0.01]]\n";
  EXPECT_EQ(GarmentModels::read(bad).message(), bad + ":2: angles: 2 entries, the towel model has 1 classes");
  EXPECT_EQ(GarmentModels::read((dir / "none.yaml").string()).message(), (dir / "none.yaml").string() + ": cannot read it");
}

double landmark_error(const GarmentModel& model, const std::vector<cv::Point2d>& found,
                      const std::vector<cv::Point2d>& truth) {
  double sum = 0;
  for (double e : landmark_errors(model, found, truth)) sum += e;
  return sum / static_cast<double>(truth.size());
}

TEST(GarmentMatching, OutlinesDrawnAtRandomAreMatchedBackToTheirLandmarks) {
  // Models learned on one set of outlines, judged on another: the landmarks within a centimetre
  // on average (the shirts' sleeve ends share one angle distribution, so their sleeves must be
  // drawn square at the cuff for this to hold).
  std::mt19937_64 rng(99);
  for (const std::string& category : categories()) {
    const GarmentModel model = learned(category, 30, 4);
    double worst = 0;
    for (int i = 0; i < 5; ++i) {
      const SpreadGarment g = *random_garment(category, rng);
      const std::vector<cv::Point2d> contour = simplify(g.shape.outline, model.topology().contour_points);
      const MatchResult r = match(model, contour);
      ASSERT_TRUE(r.found);
      std::vector<cv::Point2d> found;
      for (int p : r.points) found.push_back(contour[p]);
      const double e = landmark_error(model, found, g.shape.landmarks);
      worst = std::max(worst, e);
    }
    EXPECT_LT(worst, 1.0) << category;
    std::printf("%s: worst mean landmark error of 5 outlines %.2f cm\n", category.c_str(), worst);
  }
}

TEST(GarmentFoldedModel, FoldingATowelInHalfKeepsTheCornersOutsideTheFoldAndAddsItsEnds) {
  // A 60 x 40 towel, folded from the middle of its top edge to the middle of its bottom edge:
  // the part clockwise from F to T (the right half, with top_right and bottom_right) goes over.
  const GarmentModel towel = learned("towel", 20, 2);
  const std::vector<cv::Point2d> observed = {{0, 0}, {60, 0}, {60, 40}, {0, 40}};
  Result<FoldedModel> f = folded_model(towel, observed, {{30, 0}, {30, 40}}, 2.0);
  ASSERT_TRUE(f.is_ok()) << f.message();
  const GarmentModel& m = f->model;
  ASSERT_EQ(m.vertices(), 4);
  EXPECT_EQ(m.vertex_name(0), "fold1_from");
  EXPECT_EQ(m.vertex_name(1), "fold1_to");
  EXPECT_EQ(m.vertex_name(2), "bottom_left");
  EXPECT_EQ(m.vertex_name(3), "top_left");
  EXPECT_EQ(f->vertices, (std::vector<cv::Point2d>{{30, 0}, {30, 40}, {0, 40}, {0, 0}}));
  // Means as observed: right angles; the fold edge is 40 of the half towel's 140.
  for (int v = 0; v < 4; ++v) EXPECT_NEAR(m.vertex_angle(v).mean, kPi / 2, 1e-12) << v;
  EXPECT_NEAR(m.edge_length(0).mean, 40.0 / 140, 1e-12);
  EXPECT_NEAR(m.edge_length(2).mean, 40.0 / 140, 1e-12) << "bottom_left to top_left";
  // Variances: the least learned, twice that at the fold's ends and the edges that touch them.
  double angle_var = 1e300, length_var = 1e300;
  for (const Normal& n : towel.angle_classes()) angle_var = std::min(angle_var, n.variance);
  for (const Normal& n : towel.length_classes()) length_var = std::min(length_var, n.variance);
  EXPECT_DOUBLE_EQ(m.vertex_angle(0).variance, 2 * angle_var);
  EXPECT_DOUBLE_EQ(m.vertex_angle(1).variance, 2 * angle_var);
  EXPECT_DOUBLE_EQ(m.vertex_angle(2).variance, angle_var);
  EXPECT_DOUBLE_EQ(m.vertex_angle(3).variance, angle_var);
  EXPECT_DOUBLE_EQ(m.edge_length(0).variance, 2 * length_var) << "F to T";
  EXPECT_DOUBLE_EQ(m.edge_length(1).variance, 2 * length_var) << "T to bottom_left";
  EXPECT_DOUBLE_EQ(m.edge_length(2).variance, length_var) << "bottom_left to top_left";
  EXPECT_DOUBLE_EQ(m.edge_length(3).variance, 2 * length_var) << "top_left to F";
  // (A rectangle folded in half is a rectangle: matching it cannot tell its half turn, so the
  // match of a folded model is checked on a corner folded in, below.)
}

TEST(GarmentFoldedModel, AFoldNearAVertexRemovesItAndOneThatLeavesTooLittleIsAnError) {
  const GarmentModel towel = learned("towel", 20, 2);
  const std::vector<cv::Point2d> observed = {{0, 0}, {60, 0}, {60, 40}, {0, 40}};
  // A diagonal fold from near top_right (a corner folded in): top_right lies between and goes;
  // nothing else is near.
  Result<FoldedModel> f = folded_model(towel, observed, {{45, 0}, {60, 15}}, 2.0);
  ASSERT_TRUE(f.is_ok()) << f.message();
  EXPECT_EQ(f->model.vertices(), 5);
  EXPECT_EQ(f->model.vertex_name(2), "bottom_right");
  // The next image, the towel with its corner folded in, is matched by the folded model.
  std::vector<cv::Point2d> dense;
  const std::vector<cv::Point2d> corners = {{45, 0}, {60, 15}, {60, 40}, {0, 40}, {0, 0}};
  for (size_t k = 0; k < corners.size(); ++k)
    for (int t = 0; t < 20; ++t) dense.push_back(corners[k] + (corners[(k + 1) % 5] - corners[k]) * (t / 20.0));
  const std::vector<cv::Point2d> contour = simplify(dense, 9);
  const MatchResult r = match(f->model, contour);
  ASSERT_TRUE(r.found);
  std::vector<cv::Point2d> found;
  for (int p : r.points) found.push_back(contour[p]);
  for (double e : landmark_errors(f->model, found, f->vertices)) EXPECT_LT(e, 1e-9);
  // F within `near` of top_left: top_left goes too.
  Result<FoldedModel> g = folded_model(towel, observed, {{1, 0}, {30, 40}}, 2.0);
  ASSERT_TRUE(g.is_ok()) << g.message();
  for (int v = 0; v < g->model.vertices(); ++v) EXPECT_NE(g->model.vertex_name(v), "top_left");
  EXPECT_EQ(folded_model(towel, observed, {{30, 0}, {30, 1}}, 2.0).message(),
            "a fold's two ends must lie apart (more than `near`)");
  EXPECT_FALSE(folded_model(towel, {{0, 0}}, {{30, 0}, {30, 40}}, 2.0).is_ok());
}

TEST(GarmentEdgeGrasp, RotationsAreThoseTheBoundaryAllowsClosestToPerpendicularFirst) {
  const std::vector<cv::Point2d> square = {{0, 0}, {200, 0}, {200, 200}, {0, 200}};
  EdgeGraspSettings s;
  s.bite = 10;
  s.body_length = 60;
  s.body_width = 20;
  // The middle of the top edge: perpendicular is straight down the image (+y), pi/2.
  const auto edge = edge_grasps(square, {100, 0}, s);
  ASSERT_GT(edge.size(), 5u);
  EXPECT_NEAR(edge.front().approach_rad, kPi / 2, 1e-9);
  EXPECT_NEAR(edge.front().from_perpendicular_rad, 0, 1e-9);
  for (size_t i = 1; i < edge.size(); ++i) {
    EXPECT_GE(edge[i].from_perpendicular_rad, edge[i - 1].from_perpendicular_rad);
    EXPECT_LT(edge[i].from_perpendicular_rad, kPi / 2) << "a body along the edge would lie on the garment";
  }
  // A corner: along the inward bisector first, and a narrower fan than on an edge.
  const auto corner = edge_grasps(square, {0, 0}, s);
  ASSERT_FALSE(corner.empty());
  EXPECT_NEAR(corner.front().approach_rad, kPi / 4, 1e-9);
  EXPECT_GT(corner.size(), edge.size()) << "a convex corner leaves the body more room than a straight edge";
  // Inside the garment there is no edge to grasp.
  EXPECT_TRUE(edge_grasps(square, {100, 100}, s).empty());
  EXPECT_NEAR(perpendicular_approach(square, {200, 100}), kPi, 1e-12) << "the right edge: inward is -x";
}

TEST(GarmentDataset, ATruthFileThatDisagreesWithItsModelNamesTheFileAndLine) {
  const auto dir = std::filesystem::temp_directory_path() / "graspflow_garment_dataset";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "images");
  std::filesystem::create_directories(dir / "truth");
  std::ofstream(dir / "images" / "000000.png") << "not read here";
  const std::string truth = (dir / "truth" / "000000.yml").string();
  std::ofstream(truth) << "category: towel\ncm_per_px: 0.09\nlandmarks:\n"
                          "  - {name: top_left, x: 1, y: 1}\n  - {name: top_right, x: 9, y: 1}\n"
                          "  - {name: bottom_left, x: 9, y: 9}\n  - {name: bottom_right, x: 1, y: 9}\n"
                          "outline: [[1, 1], [9, 1], [9, 9], [1, 9]]\n";
  EXPECT_EQ(read_dataset(dir.string()).message(),
            truth + ":6: landmark 2 is 'bottom_left', the towel model's is 'bottom_right'");
  std::filesystem::remove(truth);
  EXPECT_EQ(read_dataset(dir.string()).message(),
            (dir / "images" / "000000.png").string() + ": has no truth file " + truth);
  // The shipped four images read, each with its category's landmarks.
  Result<std::vector<GarmentSample>> shipped = read_dataset(std::string(GRASPFLOW_SOURCE_DIR) + "/tests/data/spread_garments");
  ASSERT_TRUE(shipped.is_ok()) << shipped.message();
  ASSERT_EQ(shipped->size(), 4u);
  EXPECT_EQ((*shipped)[1].shape.category, "trousers");
  EXPECT_EQ((*shipped)[1].shape.landmarks.size(), 7u);
}

}  // namespace
}  // namespace graspflow::garment
