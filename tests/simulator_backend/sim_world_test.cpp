#include "simulator_backend/sim_world.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace roboclean::sim {
namespace {

// 8x4 floor, base at (0,0); no random dirt unless a test asks for it.
SimWorld make_world(SimulatorConfig config = {}, std::string_view text =
                                                     "8 4 1 0\n"
                                                     "BEEEEEEE\n"
                                                     "EEEEEEEE\n"
                                                     "EEEEEEEE\n"
                                                     "EEEEEEEE\n") {
  auto map = parse_factory_map(text, "t");
  EXPECT_TRUE(map) << map.error().message;
  if (config.dirt_per_hour_per_1000_cells == SimulatorConfig{}.dirt_per_hour_per_1000_cells) {
    config.dirt_per_hour_per_1000_cells = 0;
  }
  return SimWorld(std::move(*map), config);
}

int64_t run_until_docked(SimWorld& w, RobotId id, int64_t limit = 100000) {
  int64_t n = 0;
  do {
    w.step();
    ++n;
  } while (w.phase(id) != SimWorld::Phase::Docked && n < limit);
  return n;
}

TEST(SimWorld, CleanRunTakesTravelPlusTenStepsACellPlusReturn) {
  SimWorld w = make_world();
  Zone zone{7, "z", {}, Rect{4, 1, 7, 3}};  // 3x2 = 6 cells, entry (4,1): 5 cells from base
  ASSERT_TRUE(w.clean_zone(1, zone));
  EXPECT_EQ(w.status(1)->state, RobotState::Busy);
  EXPECT_EQ(w.status(1)->action, RobotAction::MapCleaning);
  EXPECT_EQ(w.status(1)->zone, 7);
  int64_t steps = run_until_docked(w, 1);
  // 5 out + 60 cleaning + the way back from the last cell (4,2): 6.
  EXPECT_EQ(steps, 5 + 60 + 6);
  EXPECT_EQ(w.stats(1).cleaned_cells, 6);
  EXPECT_EQ(w.stats(1).runs_completed, 1);
  auto s = w.status(1);
  EXPECT_EQ(s->state, RobotState::Idle);
  EXPECT_TRUE(s->docked);
  EXPECT_EQ(s->alert, kRunCompleted);
}

TEST(SimWorld, SweepFollowsReverseSAndReportsEachCell) {
  SimWorld w = make_world();
  std::vector<Cell> cleaned;
  w.on_cell_cleaned([&](const CleanedCell& c) { cleaned.push_back(c.cell); });
  ASSERT_TRUE(w.clean_zone(1, Zone{1, "z", {}, Rect{1, 1, 4, 3}}));
  run_until_docked(w, 1);
  std::vector<Cell> expected = {{1, 1}, {2, 1}, {3, 1}, {3, 2}, {2, 2}, {1, 2}};
  EXPECT_EQ(cleaned, expected);
}

TEST(SimWorld, DetoursAroundObstacleInsideZone) {
  SimWorld w = make_world({}, "5 3 1 0\nBEEEE\nEEOEE\nEEEEE\n");
  std::vector<Cell> cleaned;
  w.on_cell_cleaned([&](const CleanedCell& c) { cleaned.push_back(c.cell); });
  ASSERT_TRUE(w.clean_zone(1, Zone{1, "z", {}, Rect{1, 1, 4, 2}}));
  run_until_docked(w, 1);
  EXPECT_EQ(cleaned, (std::vector<Cell>{{1, 1}, {3, 1}}));
}

TEST(SimWorld, BatteryDrainsFasterCleaningThanTravellingAndRecharges) {
  SimulatorConfig c;
  SimWorld w = make_world(c);
  ASSERT_TRUE(w.clean_zone(1, Zone{1, "z", {}, Rect{7, 3, 8, 4}}));  // 10 cells away, 1 cell
  for (int i = 0; i < 10; ++i)
    w.step();
  double after_travel = w.charge(1);
  EXPECT_NEAR(after_travel, 100.0 - 10 * c.drain_per_travel_step, 1e-9);
  for (int i = 0; i < 10; ++i)
    w.step();
  EXPECT_NEAR(w.charge(1), after_travel - 10 * c.drain_per_clean_step, 1e-9);
  run_until_docked(w, 1);
  double docked = w.charge(1);
  w.step();
  EXPECT_NEAR(w.charge(1), docked + c.charge_per_step, 1e-9);
  EXPECT_TRUE(w.status(1)->charging);
}

TEST(SimWorld, RefusesZoneItCannotFinishAndGoesHomeWhenLow) {
  SimWorld w = make_world();
  ASSERT_TRUE(w.set_charge(1, 20.5));
  auto refused = w.clean_zone(1, Zone{1, "z", {}, Rect{0, 1, 8, 4}});
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, Errc::Rejected);
  EXPECT_NE(refused.error().message.find("battery"), std::string::npos);

