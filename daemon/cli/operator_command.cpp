// roboclean status | robots | zones | tasks | alerts: the operator's view of a running
// robocleand, as tables or (--json) as the API's JSON.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/cli/api_client.hpp"
#include "daemon/cli/commands.hpp"

namespace roboclean::cli {
namespace {

using nlohmann::json;

constexpr const char* kConnection = "[--api URL | --socket PATH] [--token-file PATH] [--json]";

std::string text(const json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

void print_table(const std::vector<std::string>& head,
                 const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(head.size());
  for (size_t i = 0; i < head.size(); ++i)
    width[i] = head[i].size();
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i)
      width[i] = std::max(width[i], r[i].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (size_t i = 0; i < cells.size(); ++i) {
      out += i + 1 == cells.size() ? cells[i] : fmt::format("{:<{}}  ", cells[i], width[i]);
    }
    std::cout << out << "\n";
  };
  line(head);
  for (const auto& r : rows)
    line(r);
}

void task_table(const json& tasks) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : tasks) {
    rows.push_back({text(t["id"]), text(t["zone"]), text(t["state"]), text(t["robot"]),
                    text(t["priority"]), text(t["deadline"]), text(t["origin"]), text(t["note"])});
  }
  print_table({"ID", "ZONE", "STATE", "ROBOT", "PRIO", "DEADLINE", "ORIGIN", "NOTE"}, rows);
}

}  // namespace

int status_command(Args& args) {
  static const std::string usage = std::string("usage: roboclean status ") + kConnection;
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  args.finish();
  if (!args.ok()) return usage_error(args, usage.c_str());
  return show(api.get("/api/v1/status"), as_json, [](const json& s) {
    std::cout << fmt::format("robocleand {} ({} backend, {} bids), up since {}\n",
                             text(s["version"]), text(s["backend"]), text(s["strategy"]),
                             text(s["started"]));
    std::cout << fmt::format("robots: {}/{} online; zones: {}; open allergen alerts: {}\n",
                             text(s["robots"]["online"]), text(s["robots"]["total"]),
                             text(s["zones"]), text(s["open_alerts"]));
    std::string tasks;
    for (const auto& [state, n] : s["tasks"].items()) {
      if (n.get<int>() > 0)
        tasks += fmt::format("{}{} {}", tasks.empty() ? "" : ", ", n.dump(), state);
    }
    std::cout << "tasks: " << (tasks.empty() ? "none" : tasks) << "\n";
    std::vector<std::string> endpoints;
    for (const auto& e : s["api"])
      endpoints.push_back(text(e));
    std::cout << "api: " << fmt::format("{}", fmt::join(endpoints, ", ")) << "\n";
    if (!s["last_reload_error"].get<std::string>().empty()) {
      std::cout << "last reload rejected:\n" << text(s["last_reload_error"]) << "\n";
    }
    std::vector<std::string> pending;
    for (const auto& key : s.value("restart_needed", json::array()))
      pending.push_back(text(key));
    if (!pending.empty())
      std::cout << fmt::format("restart needed for: {}\n", fmt::join(pending, ", "));
  });
}

int robots_command(Args& args) {
  static const std::string usage = std::string("usage: roboclean robots ") + kConnection;
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  args.finish();
  if (!args.ok()) return usage_error(args, usage.c_str());
  return show(api.get("/api/v1/robots"), as_json, [](const json& robots) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& r : robots) {
      const json& s = r["status"];
      std::string tasks;
      for (const auto& t : r["tasks"])
        tasks += (tasks.empty() ? "" : ",") + t.dump();
      std::string state = !r.value("online", false)      ? "offline"
                          : !r.value("in_service", true) ? "out of service"
                          : s.is_null()                  ? "-"
                                                         : text(s["state"]);
      if (r.value("held", false)) state += " (held)";
      std::string error = text(r["last_error"]);
      if (!r["last_error_at"].is_null()) error += " (" + text(r["last_error_at"]) + ")";
      rows.push_back({text(r["id"]), text(r["name"]), state, s.is_null() ? "-" : text(s["action"]),
                      s.is_null() ? "-" : text(s["charge"]) + "%", text(r["running"]),
                      tasks.empty() ? "-" : tasks, error.empty() ? "-" : error});
    }
    print_table({"ID", "NAME", "STATE", "ACTION", "CHARGE", "RUNNING", "TASKS", "LAST ERROR"},
                rows);
  });
}

