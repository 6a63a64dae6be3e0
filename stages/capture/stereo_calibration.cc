#include "stages/capture/stereo_calibration.h"

#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

namespace graspflow::vision {

namespace {

/// The rig once rectified, from its focal length and the right camera's offset in P2.
Status finish(const std::string& path, const cv::Mat& P1, const cv::Mat& P2, StereoRig& rig) {
  rig.focal_px = P1.at<double>(0, 0);
  rig.cx = P1.at<double>(0, 2);
  rig.cy = P1.at<double>(1, 2);
  rig.baseline_m = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  if (!(rig.focal_px > 0) || !(rig.baseline_m > 0))
    return Status::error(path + ": the focal length and baseline must be positive (left camera first)");
  rig.set_q_from_geometry();
  return Status::ok();
}

/// Rectifies a raw pair: the maps and the rectified rig.
Status rectify(const std::string& path, const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2,
               const cv::Mat& R, const cv::Mat& T, StereoRig& rig, cv::Mat maps[4]) {
  cv::Mat R1, R2, P1, P2, Q;
  try {
    cv::stereoRectify(K1, D1, K2, D2, rig.size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
    cv::initUndistortRectifyMap(K1, D1, R1, P1, rig.size, CV_32FC1, maps[0], maps[1]);
    cv::initUndistortRectifyMap(K2, D2, R2, P2, rig.size, CV_32FC1, maps[2], maps[3]);
  } catch (const cv::Exception& e) {
    return Status::error(path + ": the calibration cannot be rectified: " + e.msg);
  }
  return finish(path, P1, P2, rig);
}

Status read_opencv(const std::string& path, StereoRig& rig, cv::Mat maps[4]) {
  cv::FileStorage fs_in;
  try {
    if (!fs_in.open(path, cv::FileStorage::READ)) return Status::error(path + ": cannot open the calibration");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": not an OpenCV FileStorage file: " + e.msg);
  }
  const auto mat = [&](const char* key, int rows, int cols, cv::Mat& out) -> Status {
    fs_in[key] >> out;
    if (out.empty()) return Status::error(path + ": missing '" + key + "'");
    if (out.rows != rows || out.cols != cols)
      return Status::error(path + ": '" + key + "' must be " + std::to_string(rows) + "x" + std::to_string(cols) +
                           ", is " + std::to_string(out.rows) + "x" + std::to_string(out.cols));
    out.convertTo(out, CV_64F);
    if (!cv::checkRange(out)) return Status::error(path + ": '" + key + "' has a non-finite value");
    return Status::ok();
  };
  int width = 0, height = 0;
  fs_in["image_width"] >> width;
  fs_in["image_height"] >> height;
  if (width <= 0 || height <= 0) return Status::error(path + ": missing or bad 'image_width' / 'image_height'");
  rig.size = cv::Size(width, height);

  if (!fs_in["P1"].empty()) {
    // Already rectified: the geometry follows from the projection matrices.
    cv::Mat P1, P2;
    for (auto [key, m] : {std::pair{"P1", &P1}, std::pair{"P2", &P2}})
      if (Status s = mat(key, 3, 4, *m); !s.is_ok()) return s;
    for (int i = 0; i < 4; ++i) maps[i].release();
    return finish(path, P1, P2, rig);
  }
  cv::Mat K1, D1, K2, D2, R, T;
  for (auto [key, m, rows, cols] : {std::tuple{"K1", &K1, 3, 3}, std::tuple{"K2", &K2, 3, 3},
                                    std::tuple{"R", &R, 3, 3}, std::tuple{"T", &T, 3, 1}})
    if (Status s = mat(key, rows, cols, *m); !s.is_ok()) return s;
  for (auto [key, m] : {std::pair{"D1", &D1}, std::pair{"D2", &D2}}) {
    fs_in[key] >> *m;
    if (m->empty()) return Status::error(path + ": missing '" + key + "'");
    m->convertTo(*m, CV_64F);
  }
  return rectify(path, K1, D1, K2, D2, R, T, rig, maps);
}

/// A ZED factory calibration: an INI file of sections of key=value lines.
Status read_zed(const std::string& path, cv::Size size, StereoRig& rig, cv::Mat maps[4]) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot open the calibration");
  std::map<std::string, std::map<std::string, double>> ini;
  std::string section, line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) return Status::error(path + ":" + std::to_string(number) + ": expected KEY=VALUE");
    try {
      ini[section][line.substr(0, eq)] = std::stod(line.substr(eq + 1));
    } catch (const std::exception&) {
      return Status::error(path + ":" + std::to_string(number) + ": '" + line.substr(eq + 1) + "' is not a number");
    }
  }
  static const std::map<std::pair<int, int>, std::string> resolutions = {
      {{2208, 1242}, "2K"}, {{1920, 1080}, "FHD"}, {{1920, 1200}, "FHD1200"},
      {{1280, 720}, "HD"},  {{960, 600}, "SVGA"},  {{672, 376}, "VGA"}};
  if (size.empty()) return Status::error(path + ": a ZED calibration needs the image size to pick its resolution");
  const auto res = resolutions.find({size.width, size.height});
  if (res == resolutions.end())
    return Status::error(path + ": no ZED resolution is " + std::to_string(size.width) + "x" +
                         std::to_string(size.height) + " (2K 2208x1242, FHD 1920x1080, FHD1200 1920x1200, HD 1280x720, "
                         "SVGA 960x600, VGA 672x376)");
  const std::string& r = res->second;
  std::string missing;
  auto value = [&](const std::string& sec, const std::string& key, double fallback = NAN) {
    auto s = ini.find(sec);
    if (s != ini.end())
      if (auto k = s->second.find(key); k != s->second.end()) return k->second;
    if (std::isnan(fallback) && missing.empty()) missing = "[" + sec + "] " + key;
    return std::isnan(fallback) ? 0.0 : fallback;
  };
  auto camera = [&](const std::string& sec, cv::Mat& K, cv::Mat& D) {
    K = (cv::Mat_<double>(3, 3) << value(sec, "fx"), 0, value(sec, "cx"), 0, value(sec, "fy"), value(sec, "cy"), 0, 0, 1);
    D = (cv::Mat_<double>(1, 5) << value(sec, "k1", 0), value(sec, "k2", 0), value(sec, "p1", 0), value(sec, "p2", 0),
         value(sec, "k3", 0));
  };
  cv::Mat K1, D1, K2, D2;
  camera("LEFT_CAM_" + r, K1, D1);
  camera("RIGHT_CAM_" + r, K2, D2);
  const double baseline_mm = value("STEREO", "Baseline");
  const cv::Mat rotation = (cv::Mat_<double>(3, 1) << value("STEREO", "RX_" + r, 0), value("STEREO", "CV_" + r, 0),
                            value("STEREO", "RZ_" + r, 0));
  if (!missing.empty()) return Status::error(path + ": missing " + missing);
  cv::Mat R;
  cv::Rodrigues(rotation, R);
  // The right camera's offset from the left, in metres: ZED gives the baseline as a length.
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -baseline_mm / 1000, value("STEREO", "TY", 0) / 1000,
                     value("STEREO", "TZ", 0) / 1000);
  rig.size = size;
  return rectify(path, K1, D1, K2, D2, R, T, rig, maps);
}

}  // namespace

