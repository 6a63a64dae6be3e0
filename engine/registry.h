// StageRegistry: stage types by name.
//
// Each stage's source file registers its class once, at static initialisation:
//
//   GRASPFLOW_REGISTER_STAGE(BusyStage)
//
// where BusyStage has `static Contract contract();` and a default constructor. The stages are
// linked as an OBJECT library (see CMakeLists.txt) so that no registration is dropped.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/contract.h"
#include "engine/stage.h"

namespace graspflow {

struct StageType {
  Contract contract;
  std::function<std::unique_ptr<Stage>()> create;
};

class StageRegistry {
 public:
  /// The registry that GRASPFLOW_REGISTER_STAGE fills.
  static StageRegistry& global();

  /// Adds a type; a second type of the same name is a programming error and aborts at start-up.
  bool add(Contract contract, std::function<std::unique_ptr<Stage>()> create);
  const StageType* find(const std::string& type) const;
  /// Every type, sorted by name.
  std::vector<const StageType*> all() const;

 private:
  std::map<std::string, StageType> types_;
};

}  // namespace graspflow

#define GRASPFLOW_REGISTRY_CONCAT_(a, b) a##b
#define GRASPFLOW_REGISTRY_CONCAT(a, b) GRASPFLOW_REGISTRY_CONCAT_(a, b)
#define GRASPFLOW_REGISTER_STAGE(CLASS)                                                          \
  namespace {                                                                                    \
  const bool GRASPFLOW_REGISTRY_CONCAT(graspflow_registered_, __LINE__) =                        \
      ::graspflow::StageRegistry::global().add(CLASS::contract(),                               \
                                               [] { return std::make_unique<CLASS>(); });       \
  }