int robot_command(Args& args) {
  static const std::string usage =
      std::string("usage: roboclean robot ID COMMAND [--by NAME] ") + kConnection +
      "\n  COMMAND: pause | resume | stop | send_to_base | find_me | out_of_service |"
      "\n           return_to_service | bin_emptied";
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  auto id = args.next_positional();
  auto command = args.next_positional();
  auto by = args.value("--by");
  if (!id || !command) args.error("robot: ID and COMMAND are required");
  args.finish();
  if (!args.ok() || !to_integer(args, "ID", *id)) return usage_error(args, usage.c_str());
  json body{{"command", *command}};
  if (by) body["by"] = *by;
  return show(api.post("/api/v1/robots/" + *id + "/commands", body), as_json,
              [&](const json&) { std::cout << fmt::format("robot {}: {} done\n", *id, *command); });
}

// "a; b" -> ["a", "b"]
json alias_list(const std::string& text) {
  json out = json::array();
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(';', start);
    if (end == std::string::npos) end = text.size();
    std::string a = text.substr(start, end - start);
    a.erase(0, a.find_first_not_of(' '));
    a.erase(a.find_last_not_of(' ') + 1);
    if (!a.empty()) out.push_back(a);
    start = end + 1;
  }
  return out;
}

int zones_command(Args& args) {
  static const std::string usage =
      std::string("usage: roboclean zones [list] ") + kConnection +
      "\n       roboclean zones add --rect X0 Y0 X1 Y1 [--name NAME] [--aliases \"A; B\"] [--id N]"
      "\n       roboclean zones set ID [--rect X0 Y0 X1 Y1] [--name NAME] [--aliases \"A; B\"]"
      "\n       roboclean zones delete ID";
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  std::string verb = args.next_positional().value_or("list");
  auto say_zone = [](const char* what) {
    return [what](const json& z) {
      std::cout << fmt::format("zone {} {}: {} [{}]\n", text(z["id"]), what, text(z["name"]),
                               text(z["rect"]));
    };
  };
  if (verb == "add" || verb == "set") {
    auto rect = args.values("--rect", 4);
    auto name = args.value("--name");
    auto aliases = args.value("--aliases");
    auto id = verb == "set" ? args.next_positional() : args.value("--id");
    if (verb == "set" && !id) args.error("zones set: ID is required");
    if (verb == "add" && !rect) args.error("zones add: --rect X0 Y0 X1 Y1 is required");
    json r = json::array();
    if (rect) {
      for (const auto& v : *rect) {
        if (auto n = to_integer(args, "--rect", v)) r.push_back(*n);
      }
    }
    if (id) (void)to_integer(args, "ID", *id);
    args.finish();
    if (!args.ok()) return usage_error(args, usage.c_str());
    json body = json::object();
    if (verb == "set") {
      // PUT replaces the whole zone: start from what it is now.
      auto now = api.get("/api/v1/zones");
      if (!now || now->status >= 400) return show(std::move(now), as_json, [](const json&) {});
      for (const auto& z : now->body) {
        if (text(z["id"]) == *id)
          body = {{"name", z["name"]}, {"aliases", z["aliases"]}, {"rect", z["rect"]}};
      }
      if (body.empty()) {
        std::cerr << "roboclean: no zone " << *id << "\n";
        return kExitFailure;
      }
    } else if (id) {
      body["id"] = std::stoll(*id);
    }
    if (rect) body["rect"] = r;
    if (name) body["name"] = *name;
    if (aliases) body["aliases"] = alias_list(*aliases);
    return verb == "set" ? show(api.put("/api/v1/zones/" + *id, body), as_json, say_zone("changed"))
                         : show(api.post("/api/v1/zones", body), as_json, say_zone("added"));
  }
  if (verb == "delete") {
    auto id = args.next_positional();
    if (!id) args.error("zones delete: ID is required");
    args.finish();
    if (!args.ok() || !to_integer(args, "ID", *id)) return usage_error(args, usage.c_str());
    return show(api.del("/api/v1/zones/" + *id), as_json,
                [&](const json&) { std::cout << "zone " << *id << " deleted\n"; });
  }
  if (verb != "list") {
    args.error("zones: unknown action '" + verb + "' (list, add, set, delete)");
    return usage_error(args, usage.c_str());
  }
  args.finish();
  if (!args.ok()) return usage_error(args, usage.c_str());
  return show(api.get("/api/v1/zones"), as_json, [](const json& zones) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& z : zones) {
      std::string aliases;
      for (const auto& a : z["aliases"])
        aliases += (aliases.empty() ? "" : "; ") + text(a);
      const json& r = z["rect"];
      rows.push_back(
          {text(z["id"]), text(z["name"]),
           fmt::format("{} {} {} {}", r[0].dump(), r[1].dump(), r[2].dump(), r[3].dump()),
           aliases});
    }
    print_table({"ID", "NAME", "RECT", "ALIASES"}, rows);
  });
}

