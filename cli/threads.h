// Threads for the commands that work through many files at once (synth, tactile, garments).
#pragma once

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/diagnostics.h"

namespace graspflow::cli {

/// `threads` when positive, else one per core.
inline int threads_or_cores(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs job(i) for i in [0, count) on `threads` threads; the first error stops the rest and is
/// returned.
inline Status for_each_index(int count, int threads, const std::function<Status(int)>& job) {
  std::atomic<int> next{0};
  std::mutex mutex;
  Status first = Status::ok();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (int i = next++; i < count; i = next++) {
        Status s = job(i);
        if (!s.is_ok()) {
          std::lock_guard<std::mutex> lock(mutex);
          if (first.is_ok()) first = s;
          next = count;
        }
      }
    });
  for (auto& t : pool) t.join();
  return first;
}

}  // namespace graspflow::cli
