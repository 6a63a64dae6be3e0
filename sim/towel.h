// What a simulated scene is made of: a towel, how it is held, and its mesh at a moment.
//
// Frames: everything is in the left camera's frame, metres, x right, y DOWN (gravity is +y),
// z forward, as in the rectified images the perception stages see. The towel's own coordinates
// (u, v) run over [0, width] x [0, length] of the flat cloth; corner k of the towel is
// (0,0), (width,0), (width,length), (0,length) for k = 0..3, and adjacent corners differ by one.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::sim {

enum class Pattern { Plain, Stripes, Checks };
const char* to_string(Pattern p);
bool parse_pattern(const std::string& text, Pattern& out);

struct TowelSpec {
  double width_m = 0.40;
  double length_m = 0.60;
  double mass_kg = 0.25;
  /// Stretch stiffness of the cloth's links, (0, 1] as Bullet's kLST.
  double stretch = 0.9;
  /// How stiffly the cloth bends, as the bending length of Peirce's cantilever test (the
  /// textile standard, e.g. ASTM D1388): the cube root of its bending rigidity over its weight
  /// per area. A thick terry towel bends less than a tea towel;
  /// ClothSim::cantilever_bending_length measures what the simulation makes of it.
  double bending_length_m = 0.03;
  /// Bending stiffness of the hems, as Bullet's kLST; 0: no hem. A towel's edges are sewn (a
  /// strip folded over and stitched), much stiffer than the cloth: they stay straight where
  /// the cloth between them folds.
  double hem = 0.8;
  Pattern pattern = Pattern::Stripes;
  cv::Vec3b colour_a{40, 60, 200};   ///< BGR
  cv::Vec3b colour_b{200, 180, 240};
  /// Nodes along the longer side; the shorter side gets as many as keep the cells square.
  int resolution = 40;
};

/// How the towel is held before the views are taken (source 000, section IV):
///   point       by a point of the cloth, as after picking it from the pile (before the first
///               corner grasp);
///   corner      by one corner, as after the first corner grasp (before the second);
///   two_corners by two adjacent corners, held apart at their distance on the flat towel.
enum class GripKind { Point, Corner, TwoCorners };
const char* to_string(GripKind g);
bool parse_grip(const std::string& text, GripKind& out);

struct GripSpec {
  GripKind kind = GripKind::Corner;
  cv::Point2d point_uv{0.2, 0.3};  ///< GripKind::Point: where, in the towel's (u, v), metres
  int corner = 0;                  ///< Corner and TwoCorners (then with corner + 1 mod 4)
  cv::Vec3d position{0, -0.45, 1.3};  ///< the grip (for two corners: their midpoint), camera frame
  double radius_m = 0.015;            ///< cloth within this of the grip is held by the fingers
};

/// The towel's surface at one moment, as triangles with the towel coordinates of each node.
struct ClothMesh {
  std::vector<cv::Vec3d> positions;  ///< camera frame, metres
  std::vector<cv::Vec2d> uv;         ///< towel coordinates, metres
  std::vector<cv::Vec3i> triangles;  ///< node indices
  std::array<int, 4> corner_nodes{};  ///< node of towel corner k
  std::vector<int> held_nodes;        ///< nodes the gripper holds
};

/// One side of the towel's node grid: nodes first, first + step, ..., count of them. The grid
/// has nx x ny nodes numbered row by row from corner 0, u along the rows.
struct GridSide {
  int first, step, count;
};
/// The four sides of that grid: v = 0, v = length, u = 0, u = width.
inline std::array<GridSide, 4> grid_sides(int nx, int ny) {
  return {GridSide{0, 1, nx}, GridSide{(ny - 1) * nx, 1, nx}, GridSide{0, nx, ny}, GridSide{nx - 1, nx, ny}};
}

/// The towel corners the gripper holds, which are not grasp points (the fingers cover them).
std::vector<int> held_corners(const GripSpec& grip);

}  // namespace graspflow::sim
