// The physics under every simulated scene: towels as Bullet soft bodies in one world, with
// fixed boxes (tables) they lie on, nodes that a gripper holds, and the two things Bullet does
// not do for cloth: bending as a thin plate, integrated implicitly, and thickness (nodes far
// apart on a cloth, or on two cloths, are kept apart in space, so cloth folds over itself and
// towels pile up instead of passing through).
//
// A held node has no mass: it moves only where steer() sends it, each step. Holding or letting
// go of a node changes the bending's linear system, which is factorised again before the next
// step (a few milliseconds for a thousand nodes), so grasps may come and go at any step.
//
// The frame is the caller's: gravity is a setting (the hanging scenes of sim/scene.h work in the
// left camera's frame, y down; the robot cell of world/ in its base frame, z up).
//
// Deterministic: the same calls in the same order give the same positions, bit for bit, on one
// build.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/towel.h"

namespace graspflow::sim {

struct ClothWorldSettings {
  double time_step_s = 1.0 / 240;
  double air_damping = 0.02;   ///< Bullet's kDP
  double thickness = 0.75;     ///< self-collision distance, in node spacings; 0 turns it off
  double friction = 0.5;       ///< cloth on the boxes: Coulomb's coefficient
  cv::Vec3d gravity{0, 9.81, 0};
};

class ClothWorld {
 public:
  explicit ClothWorld(const ClothWorldSettings& settings);
  ~ClothWorld();
  ClothWorld(const ClothWorld&) = delete;
  ClothWorld& operator=(const ClothWorld&) = delete;

  /// A towel's cloth laid flat, towel coordinates (0,0), (width,0), (0,length) and
  /// (width,length) at c00, c10, c01 and c11; nothing held. Its index, from 0.
  int add_cloth(const TowelSpec& towel, const cv::Vec3d& c00, const cv::Vec3d& c10, const cv::Vec3d& c01,
                const cv::Vec3d& c11);
  /// A fixed box that the cloth lies on and does not enter: a table, the floor, a rigid object
  /// at rest. `rotation` turns the box's own axes (along which `half_size` is) into the world's.
  void add_box(const cv::Vec3d& centre, const cv::Vec3d& half_size, const cv::Matx33d& rotation = cv::Matx33d::eye());
  /// A fixed cylinder, its axis along its own z, turned into the world's by `rotation`: a can,
  /// a bottle's body, a cup.
  void add_cylinder(const cv::Vec3d& centre, double radius, double half_height, const cv::Matx33d& rotation);

  int cloths() const;
  int nodes(int cloth) const;
  /// The cloth's node grid: nx nodes along u, ny along v, numbered row by row from corner 0.
  int grid_nx(int cloth) const;
  int grid_ny(int cloth) const;
  const TowelSpec& towel(int cloth) const;
  cv::Vec3d position(int cloth, int node) const;
  cv::Vec3d velocity(int cloth, int node) const;
  void set_velocity(int cloth, int node, const cv::Vec3d& v);
  /// Towel coordinates of a node, metres.
  cv::Vec2d uv(int cloth, int node) const;

  /// From now on the node has no mass and moves only where steer() sends it.
  void hold(int cloth, int node);
  /// The node has its mass again and falls with the rest.
  void release(int cloth, int node);
  bool held(int cloth, int node) const;
  /// Where a held node is to be at the end of the next step (it stays where it is without).
  void steer(int cloth, int node, const cv::Vec3d& target);

  /// One time step: bending, Bullet's links, contacts and air, then thickness.
  void step();
  double simulated_s() const { return simulated_s_; }
  const ClothWorldSettings& settings() const { return settings_; }

  ClothMesh mesh(int cloth) const;
  /// Largest speed of a free node now, over every cloth, m/s: how settled they are.
  double max_speed() const;
  double mean_speed() const;
  /// Node pairs pushed apart by the thickness so far.
  uint64_t self_contacts() const;

 private:
  struct Bullet;
  struct Cloth;
  // A fixed solid: a box (half sizes along its axes) or a cylinder (radius, radius, half height).
  struct Solid {
    bool cylinder = false;
    cv::Vec3d centre, half;
    cv::Matx33d rotation;  // its axes into the world's
  };
  void keep_thickness();
  void keep_out_of_solids();
  std::vector<Solid> solids_;
  std::unique_ptr<Bullet> bullet_;
  std::vector<std::unique_ptr<Cloth>> cloths_;
  ClothWorldSettings settings_;
  double simulated_s_ = 0;
  uint64_t self_contacts_ = 0;
};

/// Node spacing of a towel's cloth: its longer side over its resolution.
double node_spacing(const TowelSpec& towel);
/// Towel coordinates of corner k (0..3, taken mod 4).
cv::Vec2d corner_uv(const TowelSpec& towel, int k);

}  // namespace graspflow::sim
