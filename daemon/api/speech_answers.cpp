// Queries answered in words from the fleet's snapshot and the open alerts.
#include <fmt/format.h>

#include <algorithm>

#include "daemon/api/speech_executor.hpp"

namespace roboclean::api {
namespace {

using speech::QueryKind;

std::string zone_name(const std::vector<Zone>& zones, ZoneId id) {
  for (const auto& z : zones)
    if (z.id == id) return z.name;
  return fmt::format("zone {}", id);
}

const TaskRecord* find_task(const std::vector<TaskRecord>& tasks, TaskId id) {
  for (const auto& t : tasks)
    if (t.task.id == id) return &t;
  return nullptr;
}

bool offline(const RobotView& r) {
  return r.agent == AgentState::Unallocated || !r.status;
}

std::string where(const RobotView& r, const std::vector<TaskRecord>& tasks,
                  const std::vector<Zone>& zones) {
  std::string who = fmt::format("Robot {}", r.id);
  if (offline(r)) return who + " is offline; where it is is not known";
  const RobotStatus& s = *r.status;
  std::optional<ZoneId> zone = s.zone;
  if (!zone && r.running) {
    if (const TaskRecord* t = find_task(tasks, *r.running)) zone = t->task.zone;
  }
  if (s.docked) return who + (s.charging ? " is on its base, charging" : " is on its base");
  if (s.action == RobotAction::Docking) return who + " is on its way back to its base";
  if (zone) {
    if (s.state == RobotState::Paused)
      return fmt::format("{} is paused in {}", who, zone_name(zones, *zone));
    if (r.running) return fmt::format("{} is in {}", who, zone_name(zones, *zone));
  }
  return who + " is off its base; its exact place is not known";
}

std::string doing(const RobotView& r, const std::vector<TaskRecord>& tasks,
                  const std::vector<Zone>& zones) {
  std::string who = fmt::format("Robot {}", r.id);
  if (offline(r)) return who + " is offline";
  const RobotStatus& s = *r.status;
  std::string now;
  if (r.running) {
    const TaskRecord* t = find_task(tasks, *r.running);
    now = fmt::format("{} is cleaning {} (task {})", who,
                      t ? zone_name(zones, t->task.zone) : "a zone", *r.running);
  } else if (s.state == RobotState::Error) {
    now = fmt::format("{} has an error{}", who, s.error.empty() ? "" : ": " + s.error);
  } else if (s.state == RobotState::Paused) {
    now = who + " is paused";
  } else if (s.action == RobotAction::Docking) {
    now = who + " is going back to its base";
  } else if (s.docked) {
    now = who + (s.charging ? " is charging on its base" : " is idle on its base");
  } else {
    now = who + " is idle";
  }
  size_t waiting = r.tasks.size() - (r.running ? 1 : 0);
  if (waiting > 0)
    now += fmt::format(", with {} more task{} waiting", waiting, waiting == 1 ? "" : "s");
  return now;
}

std::string battery(const RobotView& r) {
  if (offline(r)) return fmt::format("Robot {} is offline", r.id);
  return fmt::format("Robot {}'s battery is at {} percent{}", r.id, r.status->charge,
                     r.status->charging ? ", charging" : "");
}

std::string sentences(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) {
    if (!out.empty()) out += " ";
    out += p + ".";
  }
  return out;
}

}  // namespace

std::string answer_query(const speech::Intent& i, const std::vector<RobotView>& robots,
                         const std::vector<TaskRecord>& tasks, const std::vector<Zone>& zones,
                         const std::vector<store::AllergenAlert>& open_alerts) {
  std::vector<const RobotView*> asked;
  for (const auto& r : robots)
    if (!i.robot || r.id == *i.robot) asked.push_back(&r);
  if (i.robot && asked.empty()) return fmt::format("There is no robot {}.", *i.robot);
  std::vector<std::string> parts;
  switch (i.query) {
    case QueryKind::Where:
      for (auto* r : asked)
        parts.push_back(where(*r, tasks, zones));
      break;
    case QueryKind::Doing:
      for (auto* r : asked)
        parts.push_back(doing(*r, tasks, zones));
      break;
    case QueryKind::Battery:
      for (auto* r : asked)
        parts.push_back(battery(*r));
      break;
    case QueryKind::Remaining: {
      std::vector<const TaskRecord*> open;
      for (const auto& t : tasks)
        if (!is_final(t.task.state)) open.push_back(&t);
      std::sort(open.begin(), open.end(),
                [](auto* a, auto* b) { return allocated_before(a->task, b->task); });
      if (open.empty()) return "Nothing is left to clean.";
      std::vector<std::string> items;
      for (size_t k = 0; k < std::min<size_t>(open.size(), 5); ++k) {
        const TaskRecord& t = *open[k];
        std::string state = t.task.state == TaskState::Running
                                ? fmt::format("being cleaned by robot {}", t.robot.value_or(0))
                            : t.robot ? fmt::format("for robot {}", *t.robot)
                                      : std::string("waiting");
        items.push_back(fmt::format("{} {}", zone_name(zones, t.task.zone), state));
      }
      std::string more = open.size() > 5 ? fmt::format(", and {} more", open.size() - 5) : "";
      return fmt::format("{} task{} left: {}{}.", open.size(), open.size() == 1 ? " is" : "s are",
                         fmt::join(items, "; "), more);
    }
    case QueryKind::Alerts: {
      if (open_alerts.empty()) return "There are no open allergen alerts.";
      std::vector<std::string> items;
      for (size_t k = 0; k < std::min<size_t>(open_alerts.size(), 3); ++k) {
        const auto& a = open_alerts[k];
        std::string what = a.allergen;
        std::replace(what.begin(), what.end(), '_', ' ');
        items.push_back(fmt::format("{} in {} at {}", what,
                                    a.zone ? zone_name(zones, *a.zone) : "an unknown zone",
                                    format_clock(a.at)));
      }
      return fmt::format("{} open allergen alert{}: {}.", open_alerts.size(),
                         open_alerts.size() == 1 ? "" : "s", fmt::join(items, "; "));
    }
    case QueryKind::Team: {
      size_t online = 0, cleaning = 0;
      for (const auto& r : robots) {
        online += offline(r) ? 0 : 1;
        cleaning += r.running ? 1 : 0;
      }
      size_t open = size_t(std::count_if(
          tasks.begin(), tasks.end(), [](const TaskRecord& t) { return !is_final(t.task.state); }));
      parts.push_back(fmt::format("{} robot{}, {} online, {} cleaning", robots.size(),
                                  robots.size() == 1 ? "" : "s", online, cleaning));
      parts.push_back(fmt::format("{} task{} open", open, open == 1 ? "" : "s"));
      parts.push_back(open_alerts.empty()
                          ? std::string("no open allergen alerts")
                          : fmt::format("{} open allergen alert{}", open_alerts.size(),
                                        open_alerts.size() == 1 ? "" : "s"));
      break;
    }
  }
  if (parts.empty()) return "There are no robots.";
  return sentences(parts);
}

}  // namespace roboclean::api
