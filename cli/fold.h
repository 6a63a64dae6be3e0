// `graspflow fold-states`: the towel-folding state machine as declared (fold/procedure.h).
#pragma once

#include <string>

#include "fold/cell_trial.h"

namespace graspflow::cli {

/// The transition table as text, or with `dot` as Graphviz DOT (dot -Tpng draws Fig. 2).
int fold_states(bool dot);

/// `graspflow fold`: one folding trial against a running cell (tools/run-cell); prints what the
/// world's truth says of it, its measures and its transitions (also to `report` if given).
/// 0: the truth has the two-corner grasp; 1: not; 2: a setup error.
int fold_trial(fold::TrialOptions options, const std::string& report);

}  // namespace graspflow::cli
