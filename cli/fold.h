// `graspflow fold-states`: the towel-folding state machine as declared (fold/procedure.h).
#pragma once

namespace graspflow::cli {

/// The transition table as text, or with `dot` as Graphviz DOT (dot -Tpng draws Fig. 2).
int fold_states(bool dot);

}  // namespace graspflow::cli
