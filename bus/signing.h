// Command authentication: an HMAC-SHA256 over a command, with a key shared by the planner and
// the drivers through a key file (docs/lcm.md, "Signed commands").
//
// A command type has a `byte hmac[32]` field. The MAC covers the command encoded as LCM encodes
// it (its type fingerprint included) with that field all zero, so any change to any field, or
// a message of another type, fails verification.
//
// Key file: the key as hexadecimal on its first line, at least 32 bytes (64 digits); `graspflow
// keygen FILE` writes one from the system's random source, readable by its owner only.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/diagnostics.h"

namespace graspflow::bus {

using Mac = std::array<uint8_t, 32>;

class CommandKey {
 public:
  /// The key in `path`, or an error naming the file and what is wrong with it.
  static Result<CommandKey> load(const std::string& path);
  /// A fresh random key as the key file holds it (64 hexadecimal digits and a newline).
  static Result<std::string> generate_file_text();
  explicit CommandKey(std::vector<uint8_t> bytes) : bytes_(std::move(bytes)) {}

  Mac mac(const void* data, size_t size) const;

  /// Fills msg.hmac.
  template <class Msg>
  void sign(Msg& msg) const {
    const Mac m = mac_of(msg);
    std::copy(m.begin(), m.end(), msg.hmac);
  }
  /// True when msg.hmac is the MAC of msg under this key (compared in constant time).
  template <class Msg>
  bool verify(const Msg& msg) const {
    return equal(mac_of(msg), msg.hmac);
  }

 private:
  template <class Msg>
  Mac mac_of(const Msg& msg) const {
    Msg zeroed = msg;
    std::fill(std::begin(zeroed.hmac), std::end(zeroed.hmac), 0);
    std::vector<uint8_t> buf(static_cast<size_t>(zeroed.getEncodedSize()));
    zeroed.encode(buf.data(), 0, static_cast<int>(buf.size()));
    return mac(buf.data(), buf.size());
  }
  static bool equal(const Mac& a, const uint8_t* b);

  std::vector<uint8_t> bytes_;
};

/// True when every byte of the MAC field is zero: the sender did not sign at all.
template <class Msg>
bool unsigned_command(const Msg& msg) {
  for (uint8_t b : msg.hmac)
    if (b != 0) return false;
  return true;
}

}  // namespace graspflow::bus
