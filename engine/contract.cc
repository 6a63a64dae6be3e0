#include "engine/contract.h"

namespace graspflow {

const char* to_string(Concurrency c) { return c == Concurrency::Serial ? "serial" : "parallel"; }

namespace {

template <class Spec>
int index_of(const std::vector<Spec>& list, const std::string& name) {
  for (size_t i = 0; i < list.size(); ++i)
    if (list[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

Status Contract::check(const Params& p) const {
  for (const auto& c : checks_)
    if (Status s = c(p); !s.is_ok()) return s;
  return Status::ok();
}

int Contract::input_index(const std::string& name) const { return index_of(inputs, name); }
int Contract::output_index(const std::string& name) const { return index_of(outputs, name); }

const PortSpec* Contract::find_input(const std::string& name) const {
  int i = input_index(name);
  return i < 0 ? nullptr : &inputs[i];
}

const PortSpec* Contract::find_output(const std::string& name) const {
  int i = output_index(name);
  return i < 0 ? nullptr : &outputs[i];
}

const ParamSpec* Contract::find_param(const std::string& name) const {
  int i = index_of(params, name);
  return i < 0 ? nullptr : &params[i];
}

std::string Contract::concurrency_str() const {
  if (!serial_param.empty()) return "parallel; serial when " + serial_param + " is true";
  return to_string(concurrency);
}

}  // namespace graspflow
