// roboclean record export: the hygiene record (GET /api/v1/record) into one file, page after
// page, so that a year of records never sits in memory: CSV pages are appended without their
// header line, JSON pages' records are written into one "records" array as they arrive. The
// file appears only when complete (written to FILE.part, then renamed).
#include <fmt/format.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/cli/api_client.hpp"
#include "daemon/cli/commands.hpp"

namespace roboclean::cli {
namespace {

using nlohmann::json;

constexpr const char* kRecordUsage =
    "usage: roboclean record export [--from TIME] [--to TIME] [--format csv|json] [-o FILE]\n"
    "                               [--page N] [--api URL | --socket PATH]\n"
    "  TIME: RFC 3339 UTC (2024-05-01T06:00:00Z) or a date (2024-05-01); default: the last 7 "
    "days\n"
    "  -o FILE: where to write (default: standard output); --page: records per request";

// Percent-encodes a query value (RFC 3986 unreserved characters pass).
std::string query_value(const std::string& v) {
  std::string out;
  for (unsigned char c : v) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == ':') {
      out += char(c);
    } else {
      out += fmt::format("%{:02X}", c);
    }
  }
  return out;
}

// Counts CSV records by their first field (task or alert); a quoted note may hold line breaks.
void count_rows(std::string_view body, size_t& tasks, size_t& alerts) {
  bool quoted = false, start = true;
  for (size_t i = 0; i < body.size(); ++i) {
    if (start) {
      if (body.substr(i, 5) == "task,") ++tasks;
      if (body.substr(i, 6) == "alert,") ++alerts;
      start = false;
    }
    if (body[i] == '"') {
      quoted = !quoted;
    } else if (body[i] == '\n' && !quoted) {
      start = true;
    }
  }
}

}  // namespace

int record_command(Args& args) {
  ApiClient api = ApiClient::from_args(args);
  auto verb = args.next_positional();
  auto from = args.value("--from");
  auto to = args.value("--to");
  std::string format = args.value("--format").value_or("csv");
  auto out_path = args.value("-o");
  if (!out_path) out_path = args.value("--output");
  auto page = args.value("--page");
  if (!verb || *verb != "export") args.error("record: the action is export");
  if (format != "csv" && format != "json") args.error("--format: csv or json");
  if (page && !to_integer(args, "--page", *page)) return usage_error(args, kRecordUsage);
  args.finish();
  if (!args.ok()) return usage_error(args, kRecordUsage);

  std::string path = "/api/v1/record?format=" + format;
  if (from) path += "&from=" + query_value(*from);
  if (to) path += "&to=" + query_value(*to);
  if (page) path += "&limit=" + query_value(*page);

  const bool to_stdout = !out_path || *out_path == "-";
  const std::string part = to_stdout ? "" : *out_path + ".part";
  std::ofstream file;
  if (!to_stdout) {
    file.open(part, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "roboclean: cannot write " << part << "\n";
      return kExitFailure;
    }
  }
  std::ostream& out = to_stdout ? std::cout : file;
  auto give_up = [&](const std::string& why) {
    std::cerr << why << "\n";
    if (!to_stdout) {
      file.close();
      std::remove(part.c_str());
    }
    return kExitFailure;
  };

  size_t tasks = 0, alerts = 0, pages = 0;
  for (std::string next = path; !next.empty(); ++pages) {
    auto r = api.get(next);
    if (!r) return give_up("roboclean: " + r.error().message);
    if (r->status >= 400) return give_up(describe_failure(*r));
    if (format == "csv") {
      std::string_view body = r->text;
      if (pages > 0) {
        size_t eol = body.find("\r\n");
        body.remove_prefix(eol == std::string_view::npos ? body.size() : eol + 2);
      }
      count_rows(body, tasks, alerts);
      out << body;
    } else {
      if (!r->body.is_object() || !r->body["records"].is_array())
        return give_up("roboclean: the record reply is not a JSON object with records");
      if (pages == 0) {
        out << "{\"from\":" << r->body["from"].dump() << ",\"to\":" << r->body["to"].dump()
            << ",\"generated\":" << r->body["generated"].dump() << ",\"records\":[";
      }
      for (const json& rec : r->body["records"]) {
        out << (tasks + alerts > 0 ? ",\n" : "\n") << rec.dump();
        (rec.value("record", "") == "task" ? tasks : alerts) += 1;
      }
    }
    next = r->next;
  }
  if (format == "json") out << "\n]}\n";
  out.flush();
  if (!out) return give_up("roboclean: writing the record failed");
  if (!to_stdout) {
    file.close();
    std::error_code ec;
    std::filesystem::rename(part, *out_path, ec);
    if (ec) return give_up("roboclean: " + *out_path + ": " + ec.message());
  }
  std::cerr << fmt::format("{} tasks and {} alerts in {} page(s){}\n", tasks, alerts, pages,
                           to_stdout ? "" : " written to " + *out_path);
  return kExitOk;
}

}  // namespace roboclean::cli
