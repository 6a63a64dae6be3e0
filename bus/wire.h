// LCM's wire format by hand, for the messages that carry megabytes in one byte array (an
// image_t's rows, a part_frame_t's payloads): encoded with the bulk written once from where it
// lies, and read with the bulk left where it lies.
//
// LCM's generated code copies a byte array into a std::vector on both sides (zeroing it
// first when it decodes), and bus::decode_message encodes a decoded message again to compare:
// a 12 MB frame between the parts of a split graph was copied seven times on its way. Here
// the sender writes one buffer (the rows copied in once) and the receiver reads the fields
// in place; every field but the bulk is checked as decode_message checks it (bounds, the
// type's hash, a canonical encoding: each field's bytes are what LCM would write for its
// value), so a message this reader accepts is one decode_message accepts, with the same
// fields (tests/lcm/wire_test.cc holds the two to that).
//
//   std::vector<uint8_t> out;
//   wire::append(image_without_rows, out);       // size 0, data empty
//   wire::set_blob(out, rows, n);                // the rows after it, its size field made n
//
//   wire::Reader r(bytes, length);
//   r.hash<graspflow_msgs::image_t>();
//   r.nested(m.header); m.width = r.int32(); ...; const uint8_t* rows = r.blob(r.int32());
//   if (Status s = r.finish(); !s.is_ok()) ...   // malformed, or not canonical
#pragma once

#include <lcm/lcm_coretypes.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "engine/diagnostics.h"

namespace graspflow::bus::wire {

/// Appends `m`'s encoding to `out`, with its type's hash (as LCM publishes a message) or
/// without (as one inside another).
template <class Msg>
void append(const Msg& m, std::vector<uint8_t>& out, bool with_hash = true) {
  const size_t at = out.size();
  const int n = with_hash ? m.getEncodedSize() : m._getEncodedSizeNoHash();
  out.resize(at + static_cast<size_t>(n));
  if (with_hash)
    m.encode(out.data(), static_cast<int>(at), n);
  else
    m._encodeNoHash(out.data(), static_cast<int>(at), n);
}

/// `out` ends with an int32 (an array's count, a byte array's size, encoded as 0 by append()):
/// it becomes `v`.
inline void set_last_int32(std::vector<uint8_t>& out, int32_t v) {
  __int32_t_encode_array(out.data(), static_cast<int>(out.size() - 4), 4, &v, 1);
}

/// A message whose last fields are `int32_t size; byte data[size]` was appended to `out` with
/// size 0, and `at` was out.size() then: what `out` gained since is its data, and its size
/// says so.
inline void end_blob(std::vector<uint8_t>& out, size_t at) {
  const auto size = static_cast<int32_t>(out.size() - at);
  __int32_t_encode_array(out.data(), static_cast<int>(at - 4), 4, &size, 1);
}

/// The same, the data being `n` bytes at `data`.
inline void set_blob(std::vector<uint8_t>& out, const void* data, size_t n) {
  const size_t at = out.size();
  out.resize(at + n);
  if (n) std::memcpy(out.data() + at, data, n);
  end_blob(out, at);
}

/// Reads fields in order from an encoded message. After the first fault every read returns a
/// zero value and finish() says what the fault was.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(static_cast<int>(size)) {
    if (size > static_cast<size_t>(INT32_MAX)) fail("malformed", std::to_string(size) + " bytes");
  }

  /// The type's hash, as a published message starts.
  template <class Msg>
  void hash() {
    if (int64() != Msg::getHash() && ok())
      fail("malformed", std::string("does not decode as ") + Msg::getTypeName() + ": another type's hash");
  }
  int32_t int32() { return number<int32_t>(); }
  int64_t int64() { return number<int64_t>(); }
  /// 0 or 1: LCM writes nothing else for a boolean.
  bool boolean() {
    const auto b = number<int8_t>();
    if (b != 0 && b != 1) fail("non_canonical", "a boolean of " + std::to_string(b));
    return b == 1;
  }
  /// A string: its length with the closing NUL, its bytes, the NUL, and no NUL before it (LCM
  /// encodes a std::string up to its first NUL).
  std::string string() {
    const int32_t n = int32();
    if (!ok()) return {};
    if (n < 1 || n > size_ - pos_) {
      fail("malformed",
           "a string of " + std::to_string(n) + " bytes where " + std::to_string(size_ - pos_) + " remain");
      return {};
    }
    const char* s = reinterpret_cast<const char*>(data_ + pos_);
    if (s[n - 1] != '\0' || std::memchr(s, '\0', static_cast<size_t>(n - 1)))
      fail("non_canonical", "a string not ended by its only NUL");
    pos_ += n;
    return ok() ? std::string(s, static_cast<size_t>(n - 1)) : std::string();
  }
  /// A message inside this one, decoded by LCM and held to its canonical encoding.
  template <class Msg>
  void nested(Msg& m) {
    if (!ok()) return;
    const int used = m._decodeNoHash(data_, pos_, size_ - pos_);
    if (used < 0) {
      fail("malformed", std::string("does not decode as ") + Msg::getTypeName());
      return;
    }
    std::vector<uint8_t> again;
    append(m, again, false);
    if (static_cast<int>(again.size()) != used || std::memcmp(again.data(), data_ + pos_, again.size()) != 0)
      fail("non_canonical", std::string(Msg::getTypeName()) + " re-encodes to other bytes than those received");
    pos_ += used;
  }
  /// `n` bytes where they lie (nullptr for none, or after a fault).
  const uint8_t* blob(int32_t n) {
    if (!ok()) return nullptr;
    if (n < 0 || n > size_ - pos_) {
      fail("malformed",
           "an array of " + std::to_string(n) + " bytes where " + std::to_string(size_ - pos_) + " remain");
      return nullptr;
    }
    const uint8_t* p = data_ + pos_;
    pos_ += n;
    return n ? p : nullptr;
  }

  bool ok() const { return why_.is_ok(); }
  /// Ok when every read was, and the message used every byte (decode_message's rule).
  Status finish() const {
    if (ok() && pos_ != size_)
      return Status::refused("non_canonical",
                             std::to_string(size_) + " bytes, of which the message is " + std::to_string(pos_));
    return why_;
  }

 private:
  template <class T>
  T number() {
    if (!ok()) return 0;
    if (static_cast<int>(sizeof(T)) > size_ - pos_) {
      fail("malformed", "the message ends inside a field");
      return 0;
    }
    uint64_t v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v = (v << 8) | data_[pos_ + static_cast<int>(i)];  // big-endian
    pos_ += static_cast<int>(sizeof(T));
    return static_cast<T>(v);
  }
  void fail(const char* reason, std::string what) {
    if (ok()) why_ = Status::refused(reason, std::move(what));
  }

  const uint8_t* data_;
  int size_;
  int pos_ = 0;
  Status why_ = Status::ok();
};

}  // namespace graspflow::bus::wire
