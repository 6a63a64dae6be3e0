#include "world/messages.h"

#include <algorithm>
#include <cctype>

#include <opencv2/imgcodecs.hpp>

#include "bus/bus.h"

namespace graspflow::world {

graspflow_msgs::world_truth_t to_message(const CellTruth& truth, const std::string& scene, int64_t boot_id,
                                         int64_t frame) {
  graspflow_msgs::world_truth_t m;
  m.boot_id = boot_id;
  m.frame = frame;
  m.simulated_s = truth.simulated_s;
  m.scene = scene;
  for (const TowelTruth& t : truth.towels) {
    graspflow_msgs::towel_truth_t o;
    o.width_m = t.width_m;
    o.length_m = t.length_m;
    o.nx = t.mesh.corner_nodes[1] + 1;
    o.ny = o.nx > 0 ? static_cast<int32_t>(t.mesh.positions.size()) / o.nx : 0;
    for (const cv::Vec3d& p : t.mesh.positions)
      o.nodes.push_back({static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    o.num_nodes = static_cast<int32_t>(o.nodes.size());
    for (int k = 0; k < 4; ++k) {
      const cv::Vec3d& c = t.mesh.positions[static_cast<size_t>(t.mesh.corner_nodes[static_cast<size_t>(k)])];
      for (int i = 0; i < 3; ++i) o.corners[k][i] = c[i];
      o.held_by[k] = t.held_by[static_cast<size_t>(k)];
    }
    m.towels.push_back(std::move(o));
  }
  m.num_towels = static_cast<int32_t>(m.towels.size());
  for (const GripperTruth& g : truth.grippers) {
    graspflow_msgs::gripper_truth_t o;
    o.name = g.name;
    for (int i = 0; i < 3; ++i) o.position[i] = g.tool.position[i], o.rpy[i] = g.tool.rpy[i];
    o.opening_m = g.opening_m;
    o.closed = g.closed;
    o.slipping = g.slipping;
    o.slid_m = g.slid_m;
    for (const NodeRef& n : g.held) {
      o.held_towel.push_back(n.towel);
      o.held_node.push_back(n.node);
    }
    o.num_held = static_cast<int32_t>(o.held_node.size());
    m.grippers.push_back(std::move(o));
  }
  m.num_grippers = static_cast<int32_t>(m.grippers.size());
  return m;
}

graspflow_msgs::image_t to_image_message(const cv::Mat& bgr, int64_t frame, const std::string& sender,
                                         const std::string& encoding, const graspflow_msgs::provenance_t& provenance) {
  graspflow_msgs::image_t m;
  m.header.seq = frame;
  m.header.utime = bus::now_utime();
  m.header.sender = sender;
  m.header.provenance = provenance;
  m.width = bgr.cols;
  m.height = bgr.rows;
  m.encoding = encoding;
  if (encoding == "bgr8" || encoding == "mono16") {  // raw rows; mono16 little-endian, as ROS's 16UC1
    const cv::Mat rows = bgr.isContinuous() ? bgr : bgr.clone();
    m.data.assign(rows.data, rows.data + rows.total() * rows.elemSize());
  } else {
    std::vector<int> settings;
    if (encoding == "jpeg") settings = {cv::IMWRITE_JPEG_QUALITY, 95};
    cv::imencode(encoding == "png" ? ".png" : ".jpg", bgr, m.data, settings);
  }
  m.size = static_cast<int32_t>(m.data.size());
  return m;
}

std::string image_channel(const std::string& prefix, const std::string& camera, const std::string& eye) {
  std::string name = prefix + "_" + camera + (eye.empty() ? "" : "_" + eye);
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::toupper(c); });
  return name;
}

}  // namespace graspflow::world
