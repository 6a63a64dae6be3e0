#include "world/client.h"

#include "graspflow_msgs/world_request_t.hpp"

namespace graspflow::world {

WorldClient::WorldClient(std::shared_ptr<bus::LcmBus> bus, std::string prefix)
    : bus_(std::move(bus)), prefix_(std::move(prefix)), next_request_(bus::now_utime()) {
  status_sub_ = bus_->subscribe<graspflow_msgs::world_status_t>(
      prefix_ + "_STATUS", [this](const graspflow_msgs::world_status_t& m, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        status_ = m;
        changed_.notify_all();
      });
  truth_sub_ = bus_->subscribe<graspflow_msgs::world_truth_t>(
      prefix_ + "_TRUTH", [this](const graspflow_msgs::world_truth_t& m, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        truth_ = m;
        if (m.frame != 0) picture_truth_ = m;
        changed_.notify_all();
      });
}

Status WorldClient::connect(double timeout_s) {
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return status_ && truth_; }))
    return Status::error("no status and truth on " + prefix_ + "_STATUS and " + prefix_ + "_TRUTH within " +
                         std::to_string(timeout_s) + " s (is graspflow-world running?)");
  return Status::ok();
}

Result<graspflow_msgs::world_truth_t> WorldClient::request(double mm, double max_s, const std::string& camera,
                                                           double timeout_s) {
  graspflow_msgs::world_request_t r{};
  r.request_id = ++next_request_;
  r.header.seq = r.request_id;
  r.header.utime = bus::now_utime();
  r.header.sender = "graspflow world client";
  r.camera = camera;
  r.settle_mm = mm;
  r.settle_max_s = max_s;
  bus_->publish(prefix_ + "_REQUEST", r);
  double done_at = 0;
  int64_t frame = 0;
  {
    std::unique_lock lock(mutex_);
    if (!changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                           [&] { return status_ && status_->last_request_id == r.request_id; }))
      return Status::error("the world did not do request " + std::to_string(r.request_id) + " within " +
                           std::to_string(timeout_s) + " s");
    done_at = status_->simulated_s;
    frame = status_->last_frame;
    if (!camera.empty()) {
      // The truth of the picture itself, which names its frame: the world's periodic truths
      // (frame 0) come between, and the latest of those may already be newer.
      if (!changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                             [&] { return picture_truth_ && picture_truth_->frame >= frame; }))
        return Status::error("no truth of frame " + std::to_string(frame) + " from the world within " +
                             std::to_string(timeout_s) + " s");
      return *picture_truth_;
    }
  }
  return truth_after(done_at);
}

Result<graspflow_msgs::world_truth_t> WorldClient::truth_after(double simulated_s, double timeout_s) {
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                         [&] { return truth_ && truth_->simulated_s >= simulated_s; }))
    return Status::error("no truth from the world's " + std::to_string(simulated_s) + " s on within " +
                         std::to_string(timeout_s) + " s");
  return *truth_;
}

std::optional<graspflow_msgs::world_status_t> WorldClient::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

cv::Vec2d node_uv(const graspflow_msgs::towel_truth_t& t, int i) {
  const int ix = i % t.nx, iy = i / t.nx;
  return {ix * t.width_m / std::max(1, t.nx - 1), iy * t.length_m / std::max(1, t.ny - 1)};
}

cv::Vec3d node_position(const graspflow_msgs::towel_truth_t& t, int i) {
  const auto& p = t.nodes[static_cast<size_t>(i)];
  return {p[0], p[1], p[2]};
}

cv::Vec3d corner_position(const graspflow_msgs::towel_truth_t& t, int k) {
  return {t.corners[k][0], t.corners[k][1], t.corners[k][2]};
}

}  // namespace graspflow::world
