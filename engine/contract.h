// Contract: what a stage type declares about itself before any instance exists.
//
// The graph loader checks a graph file against the contracts alone (port names and types,
// parameter names, types and ranges, required inputs) so that a bad file fails before any
// frame runs; `graspflow stages` prints them; docs/stages.md is written from the same facts.
//
//   struct BusySettings {
//     double ms = 1.0;
//     bool serial = false;
//     static void declare(SettingList<BusySettings>& s) {
//       s.add(&BusySettings::ms, "ms", "ms", "how long each frame holds the worker").range(0, 60000);
//       s.add(&BusySettings::serial, "serial", "", "run one frame at a time, in frame order");
//     }
//   };
//   static Contract contract() {
//     Contract c("debug.busy", "Holds a worker for a set time, then passes its input on");
//     c.input<Tick>("in", "the frame to pass on");
//     c.output<Tick>("out", "the same tick");
//     c.settings<BusySettings>();  // the parameters, each declared once (engine/settings.h)
//     c.serial_when("serial");
//     return c;
//   }
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/packet.h"
#include "engine/params.h"
#include "engine/settings.h"

namespace graspflow {

/// parallel: any number of frames at once, no state carried between frames.
/// serial: one frame at a time, strictly in frame order; may keep state.
enum class Concurrency { Parallel, Serial };
const char* to_string(Concurrency c);

struct PortSpec {
  std::string name;
  PortType type;
  bool optional = false;  ///< inputs only: the stage runs without it
  std::string description;
  /// Inputs only, optional ones: when connected, a frame on which it carries nothing is
  /// skipped as for a required input; unconnected, the stage runs on every frame.
  bool gates = false;

  /// Whether a frame on which this input carries nothing is skipped.
  bool skips_when_empty() const { return !optional || gates; }
};

class Contract {
 public:
  Contract(std::string type, std::string summary) : type(std::move(type)), summary(std::move(summary)) {}

  template <class T>
  Contract& input(std::string name, std::string description) {
    inputs.push_back({std::move(name), PortType::of<T>(), false, std::move(description)});
    return *this;
  }
  template <class T>
  Contract& optional_input(std::string name, std::string description) {
    inputs.push_back({std::move(name), PortType::of<T>(), true, std::move(description)});
    return *this;
  }
  /// An optional input that, once connected, gates the stage: frames on which it carries
  /// nothing are skipped (stereo.sgbm's corners: only frames with a corner are matched).
  template <class T>
  Contract& gating_input(std::string name, std::string description) {
    inputs.push_back({std::move(name), PortType::of<T>(), true, std::move(description), true});
    return *this;
  }
  /// An input that accepts a packet of any type (recorders, order checkers, publishers).
  Contract& input_any(std::string name, std::string description) {
    inputs.push_back({std::move(name), PortType::any(), false, std::move(description)});
    return *this;
  }
  /// The same, optional: the stage sees every frame, with or without a packet (a report).
  Contract& optional_input_any(std::string name, std::string description) {
    inputs.push_back({std::move(name), PortType::any(), true, std::move(description)});
    return *this;
  }
  template <class T>
  Contract& output(std::string name, std::string description) {
    outputs.push_back({std::move(name), PortType::of<T>(), false, std::move(description)});
    return *this;
  }

  /// The stage's parameters: every setting of the settings struct T (engine/settings.h),
  /// with T's rules across fields checked when a graph loads.
  template <class T>
  Contract& settings() {
    for (const auto& spec : settings_of<T>().specs()) params.push_back(spec);
    checks_.push_back([](const Params& p) { return settings_of<T>().check(read_settings<T>(p)); });
    return *this;
  }
  /// Every settings rule's verdict on a stage's parameters: the first that fails, or ok.
  Status check(const Params& params) const;

  Contract& serial() {
    concurrency = Concurrency::Serial;
    return *this;
  }
  /// The stage is serial when the named bool parameter is true, parallel otherwise.
  Contract& serial_when(std::string bool_param) {
    serial_param = std::move(bool_param);
    return *this;
  }
  /// The stage reads the frame's provenance (FrameContext::provenance): the engine then keeps
  /// each frame's record of stage calls, which it does not for a graph where nobody reads it.
  Contract& reads_provenance() {
    provenance = true;
    return *this;
  }
  /// The source document and section this stage implements, for the listing and the docs.
  Contract& implements(std::string reference) {
    source_reference = std::move(reference);
    return *this;
  }

  const PortSpec* find_input(const std::string& name) const;
  const PortSpec* find_output(const std::string& name) const;
  const ParamSpec* find_param(const std::string& name) const;
  int input_index(const std::string& name) const;
  int output_index(const std::string& name) const;
  bool is_source() const { return inputs.empty(); }
  std::string concurrency_str() const;

  std::string type;
  std::string summary;
  std::string source_reference;
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
  std::vector<ParamSpec> params;
  Concurrency concurrency = Concurrency::Parallel;
  std::string serial_param;
  bool provenance = false;

 private:
  std::vector<std::function<Status(const Params&)>> checks_;
};

}  // namespace graspflow
