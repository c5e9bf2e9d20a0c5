// Text and JSON reports of a scenario run.
#include <fmt/format.h>

#include "daemon/config/step_period.hpp"
#include "daemon/scenario/scenario_runner.hpp"

namespace roboclean::scenario {
namespace {

std::string clock_at(const Scenario& s, int64_t step) {
  int64_t t = s.start_seconds + config::scenario_seconds_at(step, s.seconds_per_step);
  int64_t day = t / 86400;
  t %= 86400;
  std::string hms = fmt::format("{:02}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60);
  return day == 0 ? hms : fmt::format("day {} {}", day + 1, hms);
}

std::string bid_text(const std::optional<double>& v) {
  return v ? fmt::format("{:g}", *v) : std::string("refuse");
}

}  // namespace

std::string format_report(const Scenario& s, const ScenarioResult& r) {
  std::string out =
      fmt::format("scenario {}: {}x{} map, {} robots, {} zones, {} tasks, strategy {}, seed {}\n",
                  s.name, s.map.grid.width(), s.map.grid.height(), s.map.robot_count,
                  s.zones.size(), s.tasks.size(), r.strategy, s.seed);
  out += "\nauctions\n";
  for (size_t i = 0; i < r.auctions.size(); ++i) {
    const AuctionRecord& a = r.auctions[i];
    std::string bids;
    for (const Bid& b : a.bids) {
      bids += fmt::format("{}robot {} {}", bids.empty() ? "" : ", ", b.robot, bid_text(b.value));
    }
    out +=
        fmt::format("  #{:<3} step {:>6}  task {:<4} manager robot {}  bids: {}  -> {}{}\n", a.id,
                    r.auction_steps[i], a.task, a.manager, bids,
                    a.winner ? fmt::format("robot {}", *a.winner) : "no winner",
                    a.exchanged_for ? fmt::format("  (exchange; robot {} takes task {} in return)",
                                                  *a.held_by, *a.exchanged_for)
                    : a.held_by     ? fmt::format("  (re-auction; held by robot {})", *a.held_by)
                                    : "");
  }
  out += "\ntasks\n";
  for (const TaskOutcome& t : r.tasks) {
    out += fmt::format(
        "  task {:<4} zone {:<3} prio {}  {:<9} robot {:<3} start {:<10} finish {:<10} "
        "deadline {}  {}\n",
        t.spec.id, t.spec.zone, t.spec.priority, to_string(t.state),
        t.robot ? std::to_string(*t.robot) : "-", t.start ? clock_at(s, *t.start) : "-",
        t.finish ? clock_at(s, *t.finish) : "-", clock_at(s, t.spec.deadline_step),
        t.late ? fmt::format("LATE by {} steps", t.lateness) : "on time");
  }
  const Totals& x = r.totals;
  out += fmt::format(
      "\ntotals: {} done, {} unfinished, {} deadlines missed, total lateness {} steps, makespan "
      "{} steps ({}), travel {} cells, utilisation {:.1f}%, {} messages, run {} steps\n",
      x.done, x.unfinished, x.missed_deadlines, x.total_lateness, x.makespan,
      clock_at(s, x.makespan), x.travel, 100.0 * x.utilisation, x.messages, x.steps);
  return out;
}

nlohmann::json to_json(const Scenario& s, const ScenarioResult& r) {
  using nlohmann::json;
  json auctions = json::array();
  for (size_t i = 0; i < r.auctions.size(); ++i) {
    const AuctionRecord& a = r.auctions[i];
    json bids = json::object();
    for (const Bid& b : a.bids) {
      bids[std::to_string(b.robot)] = b.value ? json(*b.value) : json(nullptr);
    }
    auctions.push_back(
        {{"id", a.id},
         {"step", r.auction_steps[i]},
         {"task", a.task},
         {"manager", a.manager},
         {"bids", bids},
         {"winner", a.winner ? json(*a.winner) : json(nullptr)},
         {"held_by", a.held_by ? json(*a.held_by) : json(nullptr)},
         {"exchanged_for", a.exchanged_for ? json(*a.exchanged_for) : json(nullptr)}});
  }
  json tasks = json::array();
  for (const TaskOutcome& t : r.tasks) {
    tasks.push_back({{"id", t.spec.id},
                     {"zone", t.spec.zone},
                     {"priority", t.spec.priority},
                     {"deadline", t.spec.deadline_step},
                     {"robot", t.robot ? json(*t.robot) : json(nullptr)},
                     {"state", to_string(t.state)},
                     {"start", t.start ? json(*t.start) : json(nullptr)},
                     {"finish", t.finish ? json(*t.finish) : json(nullptr)},
                     {"late", t.late},
                     {"lateness", t.lateness},
                     {"auctions", t.auctions}});
  }
  const Totals& x = r.totals;
  return {{"scenario", s.name},
          {"strategy", r.strategy},
          {"seed", s.seed},
          {"auctions", auctions},
          {"tasks", tasks},
          {"totals",
           {{"done", x.done},
            {"unfinished", x.unfinished},
            {"missed_deadlines", x.missed_deadlines},
            {"total_lateness", x.total_lateness},
            {"makespan", x.makespan},
            {"travel", x.travel},
            {"utilisation", x.utilisation},
            {"messages", x.messages},
            {"steps", x.steps}}}};
}

}  // namespace roboclean::scenario
