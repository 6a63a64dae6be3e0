// Stage: the unit of work in a graph.
//
// Lifecycle, in this order, each call on one thread at a time:
//   open(params)   once, before the first frame, with every parameter checked against the
//                  contract; refuse with an error (a file that cannot be read, say).
//   process(frame) once per frame. A parallel stage may be called for several frames at once
//                  from different workers and must not keep state between frames. A serial
//                  stage is called for one frame at a time, in increasing sequence number, and
//                  may keep state. Return an error to fail this frame; the graph's error policy
//                  then drops the frame or stops the run. An exception is caught and treated
//                  the same way.
//   close()        once, after the last frame has drained.
//   tick()         for a stage whose tick_period() is not zero: every period from open() until
//                  close(), on an engine thread, never at once with another call into the
//                  stage (the engine serialises every call into a ticking stage). It acts
//                  between frames: resends a command a driver has not taken up, times a step
//                  out, beats a heartbeat. After the last frame the engine keeps ticking until
//                  busy() is false, then closes the stage. An error from tick() is the
//                  stage's failure between frames: reported, and under on_error: stop the end
//                  of the run.
//   report()       once, after close(): what the stage has to tell the person who ran the
//                  graph (what it found, where it wrote files), printed after the run's
//                  figures. Empty for most stages.
//
// A stage that fails to open is never processed, closed nor asked for its report.
//
// A stage knows nothing of threads, queues or other stages: it reads its inputs from the
// FrameContext and writes its outputs there. An output left unwritten carries nothing for the
// frame; stages that require it are then skipped for that frame, which still completes.
//
// A source is a stage without inputs. It runs on the thread that runs the graph, one frame per
// process() call, and says end_of_stream() when it has no more.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/contract.h"
#include "engine/diagnostics.h"
#include "engine/packet.h"
#include "engine/params.h"
#include "engine/provenance.h"
#include "engine/stop_signal.h"

namespace graspflow {

/// What process() sees of one frame. It refers to the stage's contract, which must outlive it
/// (the registry's does).
class FrameContext {
 public:
  FrameContext(const Contract& contract, uint64_t seq, Clock::time_point capture_time,
               std::vector<std::vector<Packet>> inputs, StopSignal* stop)
      : contract_(contract),
        seq_(seq),
        source_seq_(seq),
        capture_time_(capture_time),
        inputs_(std::move(inputs)),
        outputs_(contract.outputs.size()),
        stop_(stop) {}

  /// The engine's number for the frame: 0, 1, 2... in the order the source made them.
  uint64_t seq() const { return seq_; }
  /// The number the frame's source gave it (a camera's header.seq, which capture.lcm passes
  /// on), else seq(). It is what the frame is called outside this process: publish.lcm stamps
  /// it into header_t.seq, so that whoever took a picture can find its results, even when a
  /// picture never reached the graph.
  uint64_t source_seq() const { return source_seq_; }
  Clock::time_point capture_time() const { return capture_time_; }
  /// For a stage whose contract reads_provenance(): the frame's capture time and every stage
  /// call on it that had ended when this one began, in this process and in those it came
  /// through (engine/provenance.h). Empty for other stages.
  const Provenance& provenance() const { return provenance_; }

  /// A required input's payload for this frame (for a window, the newest entry).
  template <class T>
  const T& in(std::string_view port) const {
    return newest(port).template get<T>();
  }
  /// An optional input's payload, or nullptr when it carries nothing or is unconnected.
  template <class T>
  const T* in_optional(std::string_view port) const {
    const auto& w = inputs_[input_slot(port)];
    return w.empty() || w.back().empty() ? nullptr : &w.back().template get<T>();
  }
  /// A windowed input: the packets of up to `window` most recent frames of the stream, oldest
  /// first, the current frame's last. Fewer at the start of a stream or after dropped frames.
  const std::vector<Packet>& window(std::string_view port) const {
    return inputs_[input_slot(port)];
  }
  /// The packet itself, for stages that pass payloads on without knowing their type.
  const Packet& packet(std::string_view port) const { return newest(port); }
  /// The same for an optional input: nullptr when it carries nothing or is unconnected.
  const Packet* packet_optional(std::string_view port) const {
    const auto& w = inputs_[input_slot(port)];
    return w.empty() || w.back().empty() ? nullptr : &w.back();
  }

