#include "agents/bid_strategy.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace roboclean {
namespace {

// Walks the robot's plan: every zone is a trip out from the base, a sweep and a trip back; the
// robot recharges on the base before a trip its battery could not finish.
class Planner {
 public:
  explicit Planner(const BidContext& c) : Planner(*c.battery, c.charge) {}
  Planner(const BatteryModel& battery, double charge) : battery_(battery), charge_(charge) {}

  void return_home(int64_t steps) {
    time_ += steps;
    charge_ -= battery_.drain_per_travel_step * double(steps);
  }
  // Returns the step at which the zone is clean.
  int64_t trip(int64_t out, int64_t clean, int64_t back, int64_t already_done = 0) {
    double travel = battery_.drain_per_travel_step * double(out + back);
    double need = travel + battery_.drain_per_clean_step * double(clean);
    if (already_done == 0 && need > 100.0 - battery_.reserve && travel < 100.0 - battery_.reserve) {
      return trip_in_legs(out, clean, back, travel);
    }
    if (already_done == 0 && charge_ - need < battery_.reserve) {
      double target = std::min(100.0, battery_.reserve + need);
      time_ += int64_t((target - charge_) / battery_.charge_per_step) + 1;
      charge_ = target;
    }
    int64_t remaining_out = std::max<int64_t>(0, out - already_done);
    int64_t remaining_clean =
        std::max<int64_t>(0, clean - std::max<int64_t>(0, already_done - out));
    time_ += remaining_out + remaining_clean;
    int64_t finished = time_;
    time_ += back;
    charge_ -= need;
    return finished;
  }
  int64_t now() const { return time_; }

 private:
  // A zone no full charge covers: clean until the reserve, home, charge full, back to where it
  // stopped; every extra leg costs the trip out and back and a full charge.
  int64_t trip_in_legs(int64_t out, int64_t clean, int64_t back, double travel) {
    const double usable = 100.0 - battery_.reserve;
    const double per_leg = usable - travel;  // cleaning a full leg can do
    const double full_charge_steps = usable / battery_.charge_per_step;
    double sweeping = battery_.drain_per_clean_step * double(clean);
    double first = std::max(0.0, charge_ - battery_.reserve - travel);
    if (first < 0.25 * per_leg) {  // not worth starting: charge first
      time_ += int64_t((100.0 - charge_) / battery_.charge_per_step) + 1;
      charge_ = 100.0;
      first = per_leg;
    }
    double rest = std::max(0.0, sweeping - first);
    int64_t extra = int64_t(std::ceil(rest / per_leg));
    time_ += out + clean + extra * (out + back + int64_t(full_charge_steps));
    int64_t finished = time_;
    time_ += back;
    double last = extra > 0 ? rest - double(extra - 1) * per_leg : sweeping;
    charge_ = std::max(0.0, (extra > 0 ? 100.0 : charge_) - travel - last);
    return finished;
  }

