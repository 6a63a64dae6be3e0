#include "fold/procedure.h"

#include <algorithm>
#include <array>

namespace graspflow::fold {

namespace {

constexpr std::array<std::pair<State, std::string_view>, 13> kStateNames = {{
    {State::Pickup, "pickup"},
    {State::FirstCorner, "first_corner"},
    {State::DropExtras, "drop_extras"},
    {State::SecondCorner, "second_corner"},
    {State::Untwist, "untwist"},
    {State::SpreadLong, "spread_long"},
    {State::Spread, "spread"},
    {State::FirstFold, "first_fold"},
    {State::Regrasp, "regrasp"},
    {State::SecondFold, "second_fold"},
    {State::Stack, "stack"},
    {State::DropToPile, "drop_to_pile"},
    {State::Done, "done"},
}};

constexpr std::array<std::pair<Event, std::string_view>, 19> kEventNames = {{
    {Event::Lifted, "lifted"},
    {Event::NothingLifted, "nothing_lifted"},
    {Event::PileEmpty, "pile_empty"},
    {Event::Grasped, "grasped"},
    {Event::GraspedWithExtras, "grasped_with_extras"},
    {Event::Missed, "missed"},
    {Event::NotDetected, "not_detected"},
    {Event::AttemptsExhausted, "attempts_exhausted"},
    {Event::TowelDropped, "towel_dropped"},
    {Event::ExtrasDropped, "extras_dropped"},
    {Event::ShortSideHeld, "short_side_held"},
    {Event::LongSideHeld, "long_side_held"},
    {Event::MisGrasp, "mis_grasp"},
    {Event::Spread, "spread"},
    {Event::CornersNotFound, "corners_not_found"},
    {Event::Folded, "folded"},
    {Event::Regrasped, "regrasped"},
    {Event::Stacked, "stacked"},
    {Event::Dropped, "dropped"},
}};

}  // namespace

std::string_view name(State s) {
  for (const auto& [state, n] : kStateNames)
    if (state == s) return n;
  return "?";
}

std::string_view name(Event e) {
  for (const auto& [event, n] : kEventNames)
    if (event == e) return n;
  return "?";
}

std::optional<State> state_named(std::string_view n) {
  for (const auto& [state, text] : kStateNames)
    if (text == n) return state;
  return std::nullopt;
}

std::optional<Event> event_named(std::string_view n) {
  for (const auto& [event, text] : kEventNames)
    if (text == n) return event;
  return std::nullopt;
}

const std::vector<Transition>& transitions() {
  using S = State;
  using E = Event;
  // from, on, to, recovery, Fig. 2 panel, source 000, what happens
  static const std::vector<Transition> table = {
      {S::Pickup, E::Lifted, S::FirstCorner, false, "a-b", "IV para 2", "a central point of the pile, lifted"},
      {S::Pickup, E::NothingLifted, S::Pickup, true, "", "IV para 2", "the gripper came up empty: pick again"},
      {S::Pickup, E::PileEmpty, S::Done, false, "", "VI-B", "no towel left on the pile"},

      {S::FirstCorner, E::Grasped, S::SecondCorner, false, "c-e", "IV para 3", "a corner held, pulled taut"},
      {S::FirstCorner, E::GraspedWithExtras, S::DropExtras, false, "", "IV para 2",
       "a corner held, and more towels hang"},
      {S::FirstCorner, E::Missed, S::FirstCorner, true, "", "IV para 4",
       "the grasp missed (found by pulling taut): shake, look again"},
      {S::FirstCorner, E::NotDetected, S::FirstCorner, true, "", "IV para 3",
       "16 views without a reachable corner: shake, look again"},
      {S::FirstCorner, E::AttemptsExhausted, S::DropToPile, true, "", "IV para 4", "5 attempts failed"},
      {S::FirstCorner, E::TowelDropped, S::Pickup, true, "", "VI-D", "the pickup grasp let go: pick again"},

      {S::DropExtras, E::ExtrasDropped, S::SecondCorner, false, "", "IV para 2", "one towel left in the gripper"},
      {S::DropExtras, E::TowelDropped, S::Pickup, true, "", "VI-D", "every towel fell: pick again"},

      {S::SecondCorner, E::Grasped, S::Untwist, false, "f", "IV para 4",
       "an adjacent corner held (the bottommost rejected)"},
      {S::SecondCorner, E::Missed, S::SecondCorner, true, "", "IV para 4",
       "the grasp missed (found by pulling taut): shake, look again"},
      {S::SecondCorner, E::NotDetected, S::SecondCorner, true, "", "IV para 3",
       "16 views without a reachable corner: shake, look again"},
      {S::SecondCorner, E::AttemptsExhausted, S::DropToPile, true, "", "IV para 4", "5 attempts failed"},
      {S::SecondCorner, E::TowelDropped, S::Pickup, true, "", "VI-D", "the first corner let go: pick again"},

      {S::Untwist, E::ShortSideHeld, S::Spread, false, "g-j", "IV para 5", "untwisted, held by a short side"},
      {S::Untwist, E::LongSideHeld, S::SpreadLong, false, "g-j", "IV para 6", "untwisted, held by a long side"},
      {S::Untwist, E::MisGrasp, S::FirstCorner, true, "", "IV para 5",
       "the rectangle fits poorly: release the second grasp, grasp corners again"},
      {S::Untwist, E::TowelDropped, S::Pickup, true, "", "VI-D", "the towel fell: pick again"},

      {S::SpreadLong, E::Regrasped, S::Spread, false, "", "IV para 6",
       "spread on the table and regrasped by a short side"},
      {S::SpreadLong, E::TowelDropped, S::Pickup, true, "", "VI-D", "the towel fell while being spread: pick again"},
      {S::Spread, E::Spread, S::FirstFold, false, "k", "IV para 6", "pulled across the table's edge"},
      {S::Spread, E::TowelDropped, S::Pickup, true, "", "VI-D", "the towel fell while being spread: pick again"},
      {S::FirstFold, E::Folded, S::Regrasp, false, "l", "IV para 6",
       "held corners aligned with the corners on the table, released"},
      {S::FirstFold, E::CornersNotFound, S::FirstFold, true, "", "IV para 6",
       "the corners on the table not found: pull it across the edge again, look again"},
      {S::FirstFold, E::AttemptsExhausted, S::DropToPile, true, "", "", "3 spreads without the table's corners"},
      {S::Regrasp, E::Regrasped, S::SecondFold, false, "m", "IV para 6", "the folded towel grasped again"},
      {S::Regrasp, E::Missed, S::Regrasp, true, "", "", "a hand came up from the table empty: let go, look, grasp again"},
      {S::Regrasp, E::AttemptsExhausted, S::Pickup, true, "", "",
       "3 regrasps came up empty: the towel stays on the table, the next is picked up"},
      {S::SecondFold, E::Folded, S::Stack, false, "n", "IV para 6", "folded a second time"},
      {S::SecondFold, E::TowelDropped, S::Pickup, true, "", "VI-D", "the towel is no longer on the table: pick again"},
      {S::Stack, E::Stacked, S::Pickup, false, "o", "IV para 6", "on the stack (in the cell, the folding table is the stack)"},
      {S::DropToPile, E::Dropped, S::Pickup, true, "", "IV para 4", "back on the pile, for another pickup"},
  };
  return table;
}

const std::vector<AttemptLimit>& attempt_limits() {
  static const std::vector<AttemptLimit> limits = {
      {State::FirstCorner, 5, "source 000 IV: at most five attempts of sixteen 12-degree increments"},
      {State::SecondCorner, 5, "as the first corner"},
      {State::FirstFold, 3, "ours: source 000 gives the table fold no retry limit"},
      {State::Regrasp, 3, "ours: source 000 gives the regrasp no retry limit"},
  };
  return limits;
}

namespace {
int limit_of(State s) {
  for (const AttemptLimit& l : attempt_limits())
    if (l.state == s) return l.attempts;
  return 0;
}

const Transition* find(State from, Event on) {
  for (const Transition& t : transitions())
    if (t.from == from && t.on == on) return &t;
  return nullptr;
}
}  // namespace

Procedure::Procedure(State start) : state_(start), attempt_(limit_of(start) > 0 ? 1 : 0) {}

std::optional<Step> Procedure::on(Event e, std::string reason) {
  const Transition* t = find(state_, e);
  if (!t) return std::nullopt;
  const int limit = limit_of(state_);
  const int ended = limit > 0 ? std::max(1, attempt_) : 0;
  // A failure retried in place on the state's last attempt ends the state instead.
  if (t->to == state_ && limit > 0 && ended >= limit) {
    const Transition* exhausted = find(state_, Event::AttemptsExhausted);
    if (exhausted) {
      reason = std::string(name(e)) + " on attempt " + std::to_string(ended) + " of " + std::to_string(limit) +
               (reason.empty() ? "" : ": " + reason);
      t = exhausted;
    }
  }
  Step step;
  step.index = static_cast<int64_t>(log_.size()) + 1;
  step.from = state_;
  step.to = t->to;
  step.event = t->on;
  step.reason = reason.empty() ? t->what : reason;
  step.attempt = ended;
  step.recovery = t->recovery;
  // A state entered afresh starts at its first attempt; a retry in place counts one more.
  if (t->to == state_) attempt_ = ended + 1;
  else attempt_ = limit_of(t->to) > 0 ? 1 : 0;
  state_ = t->to;
  log_.push_back(step);
  return step;
}

std::string to_dot() {
  std::string out =
      "digraph folding {\n  rankdir=TB;\n  node [shape=box, style=rounded, fontname=\"Helvetica\"];\n"
      "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  for (const auto& [state, n] : kStateNames) {
    std::string label(n);
    const int limit = limit_of(state);
    if (limit > 0) label += "\\n(at most " + std::to_string(limit) + " attempts)";
    out += "  " + std::string(n) + " [label=\"" + label + "\"" +
           (state == State::Done ? ", shape=doublecircle" : "") + "];\n";
  }
  for (const Transition& t : transitions()) {
    std::string label(name(t.on));
    if (*t.figure) label += " (" + std::string(t.figure) + ")";
    out += "  " + std::string(name(t.from)) + " -> " + std::string(name(t.to)) + " [label=\"" + label + "\"" +
           (t.recovery ? ", style=dashed, color=\"#b03030\"" : "") + "];\n";
  }
  return out + "}\n";
}

}  // namespace graspflow::fold