  SimulatorConfig c;
  c.start_reserve = 0;
  c.low_battery = 60.0;
  SimWorld low = make_world(c);
  ASSERT_TRUE(low.clean_zone(1, Zone{1, "z", {}, Rect{1, 0, 8, 4}}));
  ASSERT_TRUE(low.set_charge(1, 60.5));  // the charge falls below 60 within a few steps
  run_until_docked(low, 1);
  EXPECT_EQ(low.stats(1).runs_aborted, 1);
  EXPECT_EQ(low.status(1)->alert, kRunIncomplete);
}

// A zone no full charge covers: like a Botvac D7 on a house clean, the robot cleans to the
// low-battery level, docks, charges full and resumes at the first cell it had not cleaned.
TEST(SimWorld, AZoneBiggerThanOneChargeIsCleanedInLegs) {
  SimulatorConfig c;
  c.drain_per_clean_step = 1.0;  // 10 % a cell: about 8 cells a charge
  c.charge_per_step = 5.0;
  SimWorld w = make_world(c);
  Zone zone{1, "z", {}, Rect{0, 1, 8, 4}};  // 24 cells
  ASSERT_TRUE(w.clean_zone(1, zone)) << "accepted, to be done in legs";
  std::vector<Cell> cleaned;
  w.on_cell_cleaned([&](const CleanedCell& cell) { cleaned.push_back(cell.cell); });
  bool reported_suspended = false;
  int64_t steps = 0;
  while (!(w.phase(1) == SimWorld::Phase::Docked && w.status(1)->alert == kRunCompleted) &&
         steps < 10000) {
    w.step();
    ++steps;
    auto s = w.status(1);
    if (w.phase(1) == SimWorld::Phase::Recharging) {
      EXPECT_EQ(s->state, RobotState::Busy);
      EXPECT_EQ(s->action, RobotAction::SuspendedCleaning);
      EXPECT_TRUE(s->docked);
      EXPECT_EQ(s->zone, 1);
      reported_suspended = true;
    }
  }
  EXPECT_TRUE(reported_suspended);
  EXPECT_EQ(w.status(1)->alert, kRunCompleted);
  EXPECT_GE(w.stats(1).recharges, 2);
  EXPECT_EQ(w.legs(1), w.stats(1).recharges + 1);
  EXPECT_EQ(w.stats(1).runs_completed, 1);
  EXPECT_EQ(w.stats(1).runs_aborted, 0);
  // Every cell once, in sweep order: each leg resumed where the last one stopped.
  ASSERT_EQ(cleaned.size(), 24u);
  std::set<std::pair<int, int>> distinct;
  for (Cell cell : cleaned)
    distinct.insert({cell.x, cell.y});
  EXPECT_EQ(distinct.size(), 24u);

  // A zone too far for any charge is refused for good, not for now.
  SimulatorConfig far;
  far.drain_per_travel_step = 30.0;
  SimWorld w2 = make_world(far);
  auto refused = w2.clean_zone(1, Zone{2, "far", {}, Rect{6, 2, 8, 4}});
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, Errc::Invalid);
}

TEST(SimWorld, FullBinRaisesAlertAndTakesRobotOutOfService) {
  SimulatorConfig c;
  c.bin_capacity = 3.0;
  SimWorld w = make_world(c);
  Zone zone{1, "z", {}, Rect{0, 1, 8, 4}};
  ASSERT_TRUE(w.clean_zone(1, zone));
  run_until_docked(w, 1);
  EXPECT_EQ(w.stats(1).cleaned_cells, 3);
  auto s = w.status(1);
  EXPECT_EQ(s->state, RobotState::Error);
  EXPECT_EQ(s->error, kBinFullError);
  EXPECT_EQ(s->alert, kBinFullAlert);
  EXPECT_EQ(w.clean_zone(1, zone).error().code, Errc::Rejected);
  ASSERT_TRUE(w.empty_bin(1));
  EXPECT_EQ(w.status(1)->state, RobotState::Idle);
  EXPECT_TRUE(w.clean_zone(1, zone));
}

TEST(SimWorld, DirtFillsTheBinAndCarriesItsMaterial) {
  SimWorld w = make_world();
  MaterialId peanut = w.material("peanut_flour");
  w.add_dirt({2, 0}, 40.0, peanut);
  std::vector<CleanedCell> seen;
  w.on_cell_cleaned([&](const CleanedCell& c) { seen.push_back(c); });
  ASSERT_TRUE(w.clean_zone(1, Zone{3, "z", {}, Rect{1, 0, 4, 1}}));
  run_until_docked(w, 1);
  ASSERT_EQ(seen.size(), 3U);
  EXPECT_EQ(seen[1].material, peanut);
  EXPECT_EQ(seen[1].zone, 3);
  EXPECT_DOUBLE_EQ(seen[1].dirt, 40.0);
  EXPECT_DOUBLE_EQ(w.bin_level(1), 3 * 1.0 + 40.0);
  EXPECT_EQ(w.dirt_at({2, 0}), 0.0);
}

