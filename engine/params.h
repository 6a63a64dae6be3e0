// Typed stage parameters: declared in a stage's contract, parsed once, checked before any
// frame runs.
//
// There is one parser, parse_param(), for the text of a graph file's scalar and for a
// command-line `--set STAGE.PARAM=VALUE` alike, so both are checked the same way.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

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

/// Parses `text` as a value of `spec`'s type and checks its range. On failure returns
/// nullopt and sets `error` to a message that names the parameter.
std::optional<ParamValue> parse_param(const ParamSpec& spec, std::string_view text,
                                      std::string& error);

/// The parameter values a stage is opened with: every declared parameter, defaults filled in.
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

  /// The value of a declared parameter; throws std::logic_error for a name the contract lacks
  /// or the wrong C++ type (a bug in the stage, not in the graph file).
  template <class T>
  const T& get(const std::string& name) const;

  int64_t get_int(const std::string& name) const { return get<int64_t>(name); }
  double get_double(const std::string& name) const { return get<double>(name); }
  bool get_bool(const std::string& name) const { return get<bool>(name); }
  const std::string& get_string(const std::string& name) const { return get<std::string>(name); }

  const std::map<std::string, ParamValue>& values() const { return values_; }

  /// What the graph says around the stage's own parameters: its name and the graph's (for
  /// the sender of the messages it publishes: "graspflow/GRAPH/STAGE"), and the graph's LCM URL
  /// (for an LCM stage that names none).
  struct Surroundings {
    std::string graph;
    std::string stage;
    std::string lcm_url;
  };
  void set_surroundings(Surroundings s) { surroundings_ = std::move(s); }
  const Surroundings& surroundings() const { return surroundings_; }

 private:
  std::map<std::string, ParamValue> values_;
  Surroundings surroundings_;
};

}  // namespace graspflow
