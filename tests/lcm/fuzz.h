// Malformed packets for the decode fuzz tests: from a valid encoding of a message, byte
// flips, cuts, growths and random bytes after the type's fingerprint, and the 28-byte packet
// whose string length field is zero (LCM 1.3.1's decoder throws on it).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace graspflow::testing {

/// Packets per channel in the live fuzz tests: issue 21's 100,000, in the plain suite. Under
/// ThreadSanitizer the same tests look for races, not volume, and every packet costs ten times
/// as much: 10,000 there keeps the suite in its time budget.
#ifdef __SANITIZE_THREAD__
inline constexpr int kLiveFuzzPackets = 10000;
#else
inline constexpr int kLiveFuzzPackets = 100000;
#endif

template <class Msg>
std::vector<uint8_t> encoded(const Msg& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

/// The i-th malformed variant of `valid` (a valid encoding, fingerprint first).
inline std::vector<uint8_t> malformed_variant(const std::vector<uint8_t>& valid, uint64_t i, std::mt19937_64& rng) {
  std::vector<uint8_t> out = valid;
  std::uniform_int_distribution<int> byte(0, 255);
  switch (i % 5) {
    case 0: {  // a few bytes flipped, anywhere after the fingerprint
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips && out.size() > 8; ++k) out[8 + rng() % (out.size() - 8)] = static_cast<uint8_t>(byte(rng));
      break;
    }
    case 1:  // cut short
      out.resize(rng() % out.size());
      break;
    case 2: {  // bytes appended
      const size_t extra = 1 + rng() % 64;
      for (size_t k = 0; k < extra; ++k) out.push_back(static_cast<uint8_t>(byte(rng)));
      break;
    }
    case 3: {  // the fingerprint, then random bytes
      out.resize(8);
      const size_t tail = rng() % 256;
      for (size_t k = 0; k < tail; ++k) out.push_back(static_cast<uint8_t>(byte(rng)));
      break;
    }
    case 4: {  // a 32-bit field (a length, a count) set to 0, -1, a huge or a random value
      if (out.size() < 12) break;
      const size_t at = 8 + rng() % (out.size() - 11);
      const uint32_t values[] = {0u, 0xffffffffu, 0x7fffffffu, static_cast<uint32_t>(rng())};
      const uint32_t v = values[rng() % 4];
      for (int k = 0; k < 4; ++k) out[at + k] = static_cast<uint8_t>(v >> (24 - 8 * k));
      break;
    }
  }
  return out;
}

/// The 28-byte packet of issue 21: a header_t-led message's fingerprint, seq and utime, then
/// the sender's length field 0 (a length counts the string's NUL, so 0 is impossible).
inline std::vector<uint8_t> zero_length_string(const std::vector<uint8_t>& valid) {
  std::vector<uint8_t> out(valid.begin(), valid.begin() + 24);
  out.resize(28, 0);
  return out;
}

/// Publishes the 28-byte packet and `count` malformed variants of `valid` on `channel`, pausing
/// 1 ms every `burst` packets so that the receivers (and the socket's buffer) keep up.
template <class Bus>
void flood(Bus& bus, const std::string& channel, const std::vector<uint8_t>& valid, int count, std::mt19937_64& rng,
           int burst = 50) {
  const auto zero = zero_length_string(valid);
  bus.publish_raw(channel, zero.data(), static_cast<unsigned>(zero.size()));
  for (int i = 0; i < count; ++i) {
    const auto packet = malformed_variant(valid, static_cast<uint64_t>(i), rng);
    bus.publish_raw(channel, packet.data(), static_cast<unsigned>(packet.size()));
    if (i % burst == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

/// The same with only the variants that can never decode (cut short, bytes appended): for a
/// channel where a packet that decodes would be acted on (a frame, a world request).
template <class Bus>
void flood_undecodable(Bus& bus, const std::string& channel, const std::vector<uint8_t>& valid, int count,
                       std::mt19937_64& rng, int burst = 500) {
  for (int i = 0; i < count; ++i) {
    const auto packet = malformed_variant(valid, static_cast<uint64_t>(5 * (i / 2) + 1 + i % 2), rng);
    bus.publish_raw(channel, packet.data(), static_cast<unsigned>(packet.size()));
    if (i % burst == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace graspflow::testing
