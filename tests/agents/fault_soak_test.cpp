// The fault soak: seeded runs of the contract net on the simulator, in virtual time, with random
// faults at every stage of auctions and cleans: robots losing their link and coming back, bins
// full and emptied, batteries run low, start replies lost, a slow backend, tasks cancelled, and
// robocleand killed and restarted. Each run checks that every task ends done or cancelled, none is
// lost, none is done twice, no robot works a zone for a task it does not hold (the one-robot-per-
// task invariant), no agent is left holding work, and the pending timers stay bounded.
//
// ROBOCLEAN_SOAK_RUNS sets the number of runs (CI runs the default; tools/soak.sh runs 1000 and
// more); the figures are printed at the end. To look into a failing seed:
// ROBOCLEAN_SOAK_FIRST_SEED=<seed> ROBOCLEAN_SOAK_RUNS=1 ROBOCLEAN_SOAK_TRACE=1 prints every fault
// and task change.
#include <fmt/format.h>

#include <cstdlib>
#include <set>

#include "tests/agents/contract_net_fixture.hpp"

namespace roboclean::testing {
namespace {

struct SoakFigures {
  int runs = 0;
  int tasks = 0;
  int done = 0;
  int cancelled = 0;
  int failed = 0;
  int faults = 0;
  int restarts = 0;
  int lost = 0;
  int doubled = 0;
  int double_cleans = 0;
  int orphan_seconds = 0;
  int stuck = 0;
  size_t max_pending = 0;
};

int soak_runs() {
  const char* env = std::getenv("ROBOCLEAN_SOAK_RUNS");
  return env != nullptr ? std::max(1, std::atoi(env)) : 200;
}

class FaultSoak : public ContractNet {
 public:
  void TestBody() override {}
  // One seeded run; the figures add up across runs.
  void run_once(uint64_t seed, SoakFigures& f) {
    x_ = seed * 2654435761ULL + 1;
    config_.agent.lost_run_hold = seconds(1800);
    build(below(2) == 0 ? "paper" : "recontract");
    std::set<TaskId> submitted;
    const int tasks = 4 + below(10);
    int made = 0;
    for (int round = 0; round < 30; ++round) {
      if (made < tasks && below(2) == 0) {
        submitted.insert(submit(ZoneId(1 + below(4)), below(3)));
        ++made;
      }
      RobotId r = RobotId(1 + below(3));
      ++f.faults;
      int kind = below(9);
      if (std::getenv("ROBOCLEAN_SOAK_TRACE") != nullptr) {
        std::fprintf(stderr, "%s: fault %d, robot %d %s\n",
                     format_duration(ex_.steady_now().time_since_epoch()).c_str(), kind, int(r),
                     to_string(world().phase(r)));
      }
      switch (kind) {
        case 0:
          (void)world().set_online(r, false);
          break;
        case 1:
          (void)world().set_online(r, true);
          break;
        case 2:
          (void)world().fill_bin(r);
          break;
        case 3:
          (void)world().empty_bin(r);
          break;
        case 4:
          (void)world().set_charge(r, 3 + below(20));
          break;
        case 5:
          faulty_->lose_next_clean_reply = true;
          break;
        case 6:
          if (!submitted.empty()) {
            auto it = submitted.begin();
            std::advance(it, below(int(submitted.size())));
            (void)allocator_->cancel(*it);
          }
          break;
        case 7:
          ++f.restarts;
          crash_and_restart(below(60));
          break;
        default:
          slow_backend(1 + below(8));
          break;
      }
      run_checked(below(120));
    }
    while (made < tasks) {
      submitted.insert(submit(ZoneId(1 + below(4)), below(3)));
      ++made;
    }
    for (RobotId r = 1; r <= 3; ++r) {
      (void)world().set_online(r, true);
      (void)world().empty_bin(r);
    }
    run_checked(30000);
    check(submitted, f);
  }

 private:
  uint64_t x_ = 0;
  uint64_t next() { return (x_ = x_ * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; }
  int below(int n) { return int(next() % uint64_t(n)); }

  // Every poll is held for `secs`, then answered late with a timeout.
  void slow_backend(int secs) {
    faulty_->hold_status = true;
    run_checked(secs);
    faulty_->hold_status = false;
    auto held = std::move(faulty_->held);
    faulty_->held.clear();
    for (auto& done : held)
      done(fail(Errc::Timeout, "no reply"));
  }

  void check(const std::set<TaskId>& submitted, SoakFigures& f) {
    f.tasks += int(submitted.size());
    for (TaskId id : submitted) {
      auto h = ledger_.history.find(id);
      if (h == ledger_.history.end() || !is_final(h->second.back())) {
        ++f.lost;
        auto r = allocator_->task(id);
        ADD_FAILURE() << "task " << id << " did not end: "
                      << (r ? fmt::format("{} on robot {}: {}", to_string(r->task.state),
                                          r->robot.value_or(0), r->note)
                            : std::string("unknown to the allocator"));
        continue;
      }
      TaskState last = h->second.back();
      f.done += last == TaskState::Done ? 1 : 0;
      f.cancelled += last == TaskState::Cancelled ? 1 : 0;
      f.failed += last == TaskState::Failed ? 1 : 0;
      if (last == TaskState::Failed && allocator_->task(id) && allocator_->task(id)->note.empty()) {
        ++f.lost;
        ADD_FAILURE() << "task " << id << " failed without a reason";
      }
      if (ledger_.done[id] > 1) {
        ++f.doubled;
        std::string states;
        for (TaskState st : h->second)
          states += std::string(to_string(st)) + " ";
        ADD_FAILURE() << "task " << id << " done " << ledger_.done[id] << " times: " << states;
      }
    }
    for (const RobotView& v : allocator_->robots()) {
      if (!v.tasks.empty() || v.checking || v.running) {
        ++f.stuck;
        ADD_FAILURE() << "robot " << v.id << " still holds " << v.tasks.size() << " tasks"
                      << (v.checking ? ", checking" : "") << "; " << v.last_error;
      }
    }
    f.double_cleans += double_cleans_;
    f.orphan_seconds += orphan_seconds_;
    EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
    f.max_pending = std::max(f.max_pending, ex_.pending());
    // A few timers per agent (poll, hold, bid) and the simulator's step: never a growing heap.
    EXPECT_LT(ex_.pending(), 64u);
  }
};

TEST(FaultSoakRuns, HoldEveryInvariant) {
  SoakFigures f;
  const int runs = soak_runs();
  const char* first_seed = std::getenv("ROBOCLEAN_SOAK_FIRST_SEED");
  int first = first_seed != nullptr ? std::atoi(first_seed) : 1;
  for (int seed = first; seed < first + runs; ++seed) {
    FaultSoak one;
    one.run_once(uint64_t(seed), f);
    ++f.runs;
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "soak run with seed " << seed << " broke an invariant";
      break;
    }
  }
  std::printf(
      "fault soak: %d runs, %d tasks (%d done, %d cancelled, %d failed), %d faults injected (%d "
      "restarts); "
      "lost %d, done twice %d, cleaned twice at once %d robot-seconds (orphan runs %d, such as "
      "cancels that could not reach an offline robot), agents stuck %d; at most %zu timers "
      "pending\n",
      f.runs, f.tasks, f.done, f.cancelled, f.failed, f.faults, f.restarts, f.lost, f.doubled,
      f.double_cleans, f.orphan_seconds, f.stuck, f.max_pending);
  EXPECT_EQ(f.runs, runs);
  EXPECT_GT(f.done, 0);
}

}  // namespace
}  // namespace roboclean::testing
