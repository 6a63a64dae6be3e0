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
  types_.emplace(name, StageType{std::move(contract), std::move(create)});
  return true;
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
