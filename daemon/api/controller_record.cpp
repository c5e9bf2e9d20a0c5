// GET /api/v1/record: the hygiene record an auditor takes away. What was cleaned, where, when,
// by which robot and on whose request, with the allergen alerts, who acknowledged them and the
// note they left; as JSON or as one CSV file. Read from the store (finished tasks live only
// there) one page at a time: a reply holds at most `limit` records and names the next page in
// a Link header (and, in JSON, in "next"), so a year of records never sits in memory at once.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "daemon/api/controller.hpp"
#include "daemon/api/csv.hpp"
#include "daemon/api/handler_support.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::api {

using nlohmann::json;

namespace {

constexpr size_t kRecordPage = 1000;
constexpr size_t kRecordPageMax = 10'000;
constexpr Duration kRecordDefaultWindow = std::chrono::hours(24 * 7);

const std::vector<std::string> kRecordColumns = {"record",
                                                 "id",
                                                 "time",
                                                 "zone",
                                                 "zone_name",
                                                 "zone_rect",
                                                 "robot",
                                                 "outcome",
                                                 "origin",
                                                 "requested_by",
                                                 "note",
                                                 "priority",
                                                 "deadline",
                                                 "submitted",
                                                 "started",
                                                 "finished",
                                                 "sensor",
                                                 "allergen",
                                                 "confidence",
                                                 "caused_task",
                                                 "acknowledged",
                                                 "acknowledged_by",
                                                 "acknowledged_note",
                                                 "distance",
                                                 "distance_limit",
                                                 "q_residual",
                                                 "q_limit",
                                                 "time_to_contain_s",
                                                 "time_to_clean_s"};

// Where a page starts: in the tasks (after task id N) or, once they are done, in the alerts.
struct Cursor {
  bool alerts = false;
  int64_t after = 0;
};

std::optional<Cursor> parse_cursor(std::string_view text) {
  Cursor c;
  if (text.starts_with("task:")) {
    text.remove_prefix(5);
  } else if (text.starts_with("alert:")) {
    c.alerts = true;
    text.remove_prefix(6);
  } else {
    return std::nullopt;
  }
  auto v = to_int(text);
  if (!v || *v < 0) return std::nullopt;
  c.after = *v;
  return c;
}

// RFC 3339 in UTC ("2024-05-01T06:00:00Z", milliseconds allowed), or a date for its midnight.
std::optional<TimePoint> record_time(const std::string& text) {
  if (text.size() == 10) return parse_time(text + "T00:00:00Z");
  return parse_time(text);
}

std::string rect_text(const Rect& r) {
  return fmt::format("{} {} {} {}", r.x0, r.y0, r.x1, r.y1);
}

json zone_json(ZoneId id, const std::optional<Zone>& z) {
  if (!z) return {{"id", id}, {"name", nullptr}, {"rect", nullptr}};
  return {
      {"id", id}, {"name", z->name}, {"rect", {z->rect.x0, z->rect.y0, z->rect.x1, z->rect.y1}}};
}

std::string text_of(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// What the query asks for.
struct RecordQuery {
  size_t limit = kRecordPage;
  store::RecordWindow window;
  bool csv = false;
  Cursor cursor;
};

// Reads from, to, format, after and limit into @p q; an error reply for a bad one.
std::optional<ApiReply> parse_record_query(const ApiRequest& r, TimePoint now, RecordQuery& q) {
  if (auto it = r.query.find("limit"); it != r.query.end()) {
    auto v = to_int(it->second);
    if (!v || *v < 1 || size_t(*v) > kRecordPageMax)
      return error_reply(400,
                         fmt::format("limit: must be an integer from 1 to {}", kRecordPageMax));
    q.limit = size_t(*v);
  }
  // Up to now included: `to` is exclusive.
  q.window = store::RecordWindow{now - kRecordDefaultWindow, now + Duration(1), 0, q.limit};
  for (const auto& [key, value] : r.query) {
    if (key == "from" || key == "to") {
      auto t = record_time(value);
      if (!t) {
        return error_reply(400, fmt::format("{}: \"{}\" is not an RFC 3339 UTC time such as "
                                            "2024-05-01T06:00:00Z (or a date, 2024-05-01)",
                                            key, quote_bytes(value)));
      }
      (key == "from" ? q.window.from : q.window.to) = *t;
    } else if (key == "format") {
      if (value != "csv" && value != "json")
        return error_reply(400,
                           fmt::format("format: \"{}\" is not csv or json", quote_bytes(value)));
      q.csv = value == "csv";
    } else if (key == "after") {
      auto c = parse_cursor(value);
      if (!c) return error_reply(400, "after: must be task:N or alert:N (from the Link header)");
      q.cursor = *c;
    } else if (key != "limit") {
      return error_reply(400, fmt::format("{}: unknown parameter (from, to, format, after, limit)",
                                          quote_bytes(key)));
    }
  }
  if (r.query.find("from") == r.query.end() && r.query.find("to") != r.query.end())
    q.window.from = q.window.to - kRecordDefaultWindow;
  if (q.window.from >= q.window.to) return error_reply(400, "from: must be before to");
  return std::nullopt;
}

struct RecordPage {
  std::vector<store::RecordTask> tasks;
  std::vector<store::AllergenAlert> alerts;
  std::optional<Cursor> next;
};

// The page: tasks first (id order), then alerts; one more than asked says whether more remain.
Result<RecordPage> read_page(store::Store& store, RecordQuery q) {
  RecordPage page;
  if (!q.cursor.alerts) {
    q.window.after = q.cursor.after;
    q.window.limit = q.limit + 1;
    auto found = store.record_tasks(q.window);
    if (!found) return std::unexpected(found.error());
    page.tasks = std::move(*found);
    if (page.tasks.size() > q.limit) {
      page.tasks.resize(q.limit);
      page.next = Cursor{false, page.tasks.back().task.task.id};
    }
  }
  if (!page.next && q.limit > page.tasks.size()) {
    size_t room = q.limit - page.tasks.size();
    q.window.after = q.cursor.alerts ? q.cursor.after : 0;
    q.window.limit = room + 1;
    auto found = store.record_alerts(q.window);
    if (!found) return std::unexpected(found.error());
    page.alerts = std::move(*found);
    if (page.alerts.size() > room) {
      page.alerts.resize(room);
      page.next = Cursor{true, page.alerts.back().id};
    }
  } else if (!page.next) {
    // The page is full of tasks: say there may be alerts (the next page may be empty).
    page.next = Cursor{true, 0};
  }
  return page;
}

// Each record as JSON; a task's history only in JSON (the CSV has one row per record).
std::vector<json> record_json(const RecordPage& page, const std::vector<Zone>& zones,
                              store::Store& store, bool csv) {
  std::vector<json> records;
  records.reserve(page.tasks.size() + page.alerts.size());
  for (const auto& t : page.tasks) {
    const TaskRecord& rec = t.task;
    // The zone as it was when the task was submitted; the zone now for older tasks.
    std::optional<Zone> zone = t.request.zone ? t.request.zone : zone_by_id(zones, rec.task.zone);
    json j = to_json(rec);
    j["record"] = "task";
    j["zone"] = zone_json(rec.task.zone, zone);
    j["outcome"] = to_string(rec.task.state);
    j["requested_by"] = t.request.client.empty() ? json(nullptr) : json(t.request.client);
    if (!csv) {
      json history = json::array();
      if (auto h = store.history(rec.task.id)) {
        for (const auto& e : *h)
          history.push_back(to_json(e));
      }
      j["history"] = std::move(history);
    }
    records.push_back(std::move(j));
  }
  for (const auto& a : page.alerts) {
    json j = to_json(a);
    j.erase("has_spectrum");
    j["record"] = "alert";
    j["zone"] = a.zone ? zone_json(*a.zone, zone_by_id(zones, *a.zone)) : json(nullptr);
    j["spectrum"] = alert_evidence(a);
    records.push_back(std::move(j));
  }
  return records;
}

// One row per record, in kRecordColumns' order.
std::string record_csv(const std::vector<json>& records) {
  std::string body = csv_row(kRecordColumns);
  for (const json& j : records) {
    const bool task = j["record"] == "task";
    const json& zone = j["zone"];
    const json& e = task ? json(nullptr) : j["spectrum"];
    auto ev = [&](const char* key) { return e.is_object() ? text_of(e.value(key, json())) : ""; };
    std::string rect;
    if (zone.is_object() && zone["rect"].is_array())
      rect = rect_text(Rect{zone["rect"][0].get<int32_t>(), zone["rect"][1].get<int32_t>(),
                            zone["rect"][2].get<int32_t>(), zone["rect"][3].get<int32_t>()});
    body += csv_row({
        text_of(j["record"]),
        text_of(j["id"]),
        text_of(task ? j["submitted"] : j["at"]),
        zone.is_object() ? text_of(zone["id"]) : "",
        zone.is_object() ? text_of(zone["name"]) : "",
        rect,
        text_of(j["robot"]),
        task ? text_of(j["outcome"]) : (j["acknowledged"].is_null() ? "open" : "acknowledged"),
        task ? text_of(j["origin"]) : "",
        task ? text_of(j["requested_by"]) : "",
        task ? text_of(j["note"]) : "",
        task ? text_of(j["priority"]) : "",
        task ? text_of(j["deadline"]) : "",
        task ? text_of(j["submitted"]) : "",
        task ? text_of(j["started"]) : "",
        task ? text_of(j["finished"]) : "",
        task ? "" : text_of(j["sensor"]),
        task ? "" : text_of(j["allergen"]),
        task ? "" : text_of(j["confidence"]),
        task ? "" : text_of(j["task"]),
        task ? "" : text_of(j["acknowledged"]),
        task ? "" : text_of(j["acknowledged_by"]),
        task ? "" : text_of(j["acknowledged_note"]),
        ev("distance"),
        ev("distance_limit"),
        ev("q_residual"),
        ev("q_limit"),
        task ? "" : text_of(j["time_to_contain_s"]),
        task ? "" : text_of(j["time_to_clean_s"]),
    });
  }
  return body;
}

}  // namespace

ApiReply Controller::record(const ApiRequest& r) {
  const TimePoint now = clock_.now();
  RecordQuery q;
  if (auto bad = parse_record_query(r, now, q)) return *bad;
  auto page = read_page(store_, q);
  if (!page) return failed(page.error());
  std::vector<json> records = record_json(*page, fleet_.zones(), store_, q.csv);
  std::string next_query;
  if (page->next) {
    next_query =
        fmt::format("/api/v1/record?from={}&to={}&format={}&limit={}&after={}:{}",
                    format_time(q.window.from), format_time(q.window.to), q.csv ? "csv" : "json",
                    q.limit, page->next->alerts ? "alert" : "task", page->next->after);
  }
  ApiReply done;
  if (!q.csv) {
    done = ok({{"from", format_time(q.window.from)},
               {"to", format_time(q.window.to)},
               {"generated", format_time(now)},
               {"records", std::move(records)},
               {"next", page->next ? json(next_query) : json(nullptr)}});
  } else {
    done = ApiReply{200, record_csv(records), "text/csv; charset=utf-8"};
    done.headers.emplace_back("Content-Disposition", "attachment; filename=\"hygiene-record.csv\"");
  }
  if (page->next) done.headers.emplace_back("Link", "<" + next_query + ">; rel=\"next\"");
  return done;
}

}  // namespace roboclean::api