// --interruptible yes|no: whether urgent work may suspend the task.
void interruptible_option(Args& args, json& body) {
  auto v = args.value("--interruptible");
  if (!v) return;
  if (*v == "yes" || *v == "true") {
    body["interruptible"] = true;
  } else if (*v == "no" || *v == "false") {
    body["interruptible"] = false;
  } else {
    args.error("--interruptible: must be yes or no, not '" + *v + "'");
  }
}

int tasks_command(Args& args) {
  static const std::string usage =
      std::string(
          "usage: roboclean tasks [list] [--state S] [--zone Z] [--robot R] [--origin O] "
          "[--from T] [--to T] [--limit N] [--offset N] ") +
      kConnection +
      "\n       roboclean tasks add ZONE [--within 2h | --deadline HH:MM] [--priority N] [--note "
      "TEXT] [--interruptible yes|no]\n       roboclean tasks change ID [--priority N] [--within "
      "2h | --deadline HH:MM] [--interruptible yes|no]"
      "\n       roboclean tasks cancel ID";
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  std::string verb = args.next_positional().value_or("list");
  if (verb == "list") {
    std::string query;
    for (const char* key : {"state", "zone", "robot", "origin", "from", "to", "limit", "offset"}) {
      if (auto v = args.value(std::string("--") + key)) {
        query += fmt::format("{}{}={}", query.empty() ? "?" : "&", key, *v);
      }
    }
    args.finish();
    if (!args.ok()) return usage_error(args, usage.c_str());
    return show(api.get("/api/v1/tasks" + query), as_json, task_table);
  }
  if (verb == "add") {
    auto zone = args.next_positional();
    json body;
    if (auto v = args.value("--within")) body["within"] = *v;
    if (auto v = args.value("--deadline")) body["deadline"] = *v;
    if (auto v = args.value("--priority")) {
      if (auto n = to_integer(args, "--priority", *v)) body["priority"] = *n;
    }
    if (auto v = args.value("--note")) body["note"] = *v;
    interruptible_option(args, body);
    if (!zone) args.error("tasks add: ZONE (id, name or alias) is required");
    args.finish();
    if (!args.ok()) return usage_error(args, usage.c_str());
    bool numeric = !zone->empty() && zone->find_first_not_of("0123456789") == std::string::npos;
    body["zone"] = numeric ? json(std::stoll(*zone)) : json(*zone);
    return show(api.post("/api/v1/tasks", body), as_json, [](const json& t) {
      std::cout << fmt::format("task {} queued for zone {} (deadline {})\n", text(t["id"]),
                               text(t["zone"]), text(t["deadline"]));
    });
  }
  if (verb == "change") {
    auto id = args.next_positional();
    json body = json::object();
    if (auto v = args.value("--within")) body["within"] = *v;
    if (auto v = args.value("--deadline")) body["deadline"] = *v;
    if (auto v = args.value("--priority")) {
      if (auto n = to_integer(args, "--priority", *v)) body["priority"] = *n;
    }
    interruptible_option(args, body);
    if (!id) args.error("tasks change: ID is required");
    if (body.empty()) {
      args.error("tasks change: give --priority, --within, --deadline or --interruptible");
    }
    args.finish();
    if (!args.ok() || !to_integer(args, "ID", *id)) return usage_error(args, usage.c_str());
    bool reauction =
        body.contains("priority") || body.contains("deadline") || body.contains("within");
    return show(api.patch("/api/v1/tasks/" + *id, body), as_json, [reauction](const json& t) {
      std::cout << fmt::format(
          "task {}: priority {}, deadline {}, {}{}\n", text(t["id"]), text(t["priority"]),
          text(t["deadline"]),
          t.value("interruptible", true) ? "interruptible" : "not interruptible",
          reauction ? "; auctioned again" : "");
    });
  }
  if (verb == "cancel") {
    auto id = args.next_positional();
    if (!id) args.error("tasks cancel: ID is required");
    args.finish();
    if (!args.ok()) return usage_error(args, usage.c_str());
    if (!to_integer(args, "ID", *id)) return usage_error(args, usage.c_str());
    return show(api.del("/api/v1/tasks/" + *id), as_json, [](const json& t) {
      std::cout << fmt::format("task {} {}\n", text(t["id"]), text(t["state"]));
    });
  }
  args.error("tasks: unknown action '" + verb + "' (list, add, change, cancel)");
  return usage_error(args, usage.c_str());
}

