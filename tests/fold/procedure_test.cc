// The folding procedure's state machine on scripted outcomes: the normal path of Fig. 2, every
// recovery edge of the table, the attempt limits, events the table does not declare, and the
// table's own soundness (every state reachable, every state can end).
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "bus/bus.h"
#include "fold/messages.h"
#include "fold/procedure.h"

namespace graspflow::fold {
namespace {

using S = State;
using E = Event;

// Scripted outcomes that bring a fresh machine to each state.
const std::map<State, std::vector<Event>>& paths() {
  static const std::map<State, std::vector<Event>> p = {
      {S::Pickup, {}},
      {S::FirstCorner, {E::Lifted}},
      {S::DropExtras, {E::Lifted, E::GraspedWithExtras}},
      {S::SecondCorner, {E::Lifted, E::Grasped}},
      {S::Untwist, {E::Lifted, E::Grasped, E::Grasped}},
      {S::SpreadLong, {E::Lifted, E::Grasped, E::Grasped, E::LongSideHeld}},
      {S::Spread, {E::Lifted, E::Grasped, E::Grasped, E::ShortSideHeld}},
      {S::FirstFold, {E::Lifted, E::Grasped, E::Grasped, E::ShortSideHeld, E::Spread}},
      {S::Regrasp, {E::Lifted, E::Grasped, E::Grasped, E::ShortSideHeld, E::Spread, E::Folded}},
      {S::SecondFold, {E::Lifted, E::Grasped, E::Grasped, E::ShortSideHeld, E::Spread, E::Folded, E::Regrasped}},
      {S::Stack, {E::Lifted, E::Grasped, E::Grasped, E::ShortSideHeld, E::Spread, E::Folded, E::Regrasped, E::Folded}},
      {S::DropToPile, {E::Lifted, E::NotDetected, E::NotDetected, E::NotDetected, E::NotDetected, E::NotDetected}},
      {S::Done, {E::PileEmpty}},
  };
  return p;
}

Procedure at(State s) {
  Procedure p;
  for (Event e : paths().at(s)) EXPECT_TRUE(p.on(e)) << "scripted path to " << name(s) << " broke at " << name(e);
  EXPECT_EQ(p.state(), s);
  return p;
}

TEST(FoldProcedure, TheNormalPathOfFigure2FoldsAndStacksATowel) {
  Procedure p;
  const std::vector<std::pair<Event, State>> script = {
      {E::Lifted, S::FirstCorner},      {E::Grasped, S::SecondCorner}, {E::Grasped, S::Untwist},
      {E::ShortSideHeld, S::Spread},    {E::Spread, S::FirstFold},     {E::Folded, S::Regrasp},
      {E::Regrasped, S::SecondFold},    {E::Folded, S::Stack},         {E::Stacked, S::Pickup},
      {E::PileEmpty, S::Done}};
  for (const auto& [event, then] : script) {
    const auto step = p.on(event, "scripted");
    ASSERT_TRUE(step) << name(event) << " in " << name(p.state());
    EXPECT_EQ(step->to, then);
    EXPECT_FALSE(step->recovery) << name(event);
  }
  EXPECT_EQ(p.log().size(), script.size());
  EXPECT_EQ(p.log()[1].reason, "scripted");
}

TEST(FoldProcedure, EveryRecoveryEdgeLeadsWhereTheTableSays) {
  int recoveries = 0;
  for (const Transition& t : transitions()) {
    if (!t.recovery || t.on == E::AttemptsExhausted) continue;  // made by the machine: next test
    Procedure p = at(t.from);
    // Retries in place must happen on a first attempt to stay in place.
    const auto step = p.on(t.on, "scripted failure");
    ASSERT_TRUE(step) << name(t.from) << " + " << name(t.on);
    EXPECT_TRUE(step->recovery);
    EXPECT_EQ(step->to, t.to) << name(t.from) << " + " << name(t.on);
    EXPECT_EQ(p.state(), t.to);
    ++recoveries;
  }
  EXPECT_EQ(recoveries, 16) << "the table's recovery edges, less the four made by the machine";
}

TEST(FoldProcedure, AFifthFailedCornerAttemptDropsTheTowelBackOnThePile) {
  for (State corner : {S::FirstCorner, S::SecondCorner}) {
    Procedure p = at(corner);
    const std::vector<Event> failures = {E::Missed, E::NotDetected, E::Missed, E::NotDetected};
    for (size_t i = 0; i < failures.size(); ++i) {
      EXPECT_EQ(p.attempt(), static_cast<int>(i) + 1);
      const auto step = p.on(failures[i]);
      ASSERT_TRUE(step);
      EXPECT_EQ(step->attempt, static_cast<int>(i) + 1);
      EXPECT_EQ(p.state(), corner);
    }
    EXPECT_EQ(p.attempt(), 5);
    const auto fifth = p.on(E::Missed, "the gripper closed on air");
    ASSERT_TRUE(fifth);
    EXPECT_EQ(fifth->event, E::AttemptsExhausted);
    EXPECT_EQ(fifth->to, S::DropToPile);
    EXPECT_EQ(fifth->attempt, 5);
    EXPECT_NE(fifth->reason.find("missed on attempt 5 of 5: the gripper closed on air"), std::string::npos)
        << fifth->reason;
    ASSERT_TRUE(p.on(E::Dropped));
    EXPECT_EQ(p.state(), S::Pickup);
  }
}

TEST(FoldProcedure, AttemptsStartAgainWhenACornerStateIsEnteredAfresh) {
  Procedure p = at(S::FirstCorner);
  ASSERT_TRUE(p.on(E::Missed));
  ASSERT_TRUE(p.on(E::Missed));
  EXPECT_EQ(p.attempt(), 3);
  ASSERT_TRUE(p.on(E::Grasped));
  EXPECT_EQ(p.state(), S::SecondCorner);
  EXPECT_EQ(p.attempt(), 1);
  ASSERT_TRUE(p.on(E::Grasped));
  EXPECT_EQ(p.attempt(), 0);  // untwisting has no attempt limit
  ASSERT_TRUE(p.on(E::MisGrasp));
  EXPECT_EQ(p.state(), S::FirstCorner);
  EXPECT_EQ(p.attempt(), 1);
}

TEST(FoldProcedure, ThreeSpreadsWithoutTheTablesCornersDropTheTowel) {
  Procedure f = at(S::FirstFold);
  ASSERT_TRUE(f.on(E::CornersNotFound));
  ASSERT_TRUE(f.on(E::CornersNotFound));
  EXPECT_EQ(f.state(), S::FirstFold);
  EXPECT_EQ(f.attempt(), 3);
  const auto third = f.on(E::CornersNotFound);
  ASSERT_TRUE(third);
  EXPECT_EQ(third->event, E::AttemptsExhausted);
  EXPECT_EQ(f.state(), S::DropToPile);
}

TEST(FoldProcedure, ThreeEmptyRegraspsLeaveTheTowelAndPickTheNext) {
  Procedure p = at(S::Regrasp);
  EXPECT_EQ(p.attempt(), 1);
  ASSERT_TRUE(p.on(E::Missed));
  ASSERT_TRUE(p.on(E::Missed));
  EXPECT_EQ(p.state(), S::Regrasp);
  const auto third = p.on(E::Missed, "the left gripper came up from the table empty");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->event, E::AttemptsExhausted);
  EXPECT_EQ(p.state(), S::Pickup);
}

TEST(FoldProcedure, AProcedureBegunLaterStartsThereAtItsFirstAttempt) {
  Procedure untwist(S::Untwist);
  EXPECT_EQ(untwist.state(), S::Untwist);
  EXPECT_EQ(untwist.attempt(), 0);
  ASSERT_TRUE(untwist.on(E::MisGrasp));
  EXPECT_EQ(untwist.state(), S::FirstCorner);
  EXPECT_EQ(untwist.attempt(), 1);
  EXPECT_EQ(Procedure(S::SecondCorner).attempt(), 1);
}

TEST(FoldProcedure, AnUndeclaredEventChangesNothing) {
  Procedure p = at(S::Untwist);
  const size_t before = p.log().size();
  EXPECT_FALSE(p.on(E::Lifted));
  EXPECT_FALSE(p.on(E::Stacked));
  EXPECT_EQ(p.state(), S::Untwist);
  EXPECT_EQ(p.log().size(), before);
}

TEST(FoldProcedure, EveryStateIsReachableAndCanEnd) {
  std::map<State, std::set<State>> next;
  for (const Transition& t : transitions()) next[t.from].insert(t.to);
  const auto reach = [&](State from) {
    std::set<State> seen = {from};
    std::vector<State> todo = {from};
    while (!todo.empty()) {
      const State s = todo.back();
      todo.pop_back();
      for (State n : next[s])
        if (seen.insert(n).second) todo.push_back(n);
    }
    return seen;
  };
  const std::set<State> from_pickup = reach(S::Pickup);
  for (const auto& [state, path] : paths()) {
    EXPECT_TRUE(from_pickup.count(state)) << name(state) << " cannot be reached";
    EXPECT_TRUE(reach(state).count(S::Done)) << name(state) << " can never end";
    EXPECT_EQ(state_named(name(state)), state);
  }
  EXPECT_EQ(paths().size(), 13u) << "a state without a scripted path in this test";
  for (const Transition& t : transitions()) {
    EXPECT_EQ(event_named(name(t.on)), t.on);
    EXPECT_GT(std::string(t.what).size(), 5u);
  }
}

TEST(FoldProcedure, TheDotPictureHasEveryTransitionAndDashesTheRecoveries) {
  const std::string dot = to_dot();
  size_t edges = 0, dashed = 0;
  for (size_t at = dot.find(" -> "); at != std::string::npos; at = dot.find(" -> ", at + 1)) ++edges;
  for (size_t at = dot.find("style=dashed"); at != std::string::npos; at = dot.find("style=dashed", at + 1)) ++dashed;
  size_t recoveries = 0;
  for (const Transition& t : transitions()) recoveries += t.recovery;
  EXPECT_EQ(edges, transitions().size());
  EXPECT_EQ(dashed, recoveries);
  EXPECT_NE(dot.find("first_corner -> drop_to_pile [label=\"attempts_exhausted\""), std::string::npos) << dot;
}

TEST(FoldProcedure, TheStateMessageSaysWhereAndWhy) {
  Procedure p = at(S::SecondCorner);
  ASSERT_TRUE(p.on(E::Missed, "closed 2 cm beside the corner"));
  graspflow_msgs::header_t h;
  h.sender = "test";
  const auto m = to_message(p, 7, h);
  EXPECT_EQ(m.trial, 7);
  EXPECT_EQ(m.state, "second_corner");
  EXPECT_EQ(m.previous_state, "second_corner");
  EXPECT_EQ(m.event, "missed");
  EXPECT_EQ(m.reason, "closed 2 cm beside the corner");
  EXPECT_EQ(m.attempt, 2);
  EXPECT_TRUE(m.recovery);
  EXPECT_EQ(m.transitions, 3);
  // It travels: LCM's encoding decodes back through the one decoder every process uses.
  std::vector<uint8_t> bytes(m.getEncodedSize());
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  graspflow_msgs::procedure_state_t back;
  ASSERT_TRUE(bus::decode_message(bytes.data(), static_cast<int>(bytes.size()), back).is_ok());
  EXPECT_EQ(back.reason, m.reason);
}

}  // namespace
}  // namespace graspflow::fold