TEST(SimWorld, RandomDirtIsSeeded) {
  SimulatorConfig c;
  c.dirt_per_hour_per_1000_cells = 50000;
  auto total = [&](uint64_t seed) {
    c.seed = seed;
    SimWorld w = make_world(c);
    for (int i = 0; i < 100; ++i)
      w.step();
    std::vector<double> dirt;
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 8; ++x)
        dirt.push_back(w.dirt_at({x, y}));
    }
    return dirt;
  };
  EXPECT_EQ(total(7), total(7));
  EXPECT_NE(total(7), total(8));
  double sum = 0;
  for (double d : total(7))
    sum += d;
  EXPECT_GT(sum, 0.0);
}

TEST(SimWorld, AnOfflineRobotCarriesOnItsRunAndIsUnreachableUntilBack) {
  SimWorld w = make_world();
  ASSERT_TRUE(w.clean_zone(1, Zone{1, "z", {}, Rect{4, 1, 7, 3}}));
  for (int i = 0; i < 8; ++i)
    w.step();
  ASSERT_TRUE(w.set_online(1, false));
  EXPECT_EQ(w.status(1).error().code, Errc::Offline);
  EXPECT_EQ(w.stop(1).error().code, Errc::Offline);
  w.step();
  EXPECT_NE(w.phase(1), SimWorld::Phase::Docked) << "a lost link does not stop the run";
  run_until_docked(w, 1);
  ASSERT_TRUE(w.set_online(1, true));
  auto s = w.status(1);
  EXPECT_TRUE(s->docked);
  EXPECT_EQ(s->alert, kRunCompleted);
  EXPECT_EQ(w.stats(1).runs_completed, 1);
  EXPECT_EQ(w.stats(1).runs_aborted, 0);
}

TEST(SimWorld, PauseResumeStopAndSendToBase) {
  SimWorld w = make_world();
  Zone zone{1, "z", {}, Rect{4, 1, 7, 3}};
  ASSERT_TRUE(w.clean_zone(1, zone));
  for (int i = 0; i < 3; ++i)
    w.step();
  Cell before = w.position(1);
  ASSERT_TRUE(w.pause(1));
  EXPECT_EQ(w.status(1)->state, RobotState::Paused);
  EXPECT_TRUE(w.status(1)->commands.resume);
  for (int i = 0; i < 5; ++i)
    w.step();
  EXPECT_EQ(w.position(1), before);
  ASSERT_TRUE(w.resume(1));
  w.step();
  EXPECT_NE(w.position(1), before);
  ASSERT_TRUE(w.stop(1));
  EXPECT_EQ(w.status(1)->state, RobotState::Idle);
  EXPECT_FALSE(w.status(1)->docked);
  ASSERT_TRUE(w.send_to_base(1));
  EXPECT_EQ(w.status(1)->action, RobotAction::Docking);
  run_until_docked(w, 1);
  EXPECT_TRUE(w.status(1)->docked);
  EXPECT_EQ(w.send_to_base(1).error().code, Errc::Rejected);
  EXPECT_EQ(w.pause(1).error().code, Errc::Rejected);
}

TEST(SimWorld, EstimateUsesCurrentPosition) {
  SimWorld w = make_world();
  Zone zone{1, "z", {}, Rect{4, 1, 7, 3}};
  EXPECT_EQ(w.estimate(1, zone)->move, 5);
  ASSERT_TRUE(w.clean_zone(1, Zone{2, "far", {}, Rect{7, 3, 8, 4}}));
  for (int i = 0; i < 4; ++i)
    w.step();
  EXPECT_EQ(w.estimate(1, zone)->move, 4 + 5);
  EXPECT_EQ(w.estimate(9, zone).error().code, Errc::NotFound);
}

}  // namespace
}  // namespace roboclean::sim

