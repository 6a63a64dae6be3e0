// The simulated robot cell behind graspflow-world (docs/world.md): two tables, towels, and two
// parallel-jaw grippers on kinematic tool frames, in one cloth world (sim/cloth_world.h), seen
// by cameras.
//
// Frame: the arms' base frame, x forward, y left, z up (REP 103), metres; the floor is z = 0.
// Both arms report their tool in this one frame, as a dual-arm robot's drivers do (the PR2 of
// source 000: both arms in base_link).
//
// Nothing here decides where a tool goes: set_tool() is told, by graspflow-world, what the
// arm and gripper drivers say. The cell makes that physical:
//   grasp    jaws that close (opening below GripperSpec::closed_below_m) take the cloth nodes
//            that lay between them when the closing began: inside the finger box, the tool
//            frame's box between the pads (grasp_box()), with their grid neighbours (the pads
//            pinch a patch of cloth, which turns with the tool). Jaws closing on nothing hold
//            nothing.
//   hold     each held node keeps its place in the tool frame and follows the tool.
//   release  jaws that open again let every held node go; the cloth falls.
//   taut     two grippers holding one cloth cannot pull it longer than it is: when two held
//            nodes, one in each grip, are farther apart in space than on the flat towel (the
//            pair stretched most), the cloth slides in both grips, half the excess each, and a
//            node that has slid a pad's length is let go. So pulling apart stops at the
//            towel's size, and a grip on both layers of a folded towel is not pulled out.
// The tool frame (act.grasp's convention): z the approach (from the palm to the fingertips),
// y the closing direction (the jaws move along it), x = y cross z; the tool point is the
// middle of the pads' tips.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/cloth_world.h"
#include "sim/frames.h"
#include "sim/noise.h"
#include "sim/render.h"
#include "sim/towel.h"

namespace graspflow::world {

struct ToolPose {
  cv::Vec3d position{0, 0, 1};
  cv::Vec3d rpy{0, 0, 0};  ///< R = Rz(yaw) Ry(pitch) Rx(roll), as arm_status_t reports it
  cv::Matx33d rotation() const;
  cv::Vec3d point(const cv::Vec3d& local) const { return rotation() * local + position; }
  cv::Vec3d local(const cv::Vec3d& world) const { return rotation().t() * (world - position); }
};


struct FingerSpec {
  double length_m = 0.05;   ///< the pads, along the approach
  double width_m = 0.02;    ///< across the pads, along tool x
  double thickness_m = 0.01;
  double max_opening_m = 0.085;
};

struct GripperSpec {
  std::string name = "right";
  FingerSpec fingers;
  double closed_below_m = 0.012;  ///< jaws this close hold what they closed on
  ToolPose start;                  ///< where the tool is until a driver says otherwise
  double start_opening_m = 0.085;
};

/// The finger box: the part of the tool frame between the pads (tool frame: centre, half
/// sizes along x, y, z), for jaws `opening_m` apart.
struct Box {
  cv::Vec3d centre, half;
  bool contains(const cv::Vec3d& p) const {
    for (int i = 0; i < 3; ++i)
      if (std::abs(p[i] - centre[i]) > half[i]) return false;
    return true;
  }
};
Box grasp_box(const FingerSpec& fingers, double opening_m);

struct TableSpec {
  std::string name;
  cv::Vec3d centre;     ///< of the top's upper face
  cv::Vec2d size{0.9, 0.6};  ///< along x and y
  /// A block from the floor to its top: a thin top let a node that hit it fast pass through.
  cv::Vec3d half_size() const { return {size[0] / 2, size[1] / 2, centre[2] / 2}; }
  cv::Vec3d box_centre() const { return {centre[0], centre[1], centre[2] / 2}; }
  cv::Vec3b colour{90, 110, 130};  ///< BGR
};

/// A camera in the cell: its body's pose (x forward, y left, z up; the optical frame fixed to
/// it as in REP 103) and its intrinsics; a stereo camera adds a baseline along body -y.
struct CameraSpec {
  std::string name;
  cv::Vec3d position;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  cv::Size size{1632, 1224};
  double focal_px = 1400;
  double baseline_m = 0;  ///< 0: one image
  double noise = 3;       ///< grey levels
  double blur_px = 0.7;
  /// An RGB-D camera (a Kinect-like structured-light sensor) adds a depth image to its colour
  /// one: depth from a disparity against a projector `depth_baseline_m` away, quantised to
  /// `disparity_step_px` and noised by `disparity_noise_px` before it (so the error grows with
  /// the square of the depth, as Khoshelham and Elberink measured the Kinect's), valid between
  /// `min_depth_m` and `max_depth_m`, 0 elsewhere, where nothing is seen, and in the projector's
  /// shadow (the projector along the image's +x: a hole f b (1/z_near - 1/z_far) px wide left of
  /// a near edge).
  bool depth = false;
  double depth_baseline_m = 0.075;
  double disparity_step_px = 0.125;
  double disparity_noise_px = 0.07;
  double min_depth_m = 0.5, max_depth_m = 4.0;
};

/// A point of camera `c`'s optical frame (x right, y down, z forward; metres) in the cell's
/// frame: what a robot's calibration gives it.
cv::Vec3d optical_to_cell(const CameraSpec& c, const cv::Vec3d& p);

/// The depth image of an RGB-D camera from a rendering's true depth (metres, 0 where nothing):
/// CV_16U millimetres, 0 where invalid. `seed` draws the noise.
cv::Mat sensor_depth(const cv::Mat& true_depth, const CameraSpec& camera, uint64_t seed);

/// pile: towels tossed onto the pile table; hanging: one held by the right gripper at a point;
/// two_corners: one held by two adjacent corners, one in each gripper, hanging at the hanging
/// place (where graspflow fold's untwist begins: `graspflow fold --from untwist`).
enum class SceneKind { Pile, Hanging, TwoCorners };
const char* to_string(SceneKind s);
bool parse_scene(const std::string& text, SceneKind& out);

struct CellSpec {
  SceneKind scene = SceneKind::Pile;
  int towels = 1;
  uint64_t seed = 1;
  sim::TowelSpec towel;
  sim::ClothWorldSettings physics;  ///< gravity is set along -z by the cell
  TableSpec pile{"pile", {0.6, -0.55, 0.72}, {0.8, 0.8}};
  TableSpec folding{"folding", {0.6, 0.55, 0.72}, {0.8, 0.8}};
  std::array<GripperSpec, 2> grippers;
  std::vector<CameraSpec> cameras;
  cv::Vec3b background{40, 170, 40};  ///< the solid green behind the hanging area (source 000)
  double drop_height_m = 0.25;        ///< pile: above the table's top
  double crumple = 0.6;               ///< pile: the toss's random push, m/s (0: it lands flat)
  double start_settle_s = 2.0;        ///< simulated, before the scene counts as started
  /// The cell of docs/world.md: the two tables, the arms' start poses, the stereo rig of
  /// capture.synthetic_towel in front of the hanging area and a camera over the folding table.
  static CellSpec standard();
  /// The camera of that name, or null.
  const CameraSpec* camera(const std::string& name) const;
};

/// What a gripper is doing, for the truth and the status.
/// A cloth node: which towel, which node of its grid.
struct NodeRef {
  int towel = 0, node = 0;
  bool operator==(const NodeRef&) const = default;
};

struct GripperTruth {
  std::string name;
  ToolPose tool;
  double opening_m = 0;
  bool closed = false;
  std::vector<NodeRef> held;  ///< the nodes it holds (of one towel or of several in a pile)
  bool slipping = false;      ///< taut: the cloth slid in its grip this step
  double slid_m = 0;          ///< how far the cloth has slid in the grip since it closed
};

struct TowelTruth {
  sim::ClothMesh mesh;
  std::array<int, 4> held_by{-1, -1, -1, -1};  ///< per corner: the gripper index holding it
  double width_m = 0, length_m = 0;
};

struct CellTruth {
  double simulated_s = 0;
  std::vector<TowelTruth> towels;
  std::vector<GripperTruth> grippers;
};

/// The images of one camera: left (and right for a stereo camera), BGR.
struct CameraImages {
  cv::Mat left, right;  ///< BGR; right only for a stereo camera
  cv::Mat depth;        ///< CV_16U millimetres, only for an RGB-D camera
};

class Cell {
 public:
  explicit Cell(const CellSpec& spec);

