#include "engine/params.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace graspflow {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::Bool: return "bool";
    case ParamType::String: return "string";
  }
  return "?";
}

std::string format_param(const ParamValue& value) {
  struct Visitor {
    std::string operator()(int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const {
      std::ostringstream s;
      s << v;
      return s.str();
    }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return v; }
  };
  return std::visit(Visitor{}, value);
}

namespace {

std::string format_bound(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string ParamSpec::range_str() const {
  if (!choices.empty()) {
    std::string out = "one of ";
    for (size_t i = 0; i < choices.size(); ++i) out += (i ? "|" : "") + choices[i];
    return out;
  }
  // Appended piece by piece: `"literal" + std::string&&` trips a false -Wrestrict in GCC 12.
  std::string out;
  if (min && max) {
    out.append("[").append(format_bound(*min)).append(", ").append(format_bound(*max)).append("]");
  } else if (min) {
    out.append(">= ").append(format_bound(*min));
  } else if (max) {
    out.append("<= ").append(format_bound(*max));
  }
  return out;
}

Result<ParamValue> parse_param(const ParamSpec& spec, std::string_view text) {
  std::string quoted("'");
  quoted.append(text).append("'");
  std::string what("parameter '");
  what.append(spec.name).append("'");
  ParamValue value;
  double numeric = 0;
  switch (spec.type) {
    case ParamType::Int: {
      int64_t v = 0;
      auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
        return Status::error(what + " expects an int, got " + quoted);
      }
      value = v;
      numeric = static_cast<double>(v);
      break;
    }
    case ParamType::Double: {
      // strtod rather than from_chars: it also takes "1e-3" and "+2" the way YAML writers do.
      std::string s(text);
      char* end = nullptr;
      double v = s.empty() ? 0 : std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) {
        return Status::error(what + " expects a finite number, got " + quoted);
      }
      value = v;
      numeric = v;
      break;
    }
    case ParamType::Bool:
      if (text == "true") {
        value = true;
      } else if (text == "false") {
        value = false;
      } else {
        return Status::error(what + " expects true or false, got " + quoted);
      }
      return value;
    case ParamType::String:
      if (!spec.choices.empty()) {
        bool known = false;
        for (const auto& c : spec.choices) known = known || c == text;
        if (!known) {
          return Status::error(what + " must be " + spec.range_str() + ", got " + quoted);
        }
      }
      return ParamValue(std::string(text));
  }
  if ((spec.min && numeric < *spec.min) || (spec.max && numeric > *spec.max)) {
    return Status::error(what + " = " + std::string(text) + " is out of range " + spec.range_str());
  }
  return value;
}

const Params* Params::section(const std::string& name) const {
  if (!surroundings_.sections) return nullptr;
  auto it = surroundings_.sections->find(name);
  return it == surroundings_.sections->end() ? nullptr : &it->second;
}

}  // namespace graspflow