namespace roboclean::sim {
namespace {

// Containment: peanut flour on (3,0), on the straight way from the base (0,0) to a zone in the
// top right corner. Without a quarantine the robot drives over it and its wheels carry traces;
// with one it drives around and nothing spreads.
TEST(SimWorld, AQuarantinedSpillIsDrivenAroundAndWheelsCarryTracesOtherwise) {
  for (bool quarantined : {false, true}) {
    SimWorld w = make_world();
    w.set_carry_traces(true);
    w.add_dirt(Cell{3, 0}, 5.0, w.material("peanut_flour"));
    if (quarantined) w.quarantine(42, {Cell{3, 0}});
    Zone zone{7, "z", {}, Rect{6, 0, 8, 2}};
    ASSERT_TRUE(w.clean_zone(1, zone));
    run_until_docked(w, 1);
    if (quarantined) {
      EXPECT_EQ(w.traces_laid(), 0);
      EXPECT_EQ(w.material_cells(), 1) << "only the spill itself";
      EXPECT_EQ(w.quarantine_crossings(), 0);
    } else {
      EXPECT_GT(w.traces_laid(), 0);
      EXPECT_GT(w.material_cells(), 1) << "traces beyond the spill";
      EXPECT_LE(w.traces_laid(), 3 * kTraceCells) << "each crossing marks at most kTraceCells";
    }
  }
}

TEST(SimWorld, AQuarantineWithNoWayAroundIsCrossedCountedAndLifted) {
  SimWorld w = make_world({}, "8 1 1 0\nBEEEEEEE\n");  // one corridor
  w.quarantine(42, {Cell{3, 0}});
  EXPECT_TRUE(w.quarantined(Cell{3, 0}));
  ASSERT_TRUE(w.clean_zone(1, Zone{7, "z", {}, Rect{6, 0, 8, 1}}));
  EXPECT_EQ(w.quarantine_crossings(), 1) << "the only way goes through it";
  run_until_docked(w, 1);
  w.lift_quarantine(42);
  EXPECT_FALSE(w.quarantined(Cell{3, 0}));
  int64_t before = w.quarantine_crossings();
  ASSERT_TRUE(w.clean_zone(1, Zone{7, "z", {}, Rect{6, 0, 8, 1}}));
  EXPECT_EQ(w.quarantine_crossings(), before);
}

}  // namespace
}  // namespace roboclean::sim

namespace roboclean::sim {
namespace {

// A seeded factory hour, as BM_SimulateOneHour200Robots runs it at a fifth of its size: its
// totals are pinned so that a faster simulator (or route search) shows it gives the same run.
// Shortest routes may differ among equals; the totals may not.
TEST(SimWorldPinned, ASeededFactoryHourKeepsItsTotals) {
  constexpr int kW = 200, kH = 200, kRobots = 40;
  std::string text = fmt::format("{} {} {} 0\n", kW, kH, kRobots);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      char c = 'E';
      if (y == 0 && x % (kW / kRobots) == 0) c = 'B';
      if (y > 0 && y % 20 == 0 && x % 50 > 2) c = 'O';  // conveyor lines with gaps
      text += c;
    }
    text += '\n';
  }
  auto map = parse_factory_map(text, "pinned.map");
  ASSERT_TRUE(map) << map.error().message;
  std::vector<Zone> zones;
  for (int i = 0; i < 20; ++i) {
    int x = (i * 97) % (kW - 12), y = 1 + (i * 53) % (kH - 20);
    if (y % 20 == 0) ++y;
    zones.push_back({i + 1, "z" + std::to_string(i + 1), {}, Rect{x, y, x + 10, y + 6}});
  }
  SimulatorConfig config;  // the default seed and dirt
  SimWorld world(std::move(*map), config);
  size_t next = 0;
  for (int step = 0; step < 3600; ++step) {
    if (step % 60 == 0) {
      for (RobotId r = 1; r <= kRobots; ++r)
        if (world.phase(r) == SimWorld::Phase::Docked)
          (void)world.clean_zone(r, zones[next++ % zones.size()]);
    }
    world.step();
  }
  RobotStats total;
  for (RobotId r = 1; r <= kRobots; ++r) {
    const RobotStats& s = world.stats(r);
    total.travel_cells += s.travel_cells;
    total.cleaned_cells += s.cleaned_cells;
    total.busy_steps += s.busy_steps;
    total.runs_completed += s.runs_completed;
    total.runs_aborted += s.runs_aborted;
    total.recharges += s.recharges;
  }
  double dirt = 0;
  for (size_t i = 0; i < size_t(kW) * size_t(kH); ++i)
    dirt += world.dirt_at(i);
  EXPECT_DOUBLE_EQ(dirt, 3710.0) << "the dirt left, and so the random draws";
  EXPECT_EQ(total.travel_cells, 47831);
  EXPECT_EQ(total.cleaned_cells, 9208);
  EXPECT_EQ(total.busy_steps, 118535);
  EXPECT_EQ(total.runs_completed, 145);
  EXPECT_EQ(total.runs_aborted, 0);
  EXPECT_EQ(total.recharges, 0);
}

}  // namespace
}  // namespace roboclean::sim
