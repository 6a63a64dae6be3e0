#include "stages/lcm_codec.h"

#include "tactile/message.h"

#include <cmath>
#include <cstring>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "bus/bus.h"
#include "bus/wire.h"

namespace graspflow::vision {

namespace {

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

Corner2D from_message(const graspflow_msgs::corner2d_t& c) {
  Corner2D o;
  o.tip = {c.tip[0], c.tip[1]};
  o.ray_a = {c.ray_a[0], c.ray_a[1]};
  o.ray_b = {c.ray_b[0], c.ray_b[1]};
  o.side_a = c.side_a_px;
  o.side_b = c.side_b_px;
  o.size = c.size_px;
  o.inliers = c.inliers;
  return o;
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

namespace {

/// An image's message but for its data (size 0).
graspflow_msgs::image_t image_shell(const Image& image, const graspflow_msgs::header_t& header,
                                    const std::string& encoding) {
  graspflow_msgs::image_t m;
  m.header = header;
  m.width = image.bgr.cols;
  m.height = image.bgr.rows;
  m.encoding = encoding;
  m.size = 0;
  return m;
}

/// The image that a message's fields (its data aside) and `n` bytes of data describe.
Result<Image> image_from(const graspflow_msgs::image_t& m, const uint8_t* data, size_t n) {
  Image image;
  image.source = "lcm frame " + std::to_string(m.header.seq) + " from " + m.header.sender;
  if (m.width <= 0 || m.height <= 0) {
    return Status::error("image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " px");
  }
  if (m.encoding == "bgr8") {
    const size_t need = static_cast<size_t>(m.width) * m.height * 3;
    if (n != need) {
      return Status::error("bgr8 image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " carries " +
              std::to_string(n) + " bytes, not " + std::to_string(need));
    }
    image.bgr.create(m.height, m.width, CV_8UC3);
    std::memcpy(image.bgr.data, data, n);
  } else if (m.encoding == "png" || m.encoding == "jpeg") {
    image.bgr = cv::imdecode(cv::Mat(1, static_cast<int>(n), CV_8U, const_cast<uint8_t*>(data)), cv::IMREAD_COLOR);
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

/// An image_t's encoding appended to `out`, raw rows copied once, from the image to `out`.
void append_image(const Image& image, const graspflow_msgs::header_t& header, const std::string& encoding,
                  std::vector<uint8_t>& out) {
  if (encoding != "bgr8") return bus::wire::append(to_message(image, header, encoding), out);
  bus::wire::append(image_shell(image, header, encoding), out);
  const cv::Mat rows = image.bgr.isContinuous() ? image.bgr : image.bgr.clone();
  bus::wire::set_blob(out, rows.data, rows.total() * rows.elemSize());
}

/// An encoded image_t read in place: its rows are copied once, into the image.
Result<Image> read_image(const uint8_t* data, size_t size) {
  graspflow_msgs::image_t m;  // all but its data
  bus::wire::Reader r(data, size);
  r.hash<graspflow_msgs::image_t>();
  r.nested(m.header);
  m.width = r.int32();
  m.height = r.int32();
  m.encoding = r.string();
  m.size = r.int32();
  const uint8_t* rows = r.blob(m.size);
  Status s = r.finish();
  if (s.is_ok()) s = bus::within_limits(m);
  if (s.is_ok()) s = bus::limits::count(static_cast<size_t>(m.size), bus::kMaxImageBytes, "data");  // m.data is empty
  if (!s.is_ok())
    return Status::error(std::string("not a ") + graspflow_msgs::image_t::getTypeName() + ": " + s.reason() + ": " +
                         s.message());
  return image_from(m, rows, static_cast<size_t>(m.size));
}

}  // namespace

graspflow_msgs::image_t to_message(const Image& image, const graspflow_msgs::header_t& header,
                                   const std::string& encoding) {
  graspflow_msgs::image_t m = image_shell(image, header, encoding);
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
  for (const auto& c : m.corners) out.push_back(from_message(c));
  return out;
}

Result<Image> from_message(const graspflow_msgs::image_t& m) { return image_from(m, m.data.data(), m.data.size()); }

Result<cv::Mat> millimetres_from_message(const graspflow_msgs::image_t& m) {
  if (m.encoding != "mono16") return Status::error("a depth image's encoding is mono16, not '" + m.encoding + "'");
  if (m.width <= 0 || m.height <= 0)
    return Status::error("depth image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " px");
  const size_t need = static_cast<size_t>(m.width) * m.height * 2;
  if (m.data.size() != need)
    return Status::error("mono16 image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " carries " +
                         std::to_string(m.data.size()) + " bytes, not " + std::to_string(need));
  cv::Mat mm(m.height, m.width, CV_16U);
  for (int y = 0; y < m.height; ++y) {
    const uint8_t* in = m.data.data() + static_cast<size_t>(y) * m.width * 2;
    auto* out = mm.ptr<uint16_t>(y);
    for (int x = 0; x < m.width; ++x) out[x] = static_cast<uint16_t>(in[2 * x] | (in[2 * x + 1] << 8));  // little-endian
  }
  return mm;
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

namespace {

cv::Vec3d get3(const double in[3]) { return {in[0], in[1], in[2]}; }

/// The message in `size` bytes at `data`, which came inside another message
/// (bus::decode_carried_message).
template <class Msg>
Result<Msg> decoded(const uint8_t* data, size_t size) {
  Msg m;
  if (Status s = bus::decode_carried_message(data, static_cast<int>(size), m); !s.is_ok())
    return Status::error(std::string("not a ") + Msg::getTypeName() + ": " + s.reason() + ": " + s.message());
  return m;
}

/// One codec: T's message Msg, encoded by to_message and decoded by from_message.
template <class T, class Msg, bool Decodes = true>
PortCodec codec_of(const char* lcm_type) {
  PortCodec c{typeid(T), PortTypeName<T>::value, lcm_type, {}, {}};
  c.encode = [](const Packet& p, const graspflow_msgs::header_t& h, const std::string& encoding,
                std::vector<uint8_t>& out) {
    if constexpr (std::is_same_v<T, Image>)
      append_image(p.get<Image>(), h, encoding, out);
    else if constexpr (std::is_same_v<T, Foreground>)  // raw rows beside raw images, else PNG
      bus::wire::append(vision::to_message(p.get<T>(), h, encoding == "bgr8" ? "mono8" : "png"), out);
    else if constexpr (std::is_same_v<T, tactile::TactileWindow>)
      bus::wire::append(tactile::to_message(p.get<T>(), h, p.get<T>().source), out);
    else
      bus::wire::append(vision::to_message(p.get<T>(), h), out);
  };
  if constexpr (Decodes)
    c.decode = [](const uint8_t* data, size_t size, uint64_t seq, Clock::time_point capture) -> Result<Packet> {
      if constexpr (std::is_same_v<T, Image>) {  // megabytes of rows: read in place
        auto image = read_image(data, size);
        if (!image) return image.status();
        return Packet::make<T>(std::move(*image), seq, capture);
      } else {
        auto m = decoded<Msg>(data, size);
        if (!m) return m.status();
        if constexpr (std::is_same_v<decltype(vision::from_message(*m)), T>) {
          return Packet::make<T>(vision::from_message(*m), seq, capture);
        } else {
          auto value = vision::from_message(*m);
          if (!value) return value.status();
          return Packet::make<T>(std::move(*value), seq, capture);
        }
      }
    };
  return c;
}

}  // namespace

Corners3D from_message(const graspflow_msgs::corners3d_t& m) {
  Corners3D out;
  for (const auto& c : m.corners) {
    Corner3D o;
    o.image = from_message(c.image);
    o.tip = get3(c.tip);
    o.ray_a = get3(c.ray_a);
    o.ray_b = get3(c.ray_b);
    o.normal = get3(c.normal);
    o.accepted = c.accepted;
    o.rejected_because = c.rejected_because;
    out.push_back(std::move(o));
  }
  return out;
}

GraspCandidates from_message(const graspflow_msgs::grasp_plan_t& m) {
  GraspCandidates out;
  for (const auto& g : m.candidates) {
    GraspCandidate o;
    o.position = get3(g.position);
    o.approach = get3(g.approach);
    o.closing = get3(g.closing);
    o.base_position = get3(g.base_position);
    o.base_approach = get3(g.base_approach);
    o.base_closing = get3(g.base_closing);
    o.opening_m = g.opening_m;
    o.arm = g.arm;
    o.score = g.score;
    o.corner = g.corner;
    o.checked = g.checked;
    o.feasible = g.feasible;
    o.rejected_because = g.rejected_because;
    out.push_back(std::move(o));
  }
  return out;
}

graspflow_msgs::tick_t to_message(const debug::Tick& tick, const graspflow_msgs::header_t& header) {
  graspflow_msgs::tick_t m;
  m.header = header;
  m.value = static_cast<int64_t>(tick.value);
  return m;
}

debug::Tick from_message(const graspflow_msgs::tick_t& m) { return debug::Tick{static_cast<uint64_t>(m.value)}; }

graspflow_msgs::stereo_rig_t to_message(const StereoRig& rig, const graspflow_msgs::header_t& header) {
  graspflow_msgs::stereo_rig_t m;
  m.header = header;
  m.width = rig.size.width;
  m.height = rig.size.height;
  m.focal_px = rig.focal_px;
  m.cx = rig.cx;
  m.cy = rig.cy;
  m.baseline_m = rig.baseline_m;
  for (int i = 0; i < 16; ++i) m.q[i] = rig.Q.empty() ? 0.0 : rig.Q.at<double>(i / 4, i % 4);
  return m;
}

Result<StereoRig> from_message(const graspflow_msgs::stereo_rig_t& m) {
  if (m.width <= 0 || m.height <= 0 || !(m.focal_px > 0) || !(m.baseline_m > 0))
    return Status::error("a stereo rig of " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                         " px, focal length " + std::to_string(m.focal_px) + " px, baseline " +
                         std::to_string(m.baseline_m) + " m");
  StereoRig rig;
  rig.size = {m.width, m.height};
  rig.focal_px = m.focal_px;
  rig.cx = m.cx;
  rig.cy = m.cy;
  rig.baseline_m = m.baseline_m;
  rig.Q = cv::Mat(4, 4, CV_64F);
  for (int i = 0; i < 16; ++i) rig.Q.at<double>(i / 4, i % 4) = m.q[i];
  return rig;
}

graspflow_msgs::frame_info_t to_message(const FrameInfo& info, const graspflow_msgs::header_t& header) {
  graspflow_msgs::frame_info_t m;
  m.header = header;
  m.index = info.index;
  m.has_rotation = info.has_rotation;
  m.rotation_deg = info.rotation_deg;
  for (const cv::Point2f& g : info.grips) m.grips.push_back({g.x, g.y});
  m.num_grips = static_cast<int32_t>(m.grips.size());
  return m;
}

FrameInfo from_message(const graspflow_msgs::frame_info_t& m) {
  FrameInfo info;
  info.index = m.index;
  info.has_rotation = m.has_rotation;
  info.rotation_deg = m.rotation_deg;
  for (const auto& g : m.grips) info.grips.emplace_back(g[0], g[1]);
  return info;
}

graspflow_msgs::foreground_t to_message(const Foreground& f, const graspflow_msgs::header_t& header,
                                        const std::string& mask_encoding) {
  graspflow_msgs::foreground_t m;
  m.header = header;
  m.width = f.mask.cols;
  m.height = f.mask.rows;
  m.mask_encoding = mask_encoding;
  if (!f.mask.empty()) {
    if (mask_encoding == "mono8") {
      const cv::Mat rows = f.mask.isContinuous() ? f.mask : f.mask.clone();
      m.mask.assign(rows.data, rows.data + rows.total());
    } else {
      cv::imencode(".png", f.mask, m.mask);
    }
  }
  m.mask_size = static_cast<int32_t>(m.mask.size());
  m.box[0] = f.box.x;
  m.box[1] = f.box.y;
  m.box[2] = f.box.width;
  m.box[3] = f.box.height;
  m.share = f.share;
  m.confidence = f.confidence;
  for (const EdgePoint& e : f.edges)
    m.edges.push_back({e.position.x, e.position.y, e.direction.x, e.direction.y, e.inward.x, e.inward.y});
  m.num_edges = static_cast<int32_t>(m.edges.size());
  return m;
}

Result<Foreground> from_message(const graspflow_msgs::foreground_t& m) {
  Foreground f;
  if (m.mask_encoding == "mono8" && !m.mask.empty()) {
    if (m.width <= 0 || m.height <= 0 || m.mask.size() != static_cast<size_t>(m.width) * m.height)
      return Status::error("a mono8 mask of " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                           " px carries " + std::to_string(m.mask.size()) + " bytes");
    f.mask = cv::Mat(m.height, m.width, CV_8U, const_cast<uint8_t*>(m.mask.data())).clone();
  } else if (m.mask_encoding == "png" && !m.mask.empty()) {
    f.mask = cv::imdecode(m.mask, cv::IMREAD_GRAYSCALE);
    if (f.mask.empty()) return Status::error("the foreground's PNG mask does not decode");
    if (f.mask.cols != m.width || f.mask.rows != m.height)
      return Status::error("the foreground's mask is " + std::to_string(f.mask.cols) + "x" +
                           std::to_string(f.mask.rows) + " px, the message says " + std::to_string(m.width) + "x" +
                           std::to_string(m.height));
  } else if (!m.mask.empty()) {
    return Status::error("unknown mask encoding '" + m.mask_encoding + "' (mono8 or png)");
  }
  f.box = {m.box[0], m.box[1], m.box[2], m.box[3]};
  f.share = m.share;
  f.confidence = m.confidence;
  for (const auto& e : m.edges) f.edges.push_back({{e[0], e[1]}, {e[2], e[3]}, {e[4], e[5]}});
  return f;
}

const std::vector<PortCodec>& port_codecs() {
  static const std::vector<PortCodec> codecs = {
      codec_of<Image, graspflow_msgs::image_t>("graspflow_msgs.image_t"),
      codec_of<StereoRig, graspflow_msgs::stereo_rig_t>("graspflow_msgs.stereo_rig_t"),
      codec_of<FrameInfo, graspflow_msgs::frame_info_t>("graspflow_msgs.frame_info_t"),
      codec_of<Foreground, graspflow_msgs::foreground_t>("graspflow_msgs.foreground_t"),
      codec_of<Corners2D, graspflow_msgs::corners2d_t>("graspflow_msgs.corners2d_t"),
      codec_of<Corners3D, graspflow_msgs::corners3d_t>("graspflow_msgs.corners3d_t"),
      codec_of<GraspCandidates, graspflow_msgs::grasp_plan_t>("graspflow_msgs.grasp_plan_t"),
      codec_of<debug::Tick, graspflow_msgs::tick_t>("graspflow_msgs.tick_t"),
      // Published for drivers and tools; no graph reads them back yet.
      codec_of<tactile::TactileWindow, graspflow_msgs::tactile_t, false>("graspflow_msgs.tactile_t"),
      codec_of<tactile::FabricClass, graspflow_msgs::fabric_class_t, false>("graspflow_msgs.fabric_class_t"),
      codec_of<GarmentLandmarks, graspflow_msgs::garment_landmarks_t, false>("graspflow_msgs.garment_landmarks_t"),
      codec_of<RotatedBoxes, graspflow_msgs::rotated_boxes_t, false>("graspflow_msgs.rotated_boxes_t"),
  };
  return codecs;
}

const PortCodec* find_port_codec(std::type_index type) {
  for (const PortCodec& c : port_codecs())
    if (c.type == type) return &c;
  return nullptr;
}

}  // namespace graspflow::vision
