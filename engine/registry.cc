#include "engine/registry.h"

#include <cstdio>
#include <cstdlib>

namespace graspflow {

StageRegistry& StageRegistry::global() {
  static StageRegistry registry;
  return registry;
}

bool StageRegistry::add(Contract contract, std::function<std::unique_ptr<Stage>()> create) {
  std::string name = contract.type;
  if (types_.count(name)) {
    std::fprintf(stderr, "graspflow: stage type '%s' registered twice\n", name.c_str());
    std::abort();
  }
  if (!contract.serial_param.empty()) {
    const ParamSpec* p = contract.find_param(contract.serial_param);
    if (!p || p->type != ParamType::Bool) {
      std::fprintf(stderr, "graspflow: stage type '%s' is serial_when '%s', which is no bool parameter of it\n",
                   name.c_str(), contract.serial_param.c_str());
      std::abort();
    }
  }
  types_.emplace(name, StageType{std::move(contract), std::move(create)});
  return true;
}

bool StageRegistry::add_section(SectionType section) {
  std::string name = section.name;
  if (sections_.count(name) || name == "graph" || name == "pipeline" || name == "stages") {
    std::fprintf(stderr, "graspflow: graph-file section '%s' registered twice\n", name.c_str());
    std::abort();
  }
  sections_.emplace(name, std::move(section));
  return true;
}

const SectionType* StageRegistry::find_section(const std::string& name) const {
  auto it = sections_.find(name);
  return it == sections_.end() ? nullptr : &it->second;
}

std::vector<const SectionType*> StageRegistry::sections() const {
  std::vector<const SectionType*> out;
  for (const auto& [name, section] : sections_) out.push_back(&section);
  return out;
}

const StageType* StageRegistry::find(const std::string& type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<const StageType*> StageRegistry::all() const {
  std::vector<const StageType*> out;
  for (const auto& [name, type] : types_) out.push_back(&type);
  return out;
}

}  // namespace graspflow
