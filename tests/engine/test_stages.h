// Probe stages for the engine tests, registered as test.*: each records what the engine
// handed it under the key given by its `log` parameter, so a test can assert on it.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "engine/packet.h"
#include "engine/provenance.h"

namespace graspflow::testing {

/// The packets test.keep kept, by log key, in frame order. Thread-safe.
class PacketLog {
 public:
  static PacketLog& get();
  void keep(const std::string& key, const Packet& packet);
  std::vector<Packet> packets(const std::string& key);
  void clear();

 private:
  std::mutex mutex_;
  std::map<std::string, std::vector<Packet>> packets_;
};

/// What the probes saw, by log key. Thread-safe.
class ProbeLog {
 public:
  static ProbeLog& get();
  void clear();
  void record(const std::string& key, std::vector<uint64_t> entry);
  std::vector<std::vector<uint64_t>> entries(const std::string& key);
  /// Concurrency gauges: enter() returns how many are inside now; max_inside() the high water.
  int enter(const std::string& key);
  void leave(const std::string& key);
  int max_inside(const std::string& key);

 private:
  std::mutex mutex_;
  std::map<std::string, std::vector<std::vector<uint64_t>>> entries_;
  std::map<std::string, int> inside_;
  std::map<std::string, int> max_inside_;
};

/// The provenance test.provenance saw on each frame, by log key, with the frame's seq.
/// Thread-safe.
class ProvenanceLog {
 public:
  static ProvenanceLog& get();
  void clear();
  void record(const std::string& key, uint64_t seq, Provenance p);
  std::map<uint64_t, Provenance> frames(const std::string& key);

 private:
  std::mutex mutex_;
  std::map<std::string, std::map<uint64_t, Provenance>> frames_;
};

}  // namespace graspflow::testing
