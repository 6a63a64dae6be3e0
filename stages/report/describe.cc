#include "stages/report/describe.h"

#include <cstdio>
#include <functional>
#include <map>
#include <typeindex>

#include "stages/payload/corners.h"
#include "stages/payload/foreground.h"
#include "stages/payload/garment.h"
#include "stages/payload/image.h"
#include "stages/payload/rotated_boxes.h"
#include "stages/payload/tactile.h"

namespace graspflow::report {

namespace {

std::string format(const char* fmt, double a, double b, double c = 0, double d = 0, double e = 0, double f = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d, e, f);
  return buf;
}

std::string count(size_t n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

std::string corners_2d(const vision::Corners2D& corners) {
  std::string out = count(corners.size(), "corner", "corners") + ":";
  for (const auto& c : corners)
    out += format(" tip (%.0f, %.0f) px, %.0f px, %.0f deg;", c.tip.x, c.tip.y, c.size, c.angle_deg());
  out.pop_back();
  return out;
}

std::string corners_3d(const vision::Corners3D& corners) {
  size_t accepted = 0;
  for (const auto& c : corners) accepted += c.accepted;
  std::string out = count(corners.size(), "corner", "corners") + ", " + std::to_string(accepted) + " accepted:";
  for (const auto& c : corners)
    out += c.accepted ? format(" tip (%.3f, %.3f, %.3f) m;", c.tip[0], c.tip[1], c.tip[2])
                      : " rejected (" + c.rejected_because + ");";
  out.pop_back();
  return out;
}

std::string grasps(const vision::GraspCandidates& grasps) {
  std::string out = count(grasps.size(), "grasp", "grasps") + ":";
  for (const auto& g : grasps) {
    // After grasp.filter the arm's base frame is what the robot uses; before it, the camera's.
    const bool base = g.checked;
    const cv::Vec3d& p = base ? g.base_position : g.position;
    const cv::Vec3d& a = base ? g.base_approach : g.approach;
    out += format(" at (%.3f, %.3f, %.3f) m, approach (%.2f, %.2f, %.2f)", p[0], p[1], p[2], a[0], a[1], a[2]);
    out += base ? (g.feasible ? " in the base frame, feasible;" : " in the base frame, infeasible: " + g.rejected_because + ";")
                : " in the camera frame" + (g.rejected_because.empty() ? std::string(";") : ", " + g.rejected_because + ";");
  }
  out.pop_back();
  return out;
}

std::string image(const vision::Image& im) {
  return format("a %.0fx%.0f image", im.bgr.cols, im.bgr.rows) + (im.source.empty() ? "" : " from " + im.source);
}

std::string foreground(const vision::Foreground& f) {
  return format("a mask of %.1f %% of the image, box %.0fx%.0f px at (%.0f, %.0f), confidence %.2f", 100 * f.share,
                f.box.width, f.box.height, f.box.x, f.box.y, f.confidence);
}

std::string fabric(const tactile::FabricClass& f) {
  if (!f.classified) return "not classified: " + f.why;
  std::string out = f.material + " (" + std::to_string(f.votes[f.winner]) + " of " +
                    std::to_string(f.votes.size() - 1) + " votes" + (f.tie ? ", a tie broken by margin)" : ")");
  if (f.true_material_id >= 0)
    out += f.true_material_id == f.material_id ? ", correct"
                                               : ", wrong: truly material " + std::to_string(f.true_material_id);
  return out;
}

std::string garment(const vision::GarmentLandmarks& g) {
  std::string out = g.category + format(" (cost %.1f", g.cost, 0);
  if (g.costs.size() > 1) out += format(", next %.1f", g.costs[1].second, 0) + " " + g.costs[1].first;
  out += "):";
  for (const vision::GarmentLandmark& l : g.landmarks)
    out += " " + l.name + format(" (%.0f, %.0f)", l.pixel.x, l.pixel.y);
  return out;
}

std::string rotated_boxes(const vision::RotatedBoxes& r) {
  std::string out = std::to_string(r.boxes.size()) + (r.boxes.size() == 1 ? " object:" : " objects:");
  for (const vision::RotatedBoxDetection& b : r.boxes)
    out += std::string(" ") + mixed::to_string(b.detection.kind) +
           format(" (%.0f, %.0f) %.0f deg %.2f", b.detection.box.x, b.detection.box.y, b.detection.box.theta * 180 / CV_PI,
                  b.detection.score);
  return out;
}

template <class T>
std::pair<std::type_index, std::function<std::string(const Packet&)>> describer(std::string (*f)(const T&)) {
  return {typeid(T), [f](const Packet& p) { return f(p.get<T>()); }};
}

}  // namespace

std::optional<std::string> describe(const Packet& packet) {
  static const std::map<std::type_index, std::function<std::string(const Packet&)>> describers = {
      describer(&corners_2d), describer(&corners_3d), describer(&grasps), describer(&image),
      describer(&foreground), describer(&fabric), describer(&garment), describer(&rotated_boxes)};
  auto it = describers.find(packet.type());
  if (it == describers.end()) return std::nullopt;
  return it->second(packet);
}

}  // namespace graspflow::report
