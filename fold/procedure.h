// The towel-folding procedure of source 000 (section IV, Fig. 2) as a state machine: every
// state and every transition declared once, in kTransitions (procedure.cc), with the figure's
// panel, the section it implements, and whether it is a failure-recovery edge (Fig. 2's dashed
// lines). `graspflow fold-states` prints the table and `--dot` draws it (docs/folding.md).
//
// The machine decides nothing by itself: each step of the procedure (picking up, turning and
// grasping a corner, untwisting, folding) reports how it ended as an Event, and Procedure::on()
// takes the declared transition, counts the corner-grasp attempts (at most 5 per corner, each
// one a shake and up to 16 views: source 000 section IV; the table fold's corner search at most
// 3) and logs the transition with its reason.
// So the machine is tested on scripted outcomes, and the closed loop in the simulated cell
// drives the same table.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace graspflow::fold {

enum class State {
  Pickup,        ///< a: grasp a central point of the pile, perpendicular to the table
  FirstCorner,   ///< c-e: turn the hanging towel in view, detect a corner, grasp it
  DropExtras,    ///< after the first corner: drop every towel but the held one back on the pile
  SecondCorner,  ///< f: the same, the bottommost corner rejected
  Untwist,       ///< g-h: pull taut, untwist each side, fit a rectangle: which side is held
  SpreadLong,    ///< held by a long side: spread on the table, regrasp by a short side
  Spread,        ///< k: pull the towel across the folding table's edge
  FirstFold,     ///< l: find the corners on the table, align the held ones, release
  Regrasp,       ///< m: grasp the folded towel again
  SecondFold,    ///< n
  Stack,         ///< o: regrasp and place on the stack
  DropToPile,    ///< every attempt failed: the towel goes back on the pile
  Done,          ///< the pile is empty
};

enum class Event {
  Lifted,             ///< pickup: a towel (or more) hangs from one gripper
  NothingLifted,      ///< pickup: the gripper came up empty
  PileEmpty,          ///< pickup: nothing left to fold
  Grasped,            ///< a corner grasp held when pulled taut
  GraspedWithExtras,  ///< the first corner is held, and more than one towel hangs
  Missed,             ///< a corner grasp missed or was insecure (found by pulling taut)
  NotDetected,        ///< 16 views without a reachable corner
  AttemptsExhausted,  ///< (made by the machine) the corner's 5th attempt failed
  TowelDropped,       ///< the towel slipped out of the gripper that held it
  ExtrasDropped,      ///< the extra towels fell back on the pile
  ShortSideHeld,      ///< untwist: the fit says a short side is held
  LongSideHeld,       ///< untwist: the fit says a long side is held
  MisGrasp,           ///< untwist: the rectangle fits poorly: a mis-grasp
  Spread,             ///< the towel lies across the table edge / is regrasped by a short side
  CornersNotFound,    ///< the corners on the table were not found
  Folded,             ///< a fold released where it should
  Regrasped,
  Stacked,
  Dropped,            ///< back on the pile
};

std::string_view name(State s);
std::string_view name(Event e);
/// The state or event of that name, for scripted tests and logs read back.
std::optional<State> state_named(std::string_view n);
std::optional<Event> event_named(std::string_view n);

struct Transition {
  State from;
  Event on;
  State to;
  bool recovery;            ///< a failure-recovery edge (dashed in Fig. 2)
  const char* figure;       ///< Fig. 2's panel, or "" for an edge the figure does not draw
  const char* section;      ///< where source 000 says so
  const char* what;         ///< one line for the log and the picture
};

/// The one declaration of the procedure.
const std::vector<Transition>& transitions();

/// The states whose failures are retried in place, and how many attempts each gets; the
/// failure of the last becomes AttemptsExhausted.
struct AttemptLimit {
  State state;
  int attempts;
  const char* why;
};
const std::vector<AttemptLimit>& attempt_limits();

/// What happened at one step, for the log and the LCM channel.
struct Step {
  int64_t index = 0;        ///< transitions taken so far, this one included
  State from, to;
  Event event;
  std::string reason;       ///< the reporting step's own words ("corner 2 at (0.61, -0.05, 1.21)")
  int attempt = 0;          ///< the attempt the step ended (1..limit), 0 in a state without a limit
  bool recovery = false;
};

class Procedure {
 public:
  /// A procedure begins at the pickup; one begun later (`graspflow fold --from untwist`, on a
  /// cell that starts in that state) starts there, at its first attempt.
  explicit Procedure(State start = State::Pickup);
  State state() const { return state_; }
  /// The attempt the current state is on (1-based) when it has an attempt limit, else 0.
  int attempt() const { return attempt_; }
  const std::vector<Step>& log() const { return log_; }

  /// Takes the transition declared for (state, event). An event the table does not declare for
  /// this state returns nullopt and changes nothing (the caller's bug: it is reported, not
  /// guessed at). A failed attempt that was the state's last becomes AttemptsExhausted.
  std::optional<Step> on(Event e, std::string reason = "");

 private:
  State state_ = State::Pickup;
  int attempt_ = 0;
  std::vector<Step> log_;
};

/// The table as Graphviz DOT: states as nodes, transitions as edges labelled by their event,
/// recovery edges dashed (as in Fig. 2).
std::string to_dot();

}  // namespace graspflow::fold
