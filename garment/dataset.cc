#include "garment/dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

namespace graspflow::garment {

namespace fs = std::filesystem;

cv::Mat outline_mask(const LabelledOutline& shape, cv::Size size) {
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  std::vector<cv::Point> polygon;
  for (const cv::Point2d& p : shape.outline) polygon.emplace_back(cv::Point(p));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(255));
  return mask;
}

Status write_truth(const std::string& path, const GarmentSample& sample) {
  Result<Topology> t = topology(sample.shape.category);
  if (!t) return t.status();
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "category" << YAML::Value << sample.shape.category;
  out << YAML::Key << "cm_per_px" << YAML::Value << sample.cm_per_px;
  out << YAML::Key << "cloth" << YAML::Value << sample.cloth;
  out << YAML::Key << "landmarks" << YAML::Value << YAML::BeginSeq;
  for (size_t m = 0; m < sample.shape.landmarks.size(); ++m)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << t->vertices.at(m) << YAML::Key << "x"
        << YAML::Value << sample.shape.landmarks[m].x << YAML::Key << "y" << YAML::Value << sample.shape.landmarks[m].y
        << YAML::EndMap;
  out << YAML::EndSeq << YAML::Key << "outline" << YAML::Value << YAML::BeginSeq;
  for (const cv::Point2d& p : sample.shape.outline)
    out << YAML::Flow << std::vector<double>{std::round(p.x * 100) / 100, std::round(p.y * 100) / 100};
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream file(path);
  if (!file) return Status::error(path + ": cannot write it");
  file << out.c_str() << "\n";
  return file ? Status::ok() : Status::error(path + ": writing it failed");
}

namespace {

Result<GarmentSample> read_truth(const std::string& path) {
  GarmentSample s;
  s.truth = path;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    s.shape.category = root["category"].as<std::string>();
    Result<Topology> t = topology(s.shape.category);
    if (!t) return Status::error(path + ":" + std::to_string(root["category"].Mark().line + 1) + ": " + t.message());
    s.cm_per_px = root["cm_per_px"].as<double>();
    if (!(s.cm_per_px > 0)) return Status::error(path + ": cm_per_px must be positive");
    s.cloth = root["cloth"] ? root["cloth"].as<std::string>() : "";
    const YAML::Node landmarks = root["landmarks"];
    if (!landmarks || landmarks.size() != t->vertices.size())
      return Status::error(path + ": a " + s.shape.category + " has " + std::to_string(t->vertices.size()) +
                           " landmarks, the file " + std::to_string(landmarks ? landmarks.size() : 0));
    for (size_t m = 0; m < landmarks.size(); ++m) {
      const YAML::Node l = landmarks[m];
      if (l["name"].as<std::string>() != t->vertices[m])
        return Status::error(path + ":" + std::to_string(l.Mark().line + 1) + ": landmark " + std::to_string(m) +
                             " is '" + l["name"].as<std::string>() + "', the " + s.shape.category + " model's is '" +
                             t->vertices[m] + "'");
      s.shape.landmarks.emplace_back(l["x"].as<double>(), l["y"].as<double>());
    }
    for (const YAML::Node& p : root["outline"]) {
      const auto xy = p.as<std::vector<double>>();
      if (xy.size() != 2) return Status::error(path + ":" + std::to_string(p.Mark().line + 1) + ": an outline point is [x, y]");
      s.shape.outline.emplace_back(xy[0], xy[1]);
    }
    if (s.shape.outline.size() < t->vertices.size()) return Status::error(path + ": the outline has too few points");
  } catch (const YAML::BadFile&) {
    return Status::error(path + ": cannot read it");
  } catch (const YAML::Exception& e) {
    return Status::error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return s;
}

}  // namespace

Result<std::vector<GarmentSample>> read_dataset(const std::string& dir) {
  const fs::path images = fs::path(dir) / "images", truth = fs::path(dir) / "truth";
  std::error_code ec;
  if (!fs::is_directory(images, ec)) return Status::error(images.string() + ": no such folder (not a garment data set)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(images, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return Status::error(images.string() + ": no images in it");
  std::vector<GarmentSample> out;
  for (const fs::path& image : files) {
    const fs::path t = truth / (image.stem().string() + ".yml");
    if (!fs::exists(t, ec)) return Status::error(image.string() + ": has no truth file " + t.string());
    auto sample = read_truth(t.string());
    if (!sample) return sample.status();
    sample->image = image.string();
    out.push_back(std::move(*sample));
  }
  return out;
}

}  // namespace graspflow::garment
