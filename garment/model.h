// Polygonal models of spread garments (source 003, section 4.2.1, Fig. 12 and 13).
//
// A model is a garment category's outline as a polygon of named vertices in clockwise order
// (as seen on the image, y down), with a normal distribution of the inner angle at each vertex
// and of each edge's length relative to the contour's perimeter. Vertices and edges that the
// garment's left-right and top-bottom symmetries make alike share one distribution: a towel has
// one angle and two lengths (its long and its short sides); a shirt's armpits share one angle.
// Which share is declared once, in `topology()`; the distributions are learned from outlines
// with known landmarks (`learn`) and written to a readable YAML file (models/garments.yaml).
//
//   Result<GarmentModels> models = GarmentModels::read("models/garments.yaml");
//   const GarmentModel& shirt = models->get("short_sleeved_shirt");
//   shirt.vertex_angle(3).mean   // the inner angle of the sleeve's top corner, radians
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/diagnostics.h"

namespace graspflow::garment {

/// A normal distribution, and the cost -log N(x; mean, variance) that the matching sums.
struct Normal {
  double mean = 0;
  double variance = 1;

  double neg_log(double x) const;
};

/// Which vertices and edges of a category share a distribution (source 003, Fig. 13).
struct Topology {
  std::string category;                 ///< towel, trousers, short_sleeved_shirt, long_sleeved_shirt
  std::vector<std::string> vertices;    ///< clockwise
  std::vector<int> angle_class;         ///< per vertex: which angle distribution
  std::vector<int> length_class;        ///< per edge m (vertex m to m+1): which length distribution
  int contour_points = 20;              ///< N: points the observed contour is simplified to (section 4.2.3)
};

/// The categories source 003 supports, in this order.
const std::vector<std::string>& categories();
/// The topology of a category; an error naming the known ones for any other.
Result<Topology> topology(const std::string& category);

/// A garment outline with its landmarks: what learning and evaluation read.
struct LabelledOutline {
  std::string category;
  std::vector<cv::Point2d> landmarks;  ///< one per model vertex, in the topology's order
  std::vector<cv::Point2d> outline;    ///< the whole contour, clockwise, densely sampled
};

class GarmentModel {
 public:
  GarmentModel(Topology topology, std::vector<Normal> angles, std::vector<Normal> lengths);

  const Topology& topology() const { return topology_; }
  const std::string& category() const { return topology_.category; }
  int vertices() const { return static_cast<int>(topology_.vertices.size()); }
  const std::string& vertex_name(int m) const { return topology_.vertices[m]; }
  /// The distribution of the inner angle at vertex m (radians).
  const Normal& vertex_angle(int m) const { return angles_[topology_.angle_class[m]]; }
  /// The distribution of edge m's length (vertex m to m+1) over the contour's perimeter.
  const Normal& edge_length(int m) const { return lengths_[topology_.length_class[m]]; }
  const std::vector<Normal>& angle_classes() const { return angles_; }
  const std::vector<Normal>& length_classes() const { return lengths_; }

  /// The cyclic shifts s of the vertices that leave every distribution in place (a towel's
  /// half turn): labellings the matching cannot tell apart. Always contains 0.
  std::vector<int> symmetries() const;

  /// A model whose vertices and distributions are given one per vertex and edge (a folded
  /// model, section 4.2.4): no sharing.
  static GarmentModel unshared(std::string category, std::vector<std::string> vertices, std::vector<Normal> angles,
                               std::vector<Normal> lengths, int contour_points);

 private:
  Topology topology_;
  std::vector<Normal> angles_, lengths_;
};

/// Learns a category's distributions from outlines of it: each angle class's mean and variance
/// over every vertex in it, each length class's over every edge in it, lengths relative to the
/// perimeter of the outline simplified to the model's N points (what the matching sees). A
/// variance is kept at least `min_sd`^2 (3 degrees, 0.5 % of the perimeter) so that a few alike
/// samples do not make a spike that a garment spread by hand a little differently misses.
/// An error when an outline has the wrong number of landmarks or there are fewer than two.
Result<GarmentModel> learn(const Topology& topology, const std::vector<LabelledOutline>& samples,
                           double min_angle_sd = 0.05, double min_length_sd = 0.005);

/// The models of several categories, read from and written to one YAML file.
class GarmentModels {
 public:
  static Result<GarmentModels> read(const std::string& path);
  Status write(const std::string& path, const std::string& comment) const;

  void add(GarmentModel model);
  const std::vector<GarmentModel>& all() const { return models_; }
  /// The model of a category, or nullptr.
  const GarmentModel* find(const std::string& category) const;

 private:
  std::vector<GarmentModel> models_;
};

}  // namespace graspflow::garment
