// StageRegistry: stage types by name.
//
// Each stage's source file registers its class once, at static initialisation:
//
//   GRASPFLOW_REGISTER_STAGE(BusyStage)
//
// where BusyStage has `static Contract contract();` and a default constructor. The stages are
// linked as an OBJECT library (see CMakeLists.txt) so that no registration is dropped.
//
// A library outside the engine that reads a section of the graph file registers it the same
// way, with the settings struct that declares its keys (the bus's `lcm:`, bus/lcm_section.h):
//
//   GRASPFLOW_REGISTER_SECTION("lcm", LcmSection, "where the graph's LCM stages talk")
//
// The engine checks such a section like a stage's parameters, knows nothing of what it means,
// and hands it to every stage (Params::section) and to the graph's runner (Graph::sections).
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

/// A top-level section of the graph file that someone outside the engine reads.
struct SectionType {
  std::string name;
  std::string summary;
  std::vector<ParamSpec> params;
  std::function<Status(const Params&)> check;  ///< the settings' rules across keys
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

  /// Adds a section; a second of the same name is a programming error and aborts at start-up.
  bool add_section(SectionType section);
  template <class T>
  bool add_section(std::string name, std::string summary) {
    return add_section({std::move(name), std::move(summary), settings_of<T>().specs(),
                        [](const Params& p) { return settings_of<T>().check(read_settings<T>(p)); }});
  }
  const SectionType* find_section(const std::string& name) const;
  /// Every section, sorted by name.
  std::vector<const SectionType*> sections() const;

 private:
  std::map<std::string, StageType> types_;
  std::map<std::string, SectionType> sections_;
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
#define GRASPFLOW_REGISTER_SECTION(NAME, SETTINGS, SUMMARY)                                      \
  namespace {                                                                                    \
  const bool GRASPFLOW_REGISTRY_CONCAT(graspflow_section_, __LINE__) =                           \
      ::graspflow::StageRegistry::global().add_section<SETTINGS>(NAME, SUMMARY);                 \
  }
