// A towel simulated as cloth with Bullet's soft bodies, held by a gripper.
//
// The cloth is a patch of nodes joined by stretch links, bent as a thin plate of the towel's
// bending length (integrated implicitly), with stiffer links along its sewn hems, and self-collision
// (nodes far apart on the cloth are kept a thickness apart in space) so that the cloth folds
// over itself instead of passing through, as a real towel does. The gripper holds the nodes
// within GripSpec::radius_m of the grip: they have no mass and move only as the gripper moves
// them.
//
// A scene is made in steps a caller drives: drop() lets the towel fall from a random flat pose
// and settle under the grip; turn() rotates the grip about the vertical axis through it, slowly,
// then lets the cloth settle. Nothing else decides when the towel turns, so the views can be
// taken on a fixed schedule (capture.synthetic_towel) or when an arm says it has turned.
//
// Deterministic: the same specs and seed give the same meshes, bit for bit, on one build.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sim/cloth_world.h"
#include "sim/towel.h"

namespace graspflow::sim {

struct SimSettings {
  double time_step_s = 1.0 / 240;
  double drop_s = 3.0;         ///< settling time after the drop
  double turn_s = 0.4;         ///< time a 12-degree turn takes
  double settle_s = 1.2;       ///< settling time after each turn
  double air_damping = 0.02;   ///< Bullet's kDP
  double thickness = 0.75;     ///< self-collision distance, in node spacings; 0 turns it off
};

class ClothSim {
 public:
  ClothSim(const TowelSpec& towel, const GripSpec& grip, const SimSettings& settings, uint64_t seed);
  ~ClothSim();
  ClothSim(const ClothSim&) = delete;
  ClothSim& operator=(const ClothSim&) = delete;

  /// Lays the towel flat at a random tilt below the grip and lets it fall and settle.
  void drop();
  /// Turns the grip by `degrees` about the vertical axis through it, then lets the cloth settle.
  void turn(double degrees);
  /// The grip's rotation so far, degrees.
  double rotation_deg() const { return rotation_deg_; }
  /// Simulated seconds so far.
  double simulated_s() const { return simulated_s_; }
  /// Largest node speed now, m/s: how settled the cloth is.
  double max_speed() const;
  double mean_speed() const;
  /// Node pairs pushed apart by self-collision so far.
  uint64_t self_contacts() const;

  ClothMesh mesh() const;

  /// Peirce's cantilever test (ASTM D1388) on a strip of the towel's cloth as this simulation
  /// bends it: a strip two node spacings wide, held flat at one end, `overhang_m` of it sticking
  /// out, sags under its weight for `settle_s`; from the angle theta below horizontal of the
  /// chord from the clamp to the free end, the bending length l (cos(theta/2) / (8 tan theta))^(1/3)
  /// (l the overhang). What TowelSpec::bending_length_m asks for, measured.
  static double cantilever_bending_length(const TowelSpec& towel, double overhang_m,
                                          const SimSettings& settings = {}, double settle_s = 4.0);

 private:
  void step(int steps, double turn_rate_deg_per_s);
  std::unique_ptr<ClothWorld> world_;
  int cloth_ = 0;
  std::vector<int> held_;                 // the nodes the grip holds
  std::vector<cv::Vec3d> held_offset_;    // theirs from the grip, before any turn
  TowelSpec towel_;
  GripSpec grip_;
  SimSettings settings_;
  uint64_t seed_;
  double rotation_deg_ = 0;
  double simulated_s_ = 0;
};

}  // namespace graspflow::sim