  const BatteryModel& battery_;
  double charge_;
  int64_t time_ = 0;
};

// What a zone too big for one charge adds to its CleanTime even from a full battery: the trips
// home and back and the charges between its legs (0 for a zone one charge covers).
int64_t charging_between_legs(const BidContext& c, int64_t out, int64_t clean, int64_t back) {
  return Planner(*c.battery, 100.0).trip(out, clean, back) - (out + clean);
}

// The paper's bid, with CleanTime counting the charges a zone bigger than one charge needs.
class PaperStrategy final : public BidStrategy {
 public:
  std::string_view name() const override { return "paper"; }
  std::optional<double> bid(const BidContext& c) const override {
    if (!c.available) return std::nullopt;
    int64_t legs = charging_between_legs(c, c.out, c.estimate.clean, c.out);
    return double(c.estimate.move + c.estimate.clean + legs) * double(c.queue->size());
  }
};

// The finer estimates when the backend has them, else the paper's.
int64_t sweep_of(const Estimate& e) {
  return e.sweep > 0 ? e.sweep : e.clean;
}
int64_t back_of(const Estimate& e) {
  return e.sweep > 0 ? e.back : e.out;
}

struct Outcome {
  int64_t finish = 0;                 // steps from now until the new task's zone is clean
  int64_t lateness = 0;               // of the new task
  int64_t extra_lateness_behind = 0;  // added to the tasks it pushes back
  int64_t lateness_behind = 0;        // of the tasks on the list, with the new one in place
  int64_t end = 0;                    // when the robot's last zone would be clean
};

// Plans the queue with and without the new task in its allocation-order place.
Outcome plan(const BidContext& c) {
  auto lateness_of = [&](const Task& t, int64_t finish_steps) {
    int64_t deadline = (t.deadline - c.task->deadline).count() / c.step_ms + c.steps_to_deadline;
    return std::max<int64_t>(0, finish_steps - deadline);
  };
  auto run = [&](bool with_new, Outcome* out) {
    Planner p(c);
    bool placed = !with_new;
    int64_t late_behind = 0;
    bool any_running =
        std::any_of(c.queue->begin(), c.queue->end(), [](auto& q) { return q.running; });
    if (!c.docked && !any_running) p.return_home(c.estimate.move - c.out);
    for (const QueuedWork& q : *c.queue) {
      if (!placed && !q.running && allocated_before(*c.task, q.task)) {
        out->finish = p.trip(c.out, sweep_of(c.estimate), back_of(c.estimate));
        placed = true;
      }
      int64_t finished =
          p.trip(q.out, q.clean, q.back, q.running ? std::max<int64_t>(1, q.elapsed) : 0);
      late_behind += lateness_of(q.task, finished);
    }
    if (!placed) out->finish = p.trip(c.out, sweep_of(c.estimate), back_of(c.estimate));
    out->end = p.now();
    return late_behind;
  };
  Outcome o;
  Outcome ignored;
  int64_t with = run(true, &o);
  int64_t without = run(false, &ignored);
  o.lateness = std::max<int64_t>(0, o.finish - c.steps_to_deadline);
  o.extra_lateness_behind = std::max<int64_t>(0, with - without);
  o.lateness_behind = with;
  return o;
}

class FinishTimeStrategy final : public BidStrategy {
 public:
  std::string_view name() const override { return "finish_time"; }
  std::optional<double> bid(const BidContext& c) const override {
    if (!c.available) return std::nullopt;
    return double(plan(c).finish);
  }
};

class DeadlineStrategy : public BidStrategy {
 public:
  static constexpr double kLatenessWeight = 4.0;
  std::string_view name() const override { return "deadline"; }
  std::optional<double> bid(const BidContext& c) const override {
    if (!c.available) return std::nullopt;
    Outcome o = plan(c);
    return double(o.end) + kLatenessWeight * double(o.lateness + o.extra_lateness_behind);
  }
  std::optional<double> plan_cost(const BidContext& c) const override {
    if (!c.available) return std::nullopt;
    Outcome o = plan(c);
    return double(o.end) + kLatenessWeight * double(o.lateness + o.lateness_behind);
  }
};

class RecontractStrategy final : public DeadlineStrategy {
 public:
  std::string_view name() const override { return "recontract"; }
  bool recontracts() const override { return true; }
};

}  // namespace

std::unique_ptr<BidStrategy> make_paper_strategy() {
  return std::make_unique<PaperStrategy>();
}
std::unique_ptr<BidStrategy> make_finish_time_strategy() {
  return std::make_unique<FinishTimeStrategy>();
}
std::unique_ptr<BidStrategy> make_deadline_strategy() {
  return std::make_unique<DeadlineStrategy>();
}

std::unique_ptr<BidStrategy> make_recontract_strategy() {
  return std::make_unique<RecontractStrategy>();
}

std::vector<std::string> strategy_names() {
  return {"paper", "finish_time", "deadline", "recontract"};
}

Result<std::unique_ptr<BidStrategy>> make_strategy(std::string_view name) {
  if (name == "paper") return make_paper_strategy();
  if (name == "finish_time") return make_finish_time_strategy();
  if (name == "deadline") return make_deadline_strategy();
  if (name == "recontract") return make_recontract_strategy();
  return fail(Errc::Invalid, fmt::format("unknown bid strategy '{}' (known: {})", name,
                                         fmt::join(strategy_names(), ", ")));
}

}  // namespace roboclean
