// graspflow fold-states and graspflow fold (docs/folding.md).
#include "cli/fold.h"

#include <cstdio>
#include <fstream>
#include <string>

#include "cli/commands.h"
#include "engine/log.h"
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
  std::atomic<bool> interrupted{false};
  options.interrupted = &interrupted;
  int status = 0;
  {
    SignalWatcher signals([&interrupted] { interrupted = true; }, "ending the trial after the motion in progress");
    status = fold::run_trial(options, result);
  }
  if (status == 2) return 2;
  const std::string text = fold::to_text(result);
  std::fputs(text.c_str(), stdout);
  if (!report.empty()) {
    std::ofstream out(report);
    out << text;
    if (!out) {
      log_note("cannot write " + report);
      return 1;
    }
  }
  return status;
}

}  // namespace graspflow::cli
