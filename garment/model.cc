#include "garment/model.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "garment/contour.h"

namespace graspflow::garment {

double Normal::neg_log(double x) const {
  const double d = x - mean;
  return 0.5 * std::log(2 * CV_PI * variance) + d * d / (2 * variance);
}

namespace {

// The four categories of source 003 (Fig. 12), each declared once: the vertices clockwise on
// the image, which angle distribution each vertex has and which length distribution each edge
// (vertex m to m+1) has. The classes follow the garment's symmetries (Fig. 13): left and right
// alike, and a towel's or a sleeve end's two corners alike.
const std::vector<Topology>& topologies() {
  static const std::vector<Topology> all = {
      {"towel",
       {"top_left", "top_right", "bottom_right", "bottom_left"},
       {0, 0, 0, 0},
       {0, 1, 0, 1},  // top and bottom alike, the two sides alike
       10},
      {"trousers",
       {"left_waist", "right_waist", "right_leg_outer", "right_leg_inner", "crotch", "left_leg_inner",
        "left_leg_outer"},
       {0, 0, 1, 2, 3, 2, 1},
       {0, 1, 2, 3, 3, 2, 1},  // waist, outer side, leg's end, inner side
       14},
      {"short_sleeved_shirt",
       {"bottom_left", "left_armpit", "left_sleeve_bottom", "left_sleeve_top", "left_shoulder", "right_shoulder",
        "right_sleeve_top", "right_sleeve_bottom", "right_armpit", "bottom_right"},
       {0, 1, 2, 2, 3, 3, 2, 2, 1, 0},        // alpha..delta of Fig. 13: bottom, armpit, sleeve end, shoulder
       {0, 1, 2, 3, 4, 3, 2, 1, 0, 5},        // a..f: side, sleeve under, sleeve end, sleeve top, shoulders, bottom
       20},
      {"long_sleeved_shirt",
       {"bottom_left", "left_armpit", "left_sleeve_bottom", "left_sleeve_top", "left_shoulder", "right_shoulder",
        "right_sleeve_top", "right_sleeve_bottom", "right_armpit", "bottom_right"},
       {0, 1, 2, 2, 3, 3, 2, 2, 1, 0},
       {0, 1, 2, 3, 4, 3, 2, 1, 0, 5},
       20},
  };
  return all;
}

int classes(const std::vector<int>& c) { return c.empty() ? 0 : *std::max_element(c.begin(), c.end()) + 1; }

}  // namespace

const std::vector<std::string>& categories() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Topology& t : topologies()) out.push_back(t.category);
    return out;
  }();
  return names;
}

Result<Topology> topology(const std::string& category) {
  for (const Topology& t : topologies())
    if (t.category == category) return t;
  std::string known;
  for (const std::string& c : categories()) known += (known.empty() ? "" : ", ") + c;
  return Status::error("unknown garment category '" + category + "' (known: " + known + ")");
}

GarmentModel::GarmentModel(Topology topology, std::vector<Normal> angles, std::vector<Normal> lengths)
    : topology_(std::move(topology)), angles_(std::move(angles)), lengths_(std::move(lengths)) {}

std::vector<int> GarmentModel::symmetries() const {
  std::vector<int> out;
  const int m = vertices();
  for (int s = 0; s < m; ++s) {
    bool same = true;
    for (int v = 0; v < m && same; ++v)
      same = topology_.angle_class[(v + s) % m] == topology_.angle_class[v] &&
             topology_.length_class[(v + s) % m] == topology_.length_class[v];
    if (same) out.push_back(s);
  }
  return out;
}

GarmentModel GarmentModel::unshared(std::string category, std::vector<std::string> vertices,
                                    std::vector<Normal> angles, std::vector<Normal> lengths, int contour_points) {
  Topology t;
  t.category = std::move(category);
  t.vertices = std::move(vertices);
  t.contour_points = contour_points;
  for (size_t i = 0; i < t.vertices.size(); ++i) {
    t.angle_class.push_back(static_cast<int>(i));
    t.length_class.push_back(static_cast<int>(i));
  }
  return GarmentModel(std::move(t), std::move(angles), std::move(lengths));
}

Result<GarmentModel> learn(const Topology& topology, const std::vector<LabelledOutline>& samples, double min_angle_sd,
                           double min_length_sd) {
  const size_t m = topology.vertices.size();
  std::vector<std::vector<double>> angle_values(classes(topology.angle_class)),
      length_values(classes(topology.length_class));
  int used = 0;
  for (size_t s = 0; s < samples.size(); ++s) {
    const LabelledOutline& o = samples[s];
    if (o.category != topology.category) continue;
    if (o.landmarks.size() != m)
      return Status::error("a " + topology.category + " outline (sample " + std::to_string(s) + ") has " +
                           std::to_string(o.landmarks.size()) + " landmarks, its model " + std::to_string(m));
    const double p = perimeter(simplify(o.outline, topology.contour_points));
    if (!(p > 0)) return Status::error("a " + topology.category + " outline (sample " + std::to_string(s) + ") is empty");
    for (size_t v = 0; v < m; ++v) {
      const cv::Point2d a = o.landmarks[(v + m - 1) % m], b = o.landmarks[v], c = o.landmarks[(v + 1) % m];
      angle_values[topology.angle_class[v]].push_back(inner_angle(a, b, c));
      length_values[topology.length_class[v]].push_back(cv::norm(c - b) / p);
    }
    ++used;
  }
  if (used < 2)
    return Status::error("learning the " + topology.category + " model needs at least two outlines of it, got " +
                         std::to_string(used));
  auto fit = [](const std::vector<double>& xs, double min_sd) {
    double mean = 0;
    for (double x : xs) mean += x;
    mean /= static_cast<double>(xs.size());
    double var = 0;
    for (double x : xs) var += (x - mean) * (x - mean);
    var /= static_cast<double>(xs.size() - 1);
    return Normal{mean, std::max(var, min_sd * min_sd)};
  };
  std::vector<Normal> angles, lengths;
  for (const auto& xs : angle_values) angles.push_back(fit(xs, min_angle_sd));
  for (const auto& xs : length_values) lengths.push_back(fit(xs, min_length_sd));
  return GarmentModel(topology, std::move(angles), std::move(lengths));
}