int alerts_command(Args& args) {
  static const std::string usage = std::string("usage: roboclean alerts [list] [--open] ") +
                                   kConnection + "\n       roboclean alerts ack ID [--note TEXT]";
  ApiClient api = ApiClient::from_args(args);
  bool as_json = args.flag("--json");
  std::string verb = args.next_positional().value_or("list");
  if (verb == "list") {
    bool open = args.flag("--open");
    args.finish();
    if (!args.ok()) return usage_error(args, usage.c_str());
    return show(
        api.get(std::string("/api/v1/alerts") + (open ? "?open=true" : "")), as_json,
        [](const json& alerts) {
          std::vector<std::vector<std::string>> rows;
          for (const auto& a : alerts) {
            rows.push_back({text(a["id"]), text(a["at"]), text(a["allergen"]), text(a["sensor"]),
                            text(a["zone"]), text(a["task"]),
                            a["acknowledged"].is_null() ? "open" : "acknowledged",
                            text(a.value("acknowledged_note", json()))});
          }
          print_table({"ID", "AT", "ALLERGEN", "SENSOR", "ZONE", "TASK", "STATE", "NOTE"}, rows);
        });
  }
  if (verb == "ack") {
    auto id = args.next_positional();
    auto note = args.value("--note");
    if (!id) args.error("alerts ack: ID is required");
    args.finish();
    if (!args.ok() || !to_integer(args, "ID", *id)) return usage_error(args, usage.c_str());
    json body = json::object();
    if (note) body["note"] = *note;
    return show(api.post("/api/v1/alerts/" + *id + "/ack", body), as_json,
                [&](const json&) { std::cout << "alert " << *id << " acknowledged\n"; });
  }
  args.error("alerts: unknown action '" + verb + "' (list, ack)");
  return usage_error(args, usage.c_str());
}

}  // namespace roboclean::cli
