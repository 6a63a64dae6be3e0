// The side of graspflow-world a procedure talks to (docs/world.md): requests that let the cloth
// settle or take a picture, each waited for until the world's status says it is done, and the
// ground truth after it. Procedures and evaluations judge by this truth; perception never reads
// it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "bus/bus.h"
#include "engine/diagnostics.h"
#include "graspflow_msgs/world_status_t.hpp"
#include "graspflow_msgs/world_truth_t.hpp"

namespace graspflow::world {

class WorldClient {
 public:
  WorldClient(std::shared_ptr<bus::LcmBus> bus, std::string prefix = "WORLD");
  /// Waits for the world's first status and truth.
  Status connect(double timeout_s = 10);
  /// Lets the cloth settle (no node faster than `mm` a step, at most `max_s` simulated
  /// seconds), then takes a picture with `camera` unless it is empty; waits until the world
  /// says it is done, and for a truth from after it, which it returns: with a camera, the
  /// truth of that picture, whose `frame` its images carry.
  Result<graspflow_msgs::world_truth_t> request(double mm, double max_s, const std::string& camera = "",
                                                double timeout_s = 60);
  /// The first truth of the world's clock at `simulated_s` or later; waits for one.
  Result<graspflow_msgs::world_truth_t> truth_after(double simulated_s, double timeout_s = 10);
  std::optional<graspflow_msgs::world_status_t> status() const;

 private:
  std::shared_ptr<bus::LcmBus> bus_;
  std::string prefix_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<graspflow_msgs::world_status_t> status_;
  std::optional<graspflow_msgs::world_truth_t> truth_;
  std::optional<graspflow_msgs::world_truth_t> picture_truth_;  ///< the latest that names a frame
  int64_t next_request_;
  bus::LcmBus::Subscription status_sub_, truth_sub_;
};

/// A towel's node `i` in towel coordinates (u across, v along, metres), from its grid.
cv::Vec2d node_uv(const graspflow_msgs::towel_truth_t& towel, int i);
cv::Vec3d node_position(const graspflow_msgs::towel_truth_t& towel, int i);
cv::Vec3d corner_position(const graspflow_msgs::towel_truth_t& towel, int k);

}  // namespace graspflow::world
