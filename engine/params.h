// Typed stage parameters: declared in a stage's contract, parsed once, checked before any
// frame runs.
//
// There is one parser, parse_param(), for the text of a graph file's scalar and for a
// command-line `--set STAGE.PARAM=VALUE` alike, so both are checked the same way.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/diagnostics.h"

namespace graspflow {

enum class ParamType { Int, Double, Bool, String };
const char* to_string(ParamType type);

using ParamValue = std::variant<int64_t, double, bool, std::string>;
std::string format_param(const ParamValue& value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  ParamValue default_value;
  std::optional<double> min;         ///< inclusive; Int and Double only
  std::optional<double> max;         ///< inclusive; Int and Double only
  std::vector<std::string> choices;  ///< String only; empty means any text
  std::string unit;                  ///< "ms", "px", "frames/s"; empty for none
  std::string description;           ///< one line

  ParamSpec& range(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  ParamSpec& at_least(double lo) {
    min = lo;
    return *this;
  }
  ParamSpec& one_of(std::vector<std::string> allowed) {
    choices = std::move(allowed);
    return *this;
  }
  /// "[0, 1000]", ">= 1", "one of a|b" or "" for the listing and the docs.
  std::string range_str() const;
};

/// Parses `text` as a value of `spec`'s type and checks its range; the error names the
/// parameter.
Result<ParamValue> parse_param(const ParamSpec& spec, std::string_view text);

/// The parameter values a stage (or a graph file's section) is opened with: every declared
/// parameter, defaults filled in. A stage reads them through its settings struct
/// (engine/settings.h: read_settings<T>(params)), never by name.
class Params {
 public:
  /// Every declared parameter at its default.
  static Params defaults(const std::vector<ParamSpec>& specs) {
    Params p;
    for (const auto& spec : specs) p.set(spec.name, spec.default_value);
    return p;
  }

  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  /// The value of `name`, or nullptr.
  const ParamValue* find(const std::string& name) const {
    auto it = values_.find(name);
    return it == values_.end() ? nullptr : &it->second;
  }

  const std::map<std::string, ParamValue>& values() const { return values_; }

  /// What the graph says around the stage's own parameters: its name and the graph's (for
  /// the sender of the messages it publishes: "graspflow/GRAPH/STAGE"), and the graph file's
  /// registered sections (the bus's `lcm:`, for an LCM stage that names no URL of its own).
  struct Surroundings {
    std::string graph;
    std::string stage;
    std::shared_ptr<const std::map<std::string, Params>> sections;
  };
  void set_surroundings(Surroundings s) { surroundings_ = std::move(s); }
  const Surroundings& surroundings() const { return surroundings_; }
  /// The graph's section `name` (every registered one is there, at its defaults when the file
  /// leaves it out), or nullptr outside a graph.
  const Params* section(const std::string& name) const;

 private:
  std::map<std::string, ParamValue> values_;
  Surroundings surroundings_;
};

}  // namespace graspflow