Status read_camera_info(const std::string& path, CameraInfo& cam) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return Status::error(path + ": no such file (a ROS camera_info)");
  } catch (const YAML::Exception& e) {
    return Status::error(path + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  auto matrix = [&](const std::vector<const char*>& keys, int rows, int cols, cv::Mat& out) -> Status {
    for (const char* key : keys) {
      YAML::Node n = root[key];
      if (!n) continue;
      if (n.IsMap()) n = n["data"];  // camera_calibration's {rows, cols, data}
      if (!n.IsSequence() || static_cast<int>(n.size()) < rows * cols)
        return Status::error(path + ": '" + key + "' needs " + std::to_string(rows * cols) + " numbers");
      out.create(rows, cols, CV_64F);
      for (int i = 0; i < rows * cols; ++i) out.at<double>(i / cols, i % cols) = n[i].as<double>();
      return Status::ok();
    }
    return Status::error(path + ": missing '" + std::string(keys.front()) + "'");
  };
  try {
    if (Status s = matrix({"camera_matrix", "K", "k"}, 3, 3, cam.K); !s.is_ok()) return s;
    const bool has_r = root["rectification_matrix"] || root["R"] || root["r"];
    const bool has_p = root["projection_matrix"] || root["P"] || root["p"];
    if (Status s = has_r ? matrix({"rectification_matrix", "R", "r"}, 3, 3, cam.R) : Status::ok(); !s.is_ok()) return s;
    if (Status s = has_p ? matrix({"projection_matrix", "P", "p"}, 3, 4, cam.P) : Status::ok(); !s.is_ok()) return s;
    if (!has_r) cam.R = cv::Mat::eye(3, 3, CV_64F);
    if (!has_p) cv::hconcat(cam.K, cv::Mat::zeros(3, 1, CV_64F), cam.P);
    YAML::Node d = root["distortion_coefficients"] ? root["distortion_coefficients"]["data"]
                                                   : (root["D"] ? root["D"] : root["d"]);
    cam.D = cv::Mat::zeros(1, 5, CV_64F);
    if (d && d.IsSequence()) {
      cam.D = cv::Mat(1, static_cast<int>(d.size()), CV_64F);
      for (size_t i = 0; i < d.size(); ++i) cam.D.at<double>(0, static_cast<int>(i)) = d[i].as<double>();
    }
    const YAML::Node w = root["image_width"] ? root["image_width"] : root["width"];
    const YAML::Node h = root["image_height"] ? root["image_height"] : root["height"];
    if (!w || !h) return Status::error(path + ": missing 'image_width' / 'image_height' (or width / height)");
    cam.size = cv::Size(w.as<int>(), h.as<int>());
  } catch (const YAML::Exception& e) {
    return Status::error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return Status::ok();
}

namespace {

Status read_ros_pair(const std::string& left_path, const std::string& right_path, StereoRig& rig, cv::Mat maps[4]) {
  CameraInfo left, right;
  if (Status s = read_camera_info(left_path, left); !s.is_ok()) return s;
  if (Status s = read_camera_info(right_path, right); !s.is_ok()) return s;
  if (left.size != right.size) return Status::error(right_path + ": its image size differs from " + left_path + "'s");
  rig.size = left.size;
  try {
    // Each camera to the common rectified frame by its own R, onto its own P, as ROS's
    // image_proc does.
    cv::initUndistortRectifyMap(left.K, left.D, left.R, left.P(cv::Rect(0, 0, 3, 3)), rig.size, CV_32FC1, maps[0], maps[1]);
    cv::initUndistortRectifyMap(right.K, right.D, right.R, right.P(cv::Rect(0, 0, 3, 3)), rig.size, CV_32FC1, maps[2],
                                maps[3]);
  } catch (const cv::Exception& e) {
    return Status::error(left_path + ": the calibration cannot be rectified: " + e.msg);
  }
  return finish(right_path, left.P, right.P, rig);
}

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

}  // namespace

void rectify_pair(const cv::Mat maps[4], cv::Mat& left, cv::Mat& right) {
  if (maps[0].empty()) return;
  cv::Mat l, r;
  cv::remap(left, l, maps[0], maps[1], cv::INTER_LINEAR);
  cv::remap(right, r, maps[2], maps[3], cv::INTER_LINEAR);
  left = l;
  right = r;
}

Status read_stereo_calibration(const std::string& path, cv::Size image_size, StereoRig& rig, cv::Mat maps[4]) {
  if (const auto comma = path.find(','); comma != std::string::npos)
    return read_ros_pair(path.substr(0, comma), path.substr(comma + 1), rig, maps);
  if (ends_with(path, ".conf")) return read_zed(path, image_size, rig, maps);
  // A cut-short or malformed matrix makes OpenCV's reader assert; say which file it was.
  try {
    return read_opencv(path, rig, maps);
  } catch (const cv::Exception& e) {
    return Status::error(path + ": a value OpenCV cannot read (a matrix cut short?): " + e.err);
  }
}

}  // namespace graspflow::vision