  template <class T>
  void out(std::string_view port, T value) {
    int i = output_slot(port);
    if (contract_.outputs[i].type.index != typeid(T))
      throw std::logic_error("output '" + std::string(port) + "' is declared as " +
                             contract_.outputs[i].type.name);
    outputs_[i] = Packet::make<T>(std::move(value), seq_, capture_time_);
  }

  /// A payload already made into a packet, for a stage that makes packets of any type (the
  /// receiving end of a split graph's link, split/link.h); it must be of the output's type.
  void out_packet(int output, Packet packet) {
    if (packet.type() != contract_.outputs.at(output).type.index)
      throw std::logic_error("output '" + contract_.outputs[output].name + "' is declared as " +
                             contract_.outputs[output].type.name);
    outputs_[output] = std::move(packet);
  }
  const PortType& output_type(int output) const { return contract_.outputs.at(output).type; }

  // --- for sources ---------------------------------------------------------------------
  void end_of_stream() { end_of_stream_ = true; }
  bool at_end_of_stream() const { return end_of_stream_; }
  void set_capture_time(Clock::time_point t) { capture_time_ = t; }
  /// A source that reads numbered frames names each; the engine hands it on to every stage.
  void set_source_seq(uint64_t n) { source_seq_ = n; }
  /// A source that reads frames another process sent with their provenance (capture.lcm)
  /// continues that record: this process's calls are added to it, and its capture time is
  /// the frame's. (The engine hands the record to a stage that reads it the same way.)
  void continue_provenance(Provenance p) { provenance_ = std::move(p); }
  bool stop_requested() const { return stop_ && stop_->requested(); }
  /// Sleeps until `deadline` (a source pacing itself); false when the run is stopping.
  bool sleep_until(Clock::time_point deadline) { return stop_ ? stop_->sleep_until(deadline) : true; }

  /// The outputs written, one slot per declared output; read by the engine after process().
  std::vector<Packet>& outputs() { return outputs_; }

 private:
  int input_slot(std::string_view port) const {
    for (size_t i = 0; i < contract_.inputs.size(); ++i)
      if (contract_.inputs[i].name == port) return static_cast<int>(i);
    throw std::logic_error("no input '" + std::string(port) + "' in " + contract_.type);
  }
  int output_slot(std::string_view port) const {
    for (size_t i = 0; i < contract_.outputs.size(); ++i)
      if (contract_.outputs[i].name == port) return static_cast<int>(i);
    throw std::logic_error("no output '" + std::string(port) + "' in " + contract_.type);
  }
  const Packet& newest(std::string_view port) const {
    const auto& w = inputs_[input_slot(port)];
    if (w.empty() || w.back().empty())
      throw std::logic_error("input '" + std::string(port) + "' carries nothing for this frame");
    return w.back();
  }

  const Contract& contract_;
  uint64_t seq_;
  uint64_t source_seq_;
  Clock::time_point capture_time_;
  std::vector<std::vector<Packet>> inputs_;
  std::vector<Packet> outputs_;
  StopSignal* stop_;
  bool end_of_stream_ = false;
  Provenance provenance_;
};

class Stage {
 public:
  Stage() = default;
  virtual ~Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;

  virtual Status open(const Params& /*params*/) { return Status::ok(); }
  virtual Status process(FrameContext& frame) = 0;
  virtual Status close() { return Status::ok(); }
  /// How often the engine calls tick(); zero (the default): never.
  virtual Clock::duration tick_period() const { return Clock::duration::zero(); }
  virtual Status tick() { return Status::ok(); }
  /// True while work the stage started is still under way (a grasp sequence the drivers are
  /// carrying out); only asked of a stage that ticks.
  virtual bool busy() const { return false; }
  /// Lines for the person who ran the graph, after close(); empty: nothing to say.
  virtual std::string report() const { return {}; }
};

}  // namespace graspflow
