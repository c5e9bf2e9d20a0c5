// Allergen alerts: the list, one alert with the spectrum that caused it, and the
// acknowledgement with who gave it and the note they left.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "daemon/api/controller.hpp"
#include "daemon/api/handler_support.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::api {

using nlohmann::json;

namespace {

constexpr size_t kMaxNoteChars = 1000;

// Code points in well-formed UTF-8 (the HTTP layer has checked the body is well formed).
size_t code_points(std::string_view s) {
  size_t n = 0;
  for (unsigned char c : s)
    n += (c & 0xC0) != 0x80 ? 1 : 0;
  return n;
}

}  // namespace

ApiReply Controller::alerts(const ApiRequest& r) {
  ApiReply reply;
  bool bad = false;
  size_t limit = limit_param(r, 100, reply, bad);
  if (bad) return reply;
  bool open_only = false;
  if (auto it = r.query.find("open"); it != r.query.end()) {
    if (it->second != "true" && it->second != "false") {
      return error_reply(400, "open: must be true or false");
    }
    open_only = it->second == "true";
  }
  auto found = store_.alerts(open_only, limit);
  if (!found) return failed(found.error());
  json out = json::array();
  for (const auto& a : *found)
    out.push_back(to_json(a));
  return ok(out);
}

ApiReply Controller::alert(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  auto found = store_.alert(*id);
  if (!found) return failed(found.error());
  if (!found->has_value()) return error_reply(404, fmt::format("no alert {}", *id));
  json out = to_json(**found);
  out["spectrum"] = alert_evidence(**found);
  return ok(out);
}

ApiReply Controller::acknowledge_alert(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  std::string note;
  // An empty body acknowledges without a note (older clients send none or "{}").
  if (!r.body.empty()) {
    auto body = object_body(r, {"note"}, reply);
    if (!body) return reply;
    if (auto n = body->find("note"); n != body->end()) {
      if (!n->is_string()) return error_reply(400, "note: must be a string");
      note = n->get<std::string>();
      if (code_points(note) > kMaxNoteChars) {
        return error_reply(400, fmt::format("note: at most {} characters ({} given)", kMaxNoteChars,
                                            code_points(note)));
      }
      for (unsigned char c : note) {
        if (c < 0x20 && c != '\n' && c != '\t')
          return error_reply(400, "note: control characters other than newline and tab");
      }
    }
  }
  auto before = store_.alert(*id);
  if (!before) return failed(before.error());
  if (!before->has_value()) return error_reply(404, fmt::format("no alert {}", *id));
  if ((**before).acknowledged) {
    return error_reply(
        409, fmt::format("alert {}: already acknowledged by {} at {}", *id,
                         (**before).acknowledged_by, format_time(*(**before).acknowledged)));
  }
  auto done = store_.acknowledge_alert(*id, clock_.now(), r.client, note);
  if (!done) return failed(done.error());
  if (!*done) return error_reply(404, fmt::format("no alert {}", *id));
  auto after = store_.alert(*id);
  if (!after || !after->has_value()) return ok({{"acknowledged", *id}});
  json out{{"acknowledged", *id}, {"alert", to_json(**after)}};
  if (hub_ != nullptr) hub_->publish("alert_acknowledged", safe_dump(out));
  return ok(out);
}

}  // namespace roboclean::api
