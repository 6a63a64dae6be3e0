#include "stages/lcm_codec.h"

#include "tactile/message.h"

#include <cmath>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "bus/bus.h"

namespace graspflow::vision {

namespace {

template <class Msg>
std::vector<uint8_t> encoded(const Msg& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

void put2(float out[2], cv::Point2f p) {
  out[0] = p.x;
  out[1] = p.y;
}

void put3(double out[3], const cv::Vec3d& v) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

graspflow_msgs::corner2d_t to_message(const Corner2D& c) {
  graspflow_msgs::corner2d_t m;
  put2(m.tip, c.tip);
  put2(m.ray_a, c.ray_a);
  put2(m.ray_b, c.ray_b);
  m.side_a_px = c.side_a;
  m.side_b_px = c.side_b;
  m.size_px = c.size;
  m.inliers = c.inliers;
  return m;
}

}  // namespace

graspflow_msgs::header_t make_header(uint64_t seq, const std::string& sender, const Provenance& provenance) {
  graspflow_msgs::header_t h;
  h.seq = static_cast<int64_t>(seq);
  h.utime = bus::now_utime();
  h.sender = sender;
  h.provenance = bus::to_message(provenance);
  return h;
}

graspflow_msgs::corners2d_t to_message(const Corners2D& corners, const graspflow_msgs::header_t& header) {
  graspflow_msgs::corners2d_t m;
  m.header = header;
  for (const auto& c : corners) m.corners.push_back(to_message(c));
  m.num_corners = static_cast<int32_t>(m.corners.size());
  return m;
}

graspflow_msgs::corners3d_t to_message(const Corners3D& corners, const graspflow_msgs::header_t& header) {
  graspflow_msgs::corners3d_t m;
  m.header = header;
  for (const auto& c : corners) {
    graspflow_msgs::corner3d_t o;
    o.image = to_message(c.image);
    put3(o.tip, c.tip);
    put3(o.ray_a, c.ray_a);
    put3(o.ray_b, c.ray_b);
    put3(o.normal, c.normal);
    o.accepted = c.accepted;
    o.rejected_because = c.rejected_because;
    m.corners.push_back(o);
  }
  m.num_corners = static_cast<int32_t>(m.corners.size());
  return m;
}

graspflow_msgs::grasp_plan_t to_message(const GraspCandidates& grasps, const graspflow_msgs::header_t& header) {
  graspflow_msgs::grasp_plan_t m;
  m.header = header;
  for (const auto& g : grasps) {
    graspflow_msgs::grasp_candidate_t o;
    put3(o.position, g.position);
    put3(o.approach, g.approach);
    put3(o.closing, g.closing);
    put3(o.base_position, g.base_position);
    put3(o.base_approach, g.base_approach);
    put3(o.base_closing, g.base_closing);
    o.opening_m = g.opening_m;
    o.arm = g.arm;
    o.score = g.score;
    o.corner = g.corner;
    o.checked = g.checked;
    o.feasible = g.feasible;
    o.rejected_because = g.rejected_because;
    m.candidates.push_back(o);
  }
  m.num_candidates = static_cast<int32_t>(m.candidates.size());
  return m;
}

graspflow_msgs::image_t to_message(const Image& image, const graspflow_msgs::header_t& header,
                                   const std::string& encoding) {
  graspflow_msgs::image_t m;
  m.header = header;
  m.width = image.bgr.cols;
  m.height = image.bgr.rows;
  m.encoding = encoding;
  if (encoding == "bgr8") {
    const cv::Mat rows = image.bgr.isContinuous() ? image.bgr : image.bgr.clone();
    m.data.assign(rows.data, rows.data + rows.total() * rows.elemSize());
  } else {
    std::vector<int> settings;
    if (encoding == "jpeg") settings = {cv::IMWRITE_JPEG_QUALITY, 95};
    cv::imencode(encoding == "png" ? ".png" : ".jpg", image.bgr, m.data, settings);
  }
  m.size = static_cast<int32_t>(m.data.size());
  return m;
}

Corners2D from_message(const graspflow_msgs::corners2d_t& m) {
  Corners2D out;
  for (const auto& c : m.corners) {
    Corner2D o;
    o.tip = {c.tip[0], c.tip[1]};
    o.ray_a = {c.ray_a[0], c.ray_a[1]};
    o.ray_b = {c.ray_b[0], c.ray_b[1]};
    o.side_a = c.side_a_px;
    o.side_b = c.side_b_px;
    o.size = c.size_px;
    o.inliers = c.inliers;
    out.push_back(o);
  }
  return out;
}

Result<Image> from_message(const graspflow_msgs::image_t& m) {
  Image image;
  image.source = "lcm frame " + std::to_string(m.header.seq) + " from " + m.header.sender;
  if (m.width <= 0 || m.height <= 0) {
    return Status::error("image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " px");
  }
  if (m.encoding == "bgr8") {
    const size_t need = static_cast<size_t>(m.width) * m.height * 3;
    if (m.data.size() != need) {
      return Status::error("bgr8 image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " carries " +
              std::to_string(m.data.size()) + " bytes, not " + std::to_string(need));
    }
    image.bgr = cv::Mat(m.height, m.width, CV_8UC3, const_cast<uint8_t*>(m.data.data())).clone();
  } else if (m.encoding == "png" || m.encoding == "jpeg") {
    image.bgr = cv::imdecode(m.data, cv::IMREAD_COLOR);
    if (image.bgr.empty()) {
      return Status::error("the " + m.encoding + " data does not decode");
    }
    if (image.bgr.cols != m.width || image.bgr.rows != m.height) {
      return Status::error("the " + m.encoding + " data is " + std::to_string(image.bgr.cols) + "x" +
              std::to_string(image.bgr.rows) + " px, the message says " + std::to_string(m.width) + "x" +
              std::to_string(m.height));
    }
  } else {
    return Status::error("unknown encoding '" + m.encoding + "' (bgr8, png or jpeg)");
  }
  return image;
}

graspflow_msgs::fabric_class_t to_message(const tactile::FabricClass& f, const graspflow_msgs::header_t& header) {
  graspflow_msgs::fabric_class_t m;
  m.header = header;
  m.sensor = f.sensor;
  m.classified = f.classified;
  m.why = f.why;
  m.material = f.material;
  m.material_id = f.material_id;
  m.true_material_id = f.true_material_id;
  m.tie = f.tie;
  m.classes = static_cast<int32_t>(f.class_names.size());
  m.class_names = f.class_names;
  m.class_ids = f.class_ids;
  m.votes = f.votes;
  m.margins = f.margins;
  return m;
}

graspflow_msgs::garment_landmarks_t to_message(const GarmentLandmarks& g, const graspflow_msgs::header_t& header) {
  graspflow_msgs::garment_landmarks_t m;
  m.header = header;
  m.category = g.category;
  m.cost = g.cost;
  for (const GarmentLandmark& l : g.landmarks) {
    graspflow_msgs::garment_landmark_t out;
    out.name = l.name;
    out.pixel[0] = l.pixel.x;
    out.pixel[1] = l.pixel.y;
    out.table_m[0] = l.table_m.x;
    out.table_m[1] = l.table_m.y;
    out.approach_rad = l.grasp_approaches;
    out.num_approaches = static_cast<int32_t>(out.approach_rad.size());
    m.landmarks.push_back(std::move(out));
  }
  m.num_landmarks = static_cast<int32_t>(m.landmarks.size());
  for (const auto& [category, cost] : g.costs) {
    m.categories.push_back(category);
    m.costs.push_back(cost);
  }
  m.num_categories = static_cast<int32_t>(m.categories.size());
  return m;
}

graspflow_msgs::rotated_boxes_t to_message(const RotatedBoxes& r, const graspflow_msgs::header_t& header) {
  graspflow_msgs::rotated_boxes_t m;
  m.header = header;
  m.width = r.image.width;
  m.height = r.image.height;
  for (const RotatedBoxDetection& d : r.boxes) {
    graspflow_msgs::rotated_box_t b;
    b.kind = mixed::to_string(d.detection.kind);
    b.score = d.detection.score;
    b.centre_px[0] = d.detection.box.x;
    b.centre_px[1] = d.detection.box.y;
    b.size_px[0] = d.detection.box.w;
    b.size_px[1] = d.detection.box.h;
    b.angle_rad = d.detection.box.theta;
    b.has_centre = d.has_centre;
    for (int k = 0; k < 3; ++k) b.centre_m[k] = d.centre_m[k];
    m.boxes.push_back(b);
  }
  m.num_boxes = static_cast<int32_t>(m.boxes.size());
  return m;
}

const std::vector<PortEncoder>& port_encoders() {
  static const std::vector<PortEncoder> encoders = {
      {PortTypeName<Image>::value, "graspflow_msgs.image_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string& enc) {
         return encoded(to_message(p.get<Image>(), h, enc));
       }},
      {PortTypeName<Corners2D>::value, "graspflow_msgs.corners2d_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         return encoded(to_message(p.get<Corners2D>(), h));
       }},
      {PortTypeName<Corners3D>::value, "graspflow_msgs.corners3d_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         return encoded(to_message(p.get<Corners3D>(), h));
       }},
      {PortTypeName<GraspCandidates>::value, "graspflow_msgs.grasp_plan_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         return encoded(to_message(p.get<GraspCandidates>(), h));
       }},
      {PortTypeName<tactile::TactileWindow>::value, "graspflow_msgs.tactile_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         const auto& w = p.get<tactile::TactileWindow>();
         return encoded(tactile::to_message(w, h, w.source));
       }},
      {PortTypeName<tactile::FabricClass>::value, "graspflow_msgs.fabric_class_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         return encoded(to_message(p.get<tactile::FabricClass>(), h));
       }},
      {PortTypeName<GarmentLandmarks>::value, "graspflow_msgs.garment_landmarks_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         return encoded(to_message(p.get<GarmentLandmarks>(), h));
       }},
      {PortTypeName<RotatedBoxes>::value, "graspflow_msgs.rotated_boxes_t",
       [](const Packet& p, const graspflow_msgs::header_t& h, const std::string&) {
         return encoded(to_message(p.get<RotatedBoxes>(), h));
       }},
  };
  return encoders;
}

const PortEncoder* find_port_encoder(std::type_index type) {
  static const std::map<std::type_index, const PortEncoder*> by_type = [] {
    const auto& e = port_encoders();
    return std::map<std::type_index, const PortEncoder*>{{typeid(Image), &e[0]},
                                                        {typeid(Corners2D), &e[1]},
                                                        {typeid(Corners3D), &e[2]},
                                                        {typeid(GraspCandidates), &e[3]},
                                                        {typeid(tactile::TactileWindow), &e[4]},
                                                        {typeid(tactile::FabricClass), &e[5]},
                                                        {typeid(GarmentLandmarks), &e[6]},
                                                        {typeid(RotatedBoxes), &e[7]}};
  }();
  auto it = by_type.find(type);
  return it == by_type.end() ? nullptr : it->second;
}

}  // namespace graspflow::vision
