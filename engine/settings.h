// Settings: each setting declared once, bound to the field it fills.
//
// A stage's parameters, the graph file's `pipeline:` section, an edge's queue and any section
// registered by a library (the bus's `lcm:`) are plain structs whose members carry their
// defaults. One static `declare` names each member once, with its unit, description and
// range; that one declaration yields both the parameter list that the contract, the graph
// loader, `graspflow stages` and docs/stages.md show, and the parsed values:
//
//   struct BorderSettings {
//     double delta_px = 40;     // the default, written once, here
//     double threshold = 1.7;
//     static void declare(SettingList<BorderSettings>& s) {
//       s.add(&BorderSettings::delta_px, "delta_px", "px at 3312x4416", "inward dilation of E_t").range(1, 1000);
//       s.add(&BorderSettings::threshold, "threshold", "", "average score of a border").range(0, 1000);
//       s.rule([](const BorderSettings& b) { ... return Status::ok(); });   // across fields
//     }
//   };
//   contract():  c.settings<BorderSettings>();
//   open(p):     settings_ = read_settings<BorderSettings>(p);
//
// A misspelt name is then a compile error rather than a failure at open, and a setting that
// another settings struct shares (`debug_dir`) is included, not declared again:
// `s.include(&Mine::debug)`. A rule across fields (a minimum below its maximum) is checked
// when the graph loads, with the stage's place in the file, not when the stage opens.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/diagnostics.h"
#include "engine/params.h"

namespace graspflow {

template <class T>
class SettingList;

/// The one list of T's settings, built from T::declare on first use.
template <class T>
const SettingList<T>& settings_of() {
  static const SettingList<T> list = [] {
    SettingList<T> l;
    T::declare(l);
    return l;
  }();
  return list;
}

template <class T>
class SettingList {
 public:
  /// Declares `member` as the setting `name`. Its default is the member's value in T{}; its
  /// type follows the member's (bool, a string, an integer or a floating-point number).
  template <class M>
  ParamSpec& add(M T::*member, std::string name, std::string unit, std::string description) {
    ParamSpec spec;
    spec.name = std::move(name);
    spec.type = type_of<M>();
    spec.default_value = value_of(T{}.*member);
    spec.unit = std::move(unit);
    spec.description = std::move(description);
    specs_.push_back(std::move(spec));
    fills_.push_back([member](T& t, const ParamValue& v) { t.*member = member_of<M>(v); });
    return specs_.back();
  }

  /// Declares a member written as one of `names` in a graph file (an enum, or a library's
  /// constant such as OpenCV's StereoSGBM modes).
  template <class E>
  ParamSpec& add_choice(E T::*member, std::string name, std::string description,
                        std::vector<std::pair<std::string, E>> names) {
    ParamSpec spec;
    spec.name = std::move(name);
    spec.type = ParamType::String;
    const E def = T{}.*member;
    for (const auto& [text, value] : names) {
      spec.choices.push_back(text);
      if (value == def) spec.default_value = text;
    }
    spec.description = std::move(description);
    specs_.push_back(std::move(spec));
    fills_.push_back([member, names](T& t, const ParamValue& v) {
      for (const auto& [text, value] : names)
        if (text == std::get<std::string>(v)) t.*member = value;
    });
    return specs_.back();
  }

  /// Every setting of the settings struct M, filled into `member`.
  template <class M>
  void include(M T::*member) {
    const SettingList<M>& inner = settings_of<M>();
    for (size_t i = 0; i < inner.specs().size(); ++i) {
      specs_.push_back(inner.specs()[i]);
      fills_.push_back([member, &inner, i](T& t, const ParamValue& v) { inner.fill(t.*member, i, v); });
    }
    rules_.push_back([member, &inner](const T& t) { return inner.check(t.*member); });
  }

  /// A check across fields, made when the graph loads and again by read_settings().
  void rule(std::function<Status(const T&)> check) { rules_.push_back(std::move(check)); }

  const std::vector<ParamSpec>& specs() const { return specs_; }

  /// The settings in `params`, which holds every declared one (a stage's Params does).
  T read(const Params& params) const {
    T t{};
    for (size_t i = 0; i < specs_.size(); ++i) {
      const ParamValue* v = params.find(specs_[i].name);
      if (!v) throw std::logic_error("setting '" + specs_[i].name + "' is not among the parameters");
      fill(t, i, *v);
    }
    return t;
  }
  /// Every rule's verdict on `t`: the first that fails, or ok.
  Status check(const T& t) const {
    for (const auto& r : rules_)
      if (Status s = r(t); !s.is_ok()) return s;
    return Status::ok();
  }
  void fill(T& t, size_t i, const ParamValue& v) const { fills_[i](t, v); }

 private:
  template <class M>
  static constexpr ParamType type_of() {
    if constexpr (std::is_same_v<M, bool>) return ParamType::Bool;
    else if constexpr (std::is_same_v<M, std::string>) return ParamType::String;
    else if constexpr (std::is_integral_v<M>) return ParamType::Int;
    else if constexpr (std::is_floating_point_v<M>) return ParamType::Double;
    else static_assert(sizeof(M) == 0, "a setting is a bool, a string, an integer or a floating-point number");
  }
  template <class M>
  static ParamValue value_of(const M& v) {
    if constexpr (std::is_same_v<M, bool> || std::is_same_v<M, std::string>) return v;
    else if constexpr (std::is_integral_v<M>) return static_cast<int64_t>(v);
    else return static_cast<double>(v);
  }
  template <class M>
  static M member_of(const ParamValue& v) {
    if constexpr (std::is_same_v<M, bool> || std::is_same_v<M, std::string>) return std::get<M>(v);
    else if constexpr (std::is_integral_v<M>) return static_cast<M>(std::get<int64_t>(v));
    else return static_cast<M>(std::get<double>(v));
  }

  std::vector<ParamSpec> specs_;
  std::vector<std::function<void(T&, const ParamValue&)>> fills_;
  std::vector<std::function<Status(const T&)>> rules_;
};

/// The settings struct T read from a stage's (or a section's) checked parameters.
template <class T>
T read_settings(const Params& params) {
  return settings_of<T>().read(params);
}

}  // namespace graspflow
