// The urgent-work family (roboclean bench urgent) on a few seeds: with preemption on, every
// spill a robot could have made in time is done in time and is dispatched sooner than with
// preemption off, and the quarantine keeps the powder from spreading. The full family is a
// benchmark (docs/allocation.md); this slice guards it.
#include "daemon/scenario/urgent_family.hpp"

#include <gtest/gtest.h>

namespace roboclean::scenario {
namespace {

UrgentFigures run_family(const std::string& strategy, bool preempt, bool contain = true) {
  UrgentFigures f;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario s = urgent_scenario(seed);
    RunOptions options;
    options.strategy = strategy;
    options.preempt = preempt;
    options.contain = contain;
    auto r = run_scenario(s, options);
    EXPECT_TRUE(r) << r.error().message;
    if (r) add_run(s, *r, f);
  }
  return f;
}

TEST(UrgentFamily, InstancesAreBusyAndCarrySpillsWithTheirOwnBound) {
  Scenario s = urgent_scenario(3);
  int spills = 0;
  for (const ScenarioTask& t : s.tasks) {
    if (t.priority != kSpillPriority) continue;
    ++spills;
    EXPECT_GE(t.deadline_step - t.at, 900);
    EXPECT_LE(t.deadline_step - t.at, 1500);
  }
  EXPECT_GE(spills, 2);
  EXPECT_EQ(urgent_scenario(3).tasks.size(), s.tasks.size()) << "seeded: the same instance";
}

TEST(UrgentFamily, PreemptionMakesEveryFeasibleSpillInTimeAndDispatchesSooner) {
  for (const char* strategy : {"paper", "recontract"}) {
    UrgentFigures on = run_family(strategy, true);
    UrgentFigures off = run_family(strategy, false);
    ASSERT_GT(on.feasible, 0) << strategy;
    EXPECT_EQ(on.feasible_on_time, on.feasible) << strategy;
    EXPECT_LT(quantile(on.contain, 0.5), quantile(off.contain, 0.5)) << strategy;
    EXPECT_LE(quantile(on.contain, 0.95), quantile(off.contain, 0.95)) << strategy;
    EXPECT_GT(on.utilisation / on.runs, 0.7) << strategy << ": the routine load keeps robots busy";
  }
}

// No robot gets to a spill sooner than the one nearest to it at the hit could drive there, and
// sweeping starts after the start command: the bound the containment figure is measured against.
TEST(UrgentFamily, EverySpillIsReachedNoSoonerThanTheNearestRobotCouldDriveThere) {
  int measured = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario s = urgent_scenario(seed);
    RunOptions options;
    options.strategy = "deadline";
    options.preempt_min_gain = Duration(0);
    auto r = run_scenario(s, options);
    ASSERT_TRUE(r) << r.error().message;
    for (const TaskOutcome& t : r->tasks) {
      if (t.spec.priority != kSpillPriority) continue;
      ASSERT_TRUE(t.on_zone && t.nearest_travel && t.start) << s.name << " task " << t.spec.id;
      EXPECT_GE(*t.on_zone - t.spec.at, *t.nearest_travel) << s.name << " task " << t.spec.id;
      EXPECT_GE(*t.on_zone, *t.start) << s.name << " task " << t.spec.id;
      EXPECT_LE(*t.on_zone, *t.finish) << s.name << " task " << t.spec.id;
      ++measured;
    }
  }
  EXPECT_GE(measured, 8);
}

TEST(UrgentFamily, PreemptionBringsARobotToTheSpillCloseToTheNearestRobotsTravel) {
  UrgentFigures on = run_family("deadline", true);
  UrgentFigures off = run_family("deadline", false);
  ASSERT_EQ(on.over_nearest.size(), size_t(on.spills));
  EXPECT_LT(quantile(on.over_nearest, 0.5), quantile(off.over_nearest, 0.5));
  EXPECT_LT(quantile(on.on_zone, 0.95), quantile(off.on_zone, 0.95));
}

TEST(UrgentFamily, TheQuarantineKeepsWheelsFromSpreadingTheSpill) {
  UrgentFigures contained = run_family("paper", true, true);
  UrgentFigures open = run_family("paper", true, false);
  EXPECT_GT(open.traces_laid, 0) << "without it, robots drive through the powder";
  EXPECT_EQ(contained.traces_laid, 0);
  EXPECT_EQ(contained.traces_left, 0);
  EXPECT_EQ(contained.crossings, 0);
}

}  // namespace
}  // namespace roboclean::scenario
