// Packet: an immutable payload shared between the stages that read it.
//
// A stage's output is wrapped once in a Packet and handed to every consumer without a copy
// (shared ownership of a const value). The packet carries the sequence number of the frame it
// belongs to and that frame's capture time, so a windowed input can tell its entries apart.
//
// Payload types are named for port checking and for `graspflow stages`:
//
//   struct Tick { uint64_t value; };
//   GRASPFLOW_PORT_TYPE(Tick, "tick")
//
// A graph file that connects an output of one type to an input of another is rejected when
// it is loaded, with both names in the message.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <typeinfo>

namespace graspflow {

using Clock = std::chrono::steady_clock;

/// Specialised by GRASPFLOW_PORT_TYPE for every type that may travel on a port.
template <class T>
struct PortTypeName;

/// The type of a port: a readable name and the C++ type behind it.
struct PortType {
  std::string name;
  std::type_index index = typeid(void);

  /// The wildcard accepted by an input that takes any payload (a sink, a recorder).
  static PortType any() { return {"any", typeid(void)}; }
  bool is_any() const { return index == typeid(void); }

  template <class T>
  static PortType of() {
    return {PortTypeName<T>::value, typeid(T)};
  }
};

class Packet {
 public:
  Packet() = default;

  template <class T>
  static Packet make(T value, uint64_t seq, Clock::time_point capture_time) {
    Packet p;
    p.data_ = std::make_shared<const T>(std::move(value));
    p.type_ = typeid(T);
    p.seq_ = seq;
    p.capture_time_ = capture_time;
    return p;
  }

  /// The same payload, shared, as frame `seq`'s: for a payload made before its frame was (a
  /// split graph's receiver decodes a frame's payloads as they arrive, split/link.h).
  Packet as_frame(uint64_t seq, Clock::time_point capture_time) const {
    Packet p = *this;
    p.seq_ = seq;
    p.capture_time_ = capture_time;
    return p;
  }

  /// True when the frame carried nothing on this port.
  bool empty() const { return data_ == nullptr; }
  uint64_t seq() const { return seq_; }
  Clock::time_point capture_time() const { return capture_time_; }
  std::type_index type() const { return type_; }

  template <class T>
  const T& get() const {
    if (empty()) throw std::logic_error("packet of frame " + std::to_string(seq_) + " is empty");
    if (type_ != typeid(T))
      throw std::logic_error(std::string("packet holds ") + type_.name() + ", asked for " +
                             typeid(T).name());
    return *static_cast<const T*>(data_.get());
  }

 private:
  std::shared_ptr<const void> data_;
  std::type_index type_ = typeid(void);
  uint64_t seq_ = 0;
  Clock::time_point capture_time_{};
};

}  // namespace graspflow

#define GRASPFLOW_PORT_TYPE(CPP_TYPE, NAME)   \
  template <>                                 \
  struct graspflow::PortTypeName<CPP_TYPE> {  \
    static constexpr const char* value = NAME; \
  };
