#include "daemon/api/json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>

#include "agents/factory_map.hpp"

namespace roboclean::api {

using nlohmann::json;

std::string format_time(TimePoint t) {
  return format_utc(t);
}

std::optional<TimePoint> parse_time(std::string_view text) {
  int y, mo, d, h, mi, s, ms = 0;
  char tail = 0;
  std::string str(text);
  int n = std::sscanf(str.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3d%c", &y, &mo, &d, &h, &mi, &s, &ms,
                      &tail);
  if (n != 8) {
    ms = 0;
    n = std::sscanf(str.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &s, &tail);
    if (n != 7) return std::nullopt;
  }
  if (tail != 'Z') return std::nullopt;
  std::chrono::year_month_day ymd{std::chrono::year(y), std::chrono::month(unsigned(mo)),
                                  std::chrono::day(unsigned(d))};
  if (!ymd.ok() || h > 23 || mi > 59 || s > 60) return std::nullopt;
  return TimePoint(std::chrono::sys_days(ymd).time_since_epoch() + std::chrono::hours(h) +
                   std::chrono::minutes(mi) + std::chrono::seconds(s) + Duration(ms));
}

json to_json(const Zone& z) {
  return {{"id", z.id},
          {"name", z.name},
          {"aliases", z.aliases},
          {"rect", {z.rect.x0, z.rect.y0, z.rect.x1, z.rect.y1}}};
}

namespace {
template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}
json opt_time(const std::optional<TimePoint>& t) {
  return t ? json(format_time(*t)) : json(nullptr);
}
}  // namespace

json to_json(const TaskRecord& r) {
  return {{"id", r.task.id},
          {"zone", r.task.zone},
          {"deadline", format_time(r.task.deadline)},
          {"priority", r.task.priority},
          {"origin", to_string(r.task.origin)},
          {"arrival", r.task.arrival},
          {"state", to_string(r.task.state)},
          {"manager", opt(r.manager)},
          {"robot", opt(r.robot)},
          {"requested_robot", opt(r.requested)},
          {"submitted", format_time(r.submitted)},
          {"started", opt_time(r.started)},
          {"finished", opt_time(r.finished)},
          {"auctions", r.auctions},
          {"interruptible", r.task.interruptible},
          {"suspensions", r.suspensions},
          {"swept", r.swept},
          {"note", r.note}};
}

json to_json(const RobotView& v) {
  json status = nullptr;
  if (v.status) {
    const RobotStatus& s = *v.status;
    status = {{"state", to_string(s.state)},
              {"action", to_string(s.action)},
              {"charge", s.charge},
              {"docked", s.docked},
              {"charging", s.charging},
              {"error", s.error},
              {"alert", s.alert},
              {"zone", opt(s.zone)},
              {"serviceable", is_serviceable(s)}};
  }
  return {{"id", v.id},
          {"name", v.name},
          {"model", v.model},
          {"agent", v.agent == AgentState::Allocated ? "allocated" : "unallocated"},
          {"online", v.online},
          {"in_service", v.in_service},
          {"held", v.held},
          {"status", status},
          {"last_error", v.last_error},
          {"last_error_source", v.last_error_source == ErrorSource::Poll      ? "poll"
                                : v.last_error_source == ErrorSource::Command ? "command"
                                                                              : ""},
          {"last_error_at", v.last_error_at ? json(format_time(*v.last_error_at)) : json()},
          {"tasks", v.tasks},
          {"running", opt(v.running)},
          {"checking", v.checking}};
}

namespace {

json auction_json(const AuctionRecord& a, const std::vector<Bid>& bids) {
  json list = json::array();
  for (const auto& b : bids)
    list.push_back({{"robot", b.robot}, {"bid", opt(b.value)}});
  return {{"id", a.id},
          {"task", a.task},
          {"manager", a.manager},
          {"opened", format_time(a.opened)},
          {"closed", format_time(a.closed)},
          {"bids", list},
          {"winner", opt(a.winner)},
          {"held_by", opt(a.held_by)},
          {"exchanged_for", opt(a.exchanged_for)}};
}

}  // namespace

json to_json(const AuctionRecord& a) {
  return auction_json(a, a.bids);
}

