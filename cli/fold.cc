// graspflow fold-states and graspflow fold (docs/folding.md).
#include "cli/fold.h"

#include <cstdio>
#include <string>

#include "cli/commands.h"
#include "fold/procedure.h"

namespace graspflow::cli {

int fold_states(bool dot) {
  if (dot) {
    std::fputs(fold::to_dot().c_str(), stdout);
    return 0;
  }
  std::printf("%-14s %-20s %-14s %-9s %-6s %-10s %s\n", "from", "event", "to", "kind", "fig. 2", "source 000",
              "what happens");
  for (const fold::Transition& t : fold::transitions())
    std::printf("%-14s %-20s %-14s %-9s %-6s %-10s %s\n", std::string(fold::name(t.from)).c_str(),
                std::string(fold::name(t.on)).c_str(), std::string(fold::name(t.to)).c_str(),
                t.recovery ? "recovery" : "normal", *t.figure ? t.figure : "-", *t.section ? t.section : "-", t.what);
  std::printf("\nattempt limits:\n");
  for (const fold::AttemptLimit& l : fold::attempt_limits())
    std::printf("  %-14s %d  (%s)\n", std::string(fold::name(l.state)).c_str(), l.attempts, l.why);
  return 0;
}

int fold_trial(fold::TrialOptions options, const std::string& report) {
  fold::TrialResult result;
  return cell_trial_command(
      [&](const std::atomic<bool>& interrupted) {
        options.interrupted = &interrupted;
        return fold::run_trial(options, result);
      },
      [&] { return fold::to_text(result); }, report);
}

}  // namespace graspflow::cli
