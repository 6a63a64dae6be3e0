#include "mixed/pile.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

namespace graspflow::mixed {

namespace fs = std::filesystem;

const char* to_string(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::box: return "box";
    case ObjectKind::can: return "can";
    case ObjectKind::bottle: return "bottle";
    case ObjectKind::cup: return "cup";
  }
  return "?";
}

bool parse_object_kind(const std::string& text, ObjectKind& kind) {
  for (int k = 0; k < kObjectKinds; ++k)
    if (text == to_string(static_cast<ObjectKind>(k))) return kind = static_cast<ObjectKind>(k), true;
  return false;
}

const std::vector<std::string>& splits() {
  static const std::vector<std::string> names{"train", "val", "test"};
  return names;
}

namespace {
double rounded(double v, double unit) { return std::round(v / unit) * unit; }
}  // namespace

Status write_truth(const std::string& path, const PileTruth& truth) {
  YAML::Emitter out;
  out.SetDoublePrecision(7);
  out << YAML::BeginMap << YAML::Key << "towels" << YAML::Value << truth.towels;
  out << YAML::Key << "table_distance_m" << YAML::Value << rounded(truth.table_distance_m, 1e-4);
  out << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const PileObject& o : truth.objects) {
    out << YAML::BeginMap << YAML::Key << "kind" << YAML::Value << to_string(o.kind);
    // The box in the project's form (docs/mixed-piles.md): centre and sides in px, angle in degrees.
    out << YAML::Key << "box" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value
        << rounded(o.box.x, 0.01) << YAML::Key << "y" << YAML::Value << rounded(o.box.y, 0.01) << YAML::Key << "w"
        << YAML::Value << rounded(o.box.w, 0.01) << YAML::Key << "h" << YAML::Value << rounded(o.box.h, 0.01)
        << YAML::Key << "angle_deg" << YAML::Value << rounded(o.box.theta * 180 / CV_PI, 0.01) << YAML::EndMap;
    out << YAML::Key << "pixels" << YAML::Value << o.pixels << YAML::Key << "visible_pixels" << YAML::Value
        << o.visible_pixels << YAML::Key << "hidden" << YAML::Value << rounded(o.hidden, 1e-4) << YAML::Key << "in_view"
        << YAML::Value << o.in_view;
    out << YAML::Key << "position_m" << YAML::Value << YAML::Flow
        << std::vector<double>{rounded(o.position[0], 1e-5), rounded(o.position[1], 1e-5), rounded(o.position[2], 1e-5)};
    out << YAML::Key << "quaternion_xyzw" << YAML::Value << YAML::Flow
        << std::vector<double>{rounded(o.quaternion[0], 1e-6), rounded(o.quaternion[1], 1e-6),
                               rounded(o.quaternion[2], 1e-6), rounded(o.quaternion[3], 1e-6)};
    out << YAML::Key << "size_m" << YAML::Value << YAML::Flow
        << std::vector<double>{rounded(o.size_m[0], 1e-5), rounded(o.size_m[1], 1e-5), rounded(o.size_m[2], 1e-5)};
    out << YAML::Key << "colour_bgr" << YAML::Value << YAML::Flow
        << std::vector<int>{o.colour[0], o.colour[1], o.colour[2]};
    out << YAML::Key << "towel_coloured" << YAML::Value << o.towel_coloured << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream file(path);
  if (!file) return Status::error(path + ": cannot write it");
  file << out.c_str() << "\n";
  return file ? Status::ok() : Status::error(path + ": writing it failed");
}

Result<PileTruth> read_truth(const std::string& path) {
  PileTruth t;
  YAML::Node at;  // the node being read, for the line of an error
  try {
    const YAML::Node root = YAML::LoadFile(path);
    at.reset(root);  // reset, not =: a Node assigned to takes the other's content
    t.towels = root["towels"].as<int>();
    t.table_distance_m = root["table_distance_m"].as<double>();
    for (const YAML::Node& o : root["objects"]) {
      at.reset(o);
      PileObject p;
      if (!parse_object_kind(o["kind"].as<std::string>(), p.kind))
        return Status::error(path + ":" + std::to_string(o["kind"].Mark().line + 1) + ": kind '" +
                             o["kind"].as<std::string>() + "' is none of box, can, bottle, cup");
      const YAML::Node b = o["box"];
      at.reset(b);
      p.box = {b["x"].as<double>(), b["y"].as<double>(), b["w"].as<double>(), b["h"].as<double>(),
               b["angle_deg"].as<double>() * CV_PI / 180};
      if (!(p.box.w > 0 && p.box.h > 0))
        return Status::error(path + ":" + std::to_string(b.Mark().line + 1) + ": a box's sides must be positive");
      at.reset(o);
      p.pixels = o["pixels"].as<int>();
      p.visible_pixels = o["visible_pixels"].as<int>();
      p.hidden = o["hidden"].as<double>();
      p.in_view = o["in_view"].as<bool>();
      const auto v = o["position_m"].as<std::vector<double>>();
      const auto q = o["quaternion_xyzw"].as<std::vector<double>>();
      const auto s = o["size_m"].as<std::vector<double>>();
      const auto c = o["colour_bgr"].as<std::vector<int>>();
      if (v.size() != 3 || q.size() != 4 || s.size() != 3 || c.size() != 3)
        return Status::error(path + ":" + std::to_string(o.Mark().line + 1) +
                             ": position_m, size_m and colour_bgr take 3 numbers, quaternion_xyzw 4");
      p.position = {v[0], v[1], v[2]};
      p.quaternion = {q[0], q[1], q[2], q[3]};
      p.size_m = {s[0], s[1], s[2]};
      p.colour = cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
      p.towel_coloured = o["towel_coloured"].as<bool>();
      t.objects.push_back(p);
    }
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? (at ? at.Mark().line + 1 : 0) : e.mark.line + 1;
    return Status::error(path + ":" + std::to_string(line) + ": " + e.msg);
  }
  return t;
}

Status read_images(const PileSample& s, cv::Mat& bgr, cv::Mat& depth_m) {
  bgr = cv::imread(s.color, cv::IMREAD_COLOR);
  if (bgr.empty()) return Status::error(s.color + ": cannot read it as an image");
  const cv::Mat depth_mm = cv::imread(s.depth, cv::IMREAD_UNCHANGED);
  if (depth_mm.type() != CV_16U || depth_mm.size() != bgr.size())
    return Status::error(s.depth + ": not a 16-bit depth image of the colour image's size");
  depth_mm.convertTo(depth_m, CV_32F, 0.001);
  return Status::ok();
}

Result<std::vector<PileSample>> read_split(const std::string& dir, const std::string& split) {
  const fs::path root = fs::path(dir) / split;
  if (!fs::is_directory(root / "color"))
    return Status::error(root.string() + ": no color/ folder: not a split of a mixed-pile data set (graspflow synth "
                         "--scene mixed)");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(root / "color"))
    if (entry.path().extension() == ".png") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  std::vector<PileSample> samples;
  for (const std::string& name : names) {
    PileSample s;
    s.color = (root / "color" / (name + ".png")).string();
    s.depth = (root / "depth" / (name + ".png")).string();
    s.labels = (root / "labels" / (name + ".png")).string();
    s.truth_file = (root / "truth" / (name + ".yml")).string();
    for (const std::string* f : {&s.depth, &s.truth_file})
      if (!fs::exists(*f)) return Status::error(*f + ": missing (the colour image " + s.color + " has none)");
    Result<PileTruth> t = read_truth(s.truth_file);
    if (!t) return t.status();
    s.truth = std::move(*t);
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace graspflow::mixed
