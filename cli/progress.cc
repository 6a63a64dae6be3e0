#include "cli/progress.h"

#include <unistd.h>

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

namespace graspflow::cli {

CountProgress::CountProgress(std::string label, uint64_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), shown_(isatty(STDERR_FILENO) != 0) {
  step(0);
}

CountProgress::~CountProgress() {
  if (!shown_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

void CountProgress::step(uint64_t n) {
  std::lock_guard lock(mutex_);
  done_ += n;
  if (!shown_) return;
  std::fprintf(stderr, "\r\033[K%s: %llu/%llu %s", label_.c_str(), static_cast<unsigned long long>(done_),
               static_cast<unsigned long long>(total_), unit_.c_str());
  std::fflush(stderr);
}

}  // namespace graspflow::cli
