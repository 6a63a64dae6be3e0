#include "cli/progress.h"

#include <cstdio>

namespace graspflow::cli {

ProgressLine::ProgressLine(const Scheduler& scheduler) : scheduler_(scheduler) {
  thread_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!cv_.wait_for(lock, std::chrono::milliseconds(200), [this] { return done_; })) draw();
  });
}

ProgressLine::~ProgressLine() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  cv_.notify_all();
  thread_.join();
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

void ProgressLine::draw() {
  const Progress p = scheduler_.progress();
  const double fps = p.elapsed_seconds > 0 ? static_cast<double>(p.completed) / p.elapsed_seconds : 0;
  std::fprintf(stderr, "\r\033[Kframes %llu | %.1f frames/s | in flight %llu | dropped %llu | failed %llu",
               static_cast<unsigned long long>(p.completed), fps,
               static_cast<unsigned long long>(p.in_flight), static_cast<unsigned long long>(p.dropped),
               static_cast<unsigned long long>(p.failed));
  std::fflush(stderr);
}

}  // namespace graspflow::cli