json auction_event_json(const AuctionRecord& a, size_t lowest) {
  std::vector<Bid> proposals;
  for (const Bid& b : a.bids) {
    if (b.value) proposals.push_back(b);
  }
  size_t proposed = proposals.size();
  size_t n = std::min(lowest, proposed);
  std::partial_sort(proposals.begin(), proposals.begin() + std::ptrdiff_t(n), proposals.end(),
                    [](const Bid& x, const Bid& y) { return *x.value < *y.value; });
  proposals.resize(n);
  json out = auction_json(a, proposals);
  out["proposed"] = proposed;
  out["refused"] = a.bids.size() - proposed;
  return out;
}

static double seconds_between(TimePoint from, TimePoint to) {
  return std::chrono::duration<double>(to - from).count();
}

json to_json(const store::AllergenAlert& a) {
  return {{"id", a.id},
          {"at", format_time(a.at)},
          {"sensor", a.sensor},
          {"allergen", a.allergen},
          {"confidence", a.confidence},
          {"robot", opt(a.robot)},
          {"zone", opt(a.zone)},
          {"task", opt(a.task)},
          {"acknowledged", opt_time(a.acknowledged)},
          {"acknowledged_by", a.acknowledged_by},
          {"acknowledged_note", a.acknowledged_note},
          {"contained", opt_time(a.contained)},
          {"cleaned", opt_time(a.cleaned)},
          {"time_to_contain_s", a.contained ? json(seconds_between(a.at, *a.contained)) : json()},
          {"time_to_clean_s", a.cleaned ? json(seconds_between(a.at, *a.cleaned)) : json()},
          {"has_spectrum", a.has_evidence}};
}

json alert_evidence(const store::AllergenAlert& a) {
  if (a.evidence.empty()) return nullptr;
  json e = json::parse(a.evidence, nullptr, false);
  return e.is_discarded() ? json(nullptr) : e;
}

json to_json(const store::TaskHistoryEntry& e) {
  return {{"at", format_time(e.at)}, {"state", to_string(e.state)}, {"robot", opt(e.robot)}};
}

Result<Zone> zone_from_json(const json& body) {
  if (!body.is_object()) return fail(Errc::Invalid, "body: must be a JSON object");
  Zone z;
  auto id = body.find("id");
  if (id == body.end() || !id->is_number_integer() || id->get<int64_t>() < 0) {
    return fail(Errc::Invalid, "id: required, a non-negative integer");
  }
  z.id = id->get<int64_t>();
  auto name = body.find("name");
  if (name != body.end() && !name->is_string())
    return fail(Errc::Invalid, "name: must be a string");
  z.name = name != body.end() ? name->get<std::string>() : fmt::format("Zone {}", z.id);
  if (z.name.size() > 1000) return fail(Errc::Invalid, "name: at most 1000 bytes");
  if (auto aliases = body.find("aliases"); aliases != body.end()) {
    if (!aliases->is_array()) return fail(Errc::Invalid, "aliases: must be an array of strings");
    if (aliases->size() > 50) return fail(Errc::Invalid, "aliases: at most 50");
    for (const auto& a : *aliases) {
      if (!a.is_string()) return fail(Errc::Invalid, "aliases: must be an array of strings");
      if (a.get_ref<const std::string&>().size() > 1000)
        return fail(Errc::Invalid, "aliases: each at most 1000 bytes");
      z.aliases.push_back(a.get<std::string>());
    }
  }
  auto rect = body.find("rect");
  if (rect == body.end() || !rect->is_array() || rect->size() != 4) {
    return fail(Errc::Invalid, "rect: required, four integers [X, Y, X1, Y1]");
  }
  for (const auto& v : *rect) {
    // Checked as int64 first: get<int32_t>() would silently wrap 2^40 into some other cell.
    if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<uint64_t>() > INT32_MAX) ||
        v.get<int64_t>() < 0 || v.get<int64_t>() > kMaxMapSide) {
      return fail(Errc::Invalid,
                  fmt::format("rect: must be four integers, each 0..{}", kMaxMapSide));
    }
  }
  z.rect = Rect{(*rect)[0].get<int32_t>(), (*rect)[1].get<int32_t>(), (*rect)[2].get<int32_t>(),
                (*rect)[3].get<int32_t>()};
  return z;
}

}  // namespace roboclean::api
