// Waiting for something another thread or process does, in the LCM tests: messages arrive on
// their own schedule, so a test polls for the state it expects up to a limit instead of sleeping
// a fixed time.
#pragma once

#include <chrono>
#include <thread>

namespace graspflow::testing {

/// Polls `done` every `period` until it holds or `limit` has passed; its last answer. A `done`
/// that publishes (a request sent again until answered) wants a longer period than 5 ms.
template <class F>
bool eventually(F done, std::chrono::milliseconds limit = std::chrono::milliseconds(3000),
                std::chrono::milliseconds period = std::chrono::milliseconds(5)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(period);
  }
  return done();
}

}  // namespace graspflow::testing