void GarmentModels::add(GarmentModel model) {
  for (GarmentModel& m : models_)
    if (m.category() == model.category()) {
      m = std::move(model);
      return;
    }
  models_.push_back(std::move(model));
}

const GarmentModel* GarmentModels::find(const std::string& category) const {
  for (const GarmentModel& m : models_)
    if (m.category() == category) return &m;
  return nullptr;
}

Status GarmentModels::write(const std::string& path, const std::string& comment) const {
  YAML::Emitter out;
  out.SetDoublePrecision(6);
  out << YAML::Comment(comment) << YAML::BeginMap << YAML::Key << "models" << YAML::Value << YAML::BeginSeq;
  for (const GarmentModel& m : models_) {
    out << YAML::BeginMap << YAML::Key << "category" << YAML::Value << m.category();
    out << YAML::Key << "contour_points" << YAML::Value << m.topology().contour_points;
    out << YAML::Key << "vertices" << YAML::Value << YAML::Flow << m.topology().vertices;
    out << YAML::Key << "angle_class" << YAML::Value << YAML::Flow << m.topology().angle_class;
    out << YAML::Key << "length_class" << YAML::Value << YAML::Flow << m.topology().length_class;
    out << YAML::Key << "angles" << YAML::Comment("inner angle, radians: mean, standard deviation") << YAML::Value
        << YAML::BeginSeq;
    for (const Normal& n : m.angle_classes())
      out << YAML::Flow << std::vector<double>{n.mean, std::sqrt(n.variance)};
    out << YAML::EndSeq;
    out << YAML::Key << "lengths" << YAML::Comment("edge over perimeter: mean, standard deviation") << YAML::Value
        << YAML::BeginSeq;
    for (const Normal& n : m.length_classes())
      out << YAML::Flow << std::vector<double>{n.mean, std::sqrt(n.variance)};
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream file(path);
  if (!file) return Status::error(path + ": cannot write it");
  file << out.c_str() << "\n";
  return file ? Status::ok() : Status::error(path + ": writing it failed");
}

Result<GarmentModels> GarmentModels::read(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return Status::error(path + ": cannot read it");
  } catch (const YAML::Exception& e) {
    return Status::error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  GarmentModels out;
  if (!root["models"] || !root["models"].IsSequence()) return Status::error(path + ": no 'models' list");
  for (const YAML::Node& node : root["models"]) {
    const int line = node.Mark().line + 1;
    const std::string where = path + ":" + std::to_string(line);
    try {
      Result<Topology> t = topology(node["category"].as<std::string>());
      if (!t) return Status::error(where + ": " + t.message());
      // The file repeats the topology so that a reader sees it; it must agree with the code's.
      if (node["vertices"].as<std::vector<std::string>>() != t->vertices ||
          node["angle_class"].as<std::vector<int>>() != t->angle_class ||
          node["length_class"].as<std::vector<int>>() != t->length_class)
        return Status::error(where + ": the " + t->category + " model's vertices or classes differ from graspflow's");
      t->contour_points = node["contour_points"].as<int>();
      if (t->contour_points < static_cast<int>(t->vertices.size()))
        return Status::error(where + ": contour_points " + std::to_string(t->contour_points) + " is fewer than the " +
                             std::to_string(t->vertices.size()) + " vertices");
      auto normals = [&](const char* key, int expected) -> Result<std::vector<Normal>> {
        std::vector<Normal> v;
        for (const YAML::Node& n : node[key]) {
          const auto pair = n.as<std::vector<double>>();
          if (pair.size() != 2 || !(pair[1] > 0))
            return Status::error(path + ":" + std::to_string(n.Mark().line + 1) + ": " + key +
                                 ": each entry is [mean, standard deviation > 0]");
          v.push_back({pair[0], pair[1] * pair[1]});
        }
        if (static_cast<int>(v.size()) != expected)
          return Status::error(where + ": " + key + ": " + std::to_string(v.size()) + " entries, the " + t->category +
                               " model has " + std::to_string(expected) + " classes");
        return v;
      };
      auto angles = normals("angles", classes(t->angle_class));
      if (!angles) return angles.status();
      auto lengths = normals("lengths", classes(t->length_class));
      if (!lengths) return lengths.status();
      out.add(GarmentModel(*t, *angles, *lengths));
    } catch (const YAML::Exception& e) {
      return Status::error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
  }
  if (out.models_.empty()) return Status::error(path + ": no model in it");
  return out;
}

}  // namespace graspflow::garment