  /// Where gripper `index` is and how open its jaws are, as its drivers last said. The cell's
  /// tool goes there at up to max_tool_speed, so a status rate below the physics rate moves
  /// the held cloth smoothly.
  void set_tool(int index, const ToolPose& pose, double opening_m);
  /// One physics step.
  void step();
  /// The nodes jaws `opening_m` apart at `tool` would close on: inside the finger box.
  std::vector<NodeRef> nodes_between_jaws(const GripperSpec& gripper, const ToolPose& tool, double opening_m) const;
  /// Steps until no free node moves faster than `mm_per_step` a step, at most `max_s` simulated
  /// seconds; the simulated seconds it took.
  double settle(double mm_per_step, double max_s);

  CellTruth truth() const;
  /// One gripper's part of the truth, without the towels' meshes (cheap: for every loop).
  GripperTruth gripper(int index) const;
  /// Renders camera `index` of the spec; `frame` picks the sensor noise. Thread-compatible.
  CameraImages render(int index, int64_t frame) const;
  int camera_index(const std::string& name) const;  ///< -1 when there is none of that name

  const CellSpec& spec() const { return spec_; }
  const sim::ClothWorld& physics() const { return world_; }
  double simulated_s() const { return world_.simulated_s(); }
  int64_t steps() const { return steps_; }
  static constexpr double kMaxToolSpeed = 1.5;         ///< m/s
  static constexpr double kMaxToolTurn = 6.0;          ///< rad/s

 private:
  struct Gripper {
    GripperSpec spec;
    ToolPose tool, goal;
    double opening = 0, goal_opening = 0;
    double widest = 0;  // the opening when the current closing began
    bool closed = false;
    std::vector<NodeRef> nodes;
    std::vector<cv::Vec3d> offsets;  // each held node in the tool frame
    std::vector<cv::Vec3d> gripped_at;  // and where it was when the jaws closed
    std::vector<cv::Vec3d> targets;  // where each goes this step
    bool slipping = false;
  };
  void move_tools();
  void grasp(Gripper& g);
  void keep_taut();
  void lay_pile(std::mt19937_64& rng);
  void hang(std::mt19937_64& rng);
  void hold_by_two_corners(std::mt19937_64& rng);

  CellSpec spec_;
  sim::ClothWorld world_;
  std::vector<Gripper> grippers_;
  int64_t steps_ = 0;
  std::vector<cv::Mat> textures_;
  std::vector<sim::SensorNoise> noise_;  // per camera
};

}  // namespace graspflow::world
