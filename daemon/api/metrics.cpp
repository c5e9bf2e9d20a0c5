#include "daemon/api/metrics.hpp"

#include <fmt/format.h>

#include <chrono>

#include "base/caught.hpp"

namespace roboclean::api {

void Histogram::observe(double seconds) {
  for (size_t i = 0; i < bounds_.size(); ++i) {
    if (seconds <= bounds_[i]) ++buckets_[i];
  }
  ++count_;
  sum_ += seconds;
}

void Histogram::render(std::string& out, const std::string& name, const std::string& labels) const {
  std::string sep = labels.empty() ? "" : ",";
  for (size_t i = 0; i < bounds_.size(); ++i) {
    out +=
        fmt::format("{}_bucket{{{}{}le=\"{}\"}} {}\n", name, labels, sep, bounds_[i], buckets_[i]);
  }
  out += fmt::format("{}_bucket{{{}{}le=\"+Inf\"}} {}\n", name, labels, sep, count_);
  std::string braces = labels.empty() ? "" : "{" + labels + "}";
  out += fmt::format("{}_sum{} {}\n{}_count{} {}\n", name, braces, sum_, name, braces, count_);
}

void Metrics::auction_closed(const AuctionRecord& a) {
  std::lock_guard lock(mutex_);
  ++auctions_;
  if (!a.winner) ++auctions_unawarded_;
  for (const auto& b : a.bids)
    ++(b.value ? proposals_ : refusals_);
  auction_duration_.observe(std::chrono::duration<double>(a.closed - a.opened).count());
}

void Metrics::poll(double seconds, bool ok) {
  std::lock_guard lock(mutex_);
  ++polls_;
  if (!ok) ++poll_errors_;
  poll_latency_.observe(seconds);
}

void Metrics::command(bool ok) {
  std::lock_guard lock(mutex_);
  ++commands_;
  if (!ok) ++command_errors_;
}

void Metrics::allergen_hit() {
  std::lock_guard lock(mutex_);
  ++allergen_hits_;
}

void Metrics::allergen_contained(double seconds) {
  std::lock_guard lock(mutex_);
  contained_.observe(seconds);
}

void Metrics::allergen_cleaned(double seconds) {
  std::lock_guard lock(mutex_);
  cleaned_.observe(seconds);
}

void Metrics::api_request(const std::string& route, int status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, status}];
  api_latency_[route].observe(seconds);
}

void Metrics::task_submitted(TaskOrigin origin) {
  std::lock_guard lock(mutex_);
  ++submitted_[origin];
}

void Metrics::reload(bool ok) {
  std::lock_guard lock(mutex_);
  ++(ok ? reloads_ok_ : reloads_failed_);
}

void Metrics::deadlines(int64_t overdue, int64_t at_risk) {
  std::lock_guard lock(mutex_);
  overdue_ = overdue;
  at_risk_ = at_risk;
}

namespace {
void header(std::string& out, const char* name, const char* type, const char* help) {
  out += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
}
// A counter without labels.
void counter(std::string& out, const char* name, const char* help, uint64_t value) {
  header(out, name, "counter", help);
  out += fmt::format("{} {}\n", name, value);
}
}  // namespace

std::string Metrics::render(const std::vector<RobotView>& robots,
                            const std::map<TaskState, int64_t>& tasks, size_t zones,
                            const std::optional<VoiceCounts>& voice,
                            const std::optional<MqttCounts>& mqtt) const {
  std::string out;
  header(out, "roboclean_robots", "gauge",
         "Robots by state (offline: the agent does not hear from it; out_of_service: taken out "
         "by an operator).");
  std::map<std::string, int> by_state{{"offline", 0}, {"unallocated", 0}, {"out_of_service", 0}};
  for (RobotState s : {RobotState::Idle, RobotState::Busy, RobotState::Paused, RobotState::Error}) {
    by_state[to_string(s)] = 0;
  }
  for (const auto& r : robots) {
    if (!r.online || !r.status) {
      ++by_state["offline"];
    } else {
      ++by_state[to_string(r.status->state)];
    }
    if (r.agent == AgentState::Unallocated) ++by_state["unallocated"];
    if (!r.in_service) ++by_state["out_of_service"];
  }
  for (const auto& [s, n] : by_state)
    out += fmt::format("roboclean_robots{{state=\"{}\"}} {}\n", s, n);
  header(out, "roboclean_tasks", "gauge",
         "Tasks by state: the open ones the fleet holds, the finished ones stored.");
  std::map<std::string, int64_t> tasks_by_state;
  for (int s = 0; s <= int(TaskState::Cancelled); ++s)
    tasks_by_state[to_string(TaskState(s))] = 0;
  for (const auto& [state, n] : tasks)
    tasks_by_state[to_string(state)] += n;
  for (const auto& [s, n] : tasks_by_state) {
    out += fmt::format("roboclean_tasks{{state=\"{}\"}} {}\n", s, n);
  }
  header(out, "roboclean_zones", "gauge", "Cleaning zones known to the fleet.");
  out += fmt::format("roboclean_zones {}\n", zones);

  std::lock_guard lock(mutex_);
  header(out, "roboclean_tasks_overdue", "gauge", "Open tasks past their deadline.");
  out += fmt::format("roboclean_tasks_overdue {}\n", overdue_);
  header(out, "roboclean_tasks_at_risk", "gauge",
         "Open tasks whose zone takes longer to sweep than the time left.");
  out += fmt::format("roboclean_tasks_at_risk {}\n", at_risk_);
  header(out, "roboclean_tasks_submitted_total", "counter", "Tasks accepted, by origin.");
  for (int o = 0; o <= int(TaskOrigin::Allergen); ++o) {
    auto it = submitted_.find(TaskOrigin(o));
    out += fmt::format("roboclean_tasks_submitted_total{{origin=\"{}\"}} {}\n",
                       to_string(TaskOrigin(o)), it != submitted_.end() ? it->second : 0);
  }
  counter(out, "roboclean_auctions_total", "Contract-net auctions closed.", auctions_);
  counter(out, "roboclean_auctions_unawarded_total", "Auctions nobody could take.",
          auctions_unawarded_);
  header(out, "roboclean_bids_total", "counter", "Replies to calls for proposals.");
  out += fmt::format("roboclean_bids_total{{kind=\"propose\"}} {}\n", proposals_);
  out += fmt::format("roboclean_bids_total{{kind=\"refuse\"}} {}\n", refusals_);
  header(out, "roboclean_auction_duration_seconds", "histogram", "From cfp to award.");
  auction_duration_.render(out, "roboclean_auction_duration_seconds", "");
  counter(out, "roboclean_allergen_hits_total", "Allergen detections from sensors.",
          allergen_hits_);
  header(out, "roboclean_allergen_time_to_contain_seconds", "histogram",
         "From an allergen hit to a robot setting off to clean its zone.");
  contained_.render(out, "roboclean_allergen_time_to_contain_seconds", "");
  header(out, "roboclean_allergen_time_to_clean_seconds", "histogram",
         "From an allergen hit to its zone cleaned.");
  cleaned_.render(out, "roboclean_allergen_time_to_clean_seconds", "");
  counter(out, "roboclean_polls_total", "Robot status queries.", polls_);
  counter(out, "roboclean_poll_errors_total", "Robot status queries that failed.", poll_errors_);
  header(out, "roboclean_poll_duration_seconds", "histogram", "Robot status query latency.");
  poll_latency_.render(out, "roboclean_poll_duration_seconds", "");
  counter(out, "roboclean_commands_total", "Robot commands sent.", commands_);
  counter(out, "roboclean_command_errors_total", "Robot commands that failed.", command_errors_);
  header(out, "roboclean_config_reloads_total", "counter", "Configuration reloads.");
  out += fmt::format("roboclean_config_reloads_total{{result=\"ok\"}} {}\n", reloads_ok_);
  out += fmt::format("roboclean_config_reloads_total{{result=\"failed\"}} {}\n", reloads_failed_);
  if (voice) {
    counter(out, "roboclean_voice_utterances_total", "Utterances cut from the microphones.",
            voice->utterances);
    counter(out, "roboclean_voice_woken_total", "Utterances that began with the wake phrase.",
            voice->woken);
    counter(out, "roboclean_voice_asked_again_total",
            "Woken utterances too unsure to act on (asked again).", voice->asked_again);
    counter(out, "roboclean_voice_commands_total", "Heard sentences carried out.",
            voice->carried_out);
    counter(out, "roboclean_voice_failures_total",
            "Microphone threads that threw (logged, and the microphone restarted).",
            voice->failures);
  }
  if (mqtt) {
    header(out, "roboclean_mqtt_connected", "gauge", "1 while the MQTT broker is connected.");
    out += fmt::format("roboclean_mqtt_connected {}\n", mqtt->connected ? 1 : 0);
    counter(out, "roboclean_mqtt_connects_total", "MQTT sessions the broker accepted.",
            mqtt->connects);
    counter(out, "roboclean_mqtt_connect_failures_total", "MQTT connects refused or failed.",
            mqtt->connect_failures);
    counter(out, "roboclean_mqtt_published_total", "MQTT messages the broker acknowledged.",
            mqtt->published);
    counter(out, "roboclean_mqtt_refused_total", "MQTT messages refused (e.g. by the ACL).",
            mqtt->refused);
    counter(out, "roboclean_mqtt_received_total", "MQTT messages received.", mqtt->received);
    header(out, "roboclean_mqtt_dropped_total", "counter",
           "MQTT messages dropped from the full outbox while the broker was away.");
    out += fmt::format("roboclean_mqtt_dropped_total{{kind=\"state\"}} {}\n", mqtt->dropped_state);
    out += fmt::format("roboclean_mqtt_dropped_total{{kind=\"event\"}} {}\n", mqtt->dropped_events);
    header(out, "roboclean_mqtt_queued", "gauge", "MQTT messages waiting for the broker.");
    out += fmt::format("roboclean_mqtt_queued {}\n", mqtt->queued);
  }
  header(out, "roboclean_caught_exceptions_total", "counter",
         "Jobs that threw, by component (logged and dropped; robocleand went on).");
  for (const auto& [component, n] : caught_counts())
    out += fmt::format("roboclean_caught_exceptions_total{{component=\"{}\"}} {}\n", component, n);
  header(out, "roboclean_api_requests_total", "counter", "Control API requests.");
  for (const auto& [key, n] : requests_) {
    out += fmt::format("roboclean_api_requests_total{{route=\"{}\",code=\"{}\"}} {}\n", key.first,
                       key.second, n);
  }
  header(out, "roboclean_api_request_duration_seconds", "histogram", "Control API latency.");
  for (const auto& [route, h] : api_latency_) {
    h.render(out, "roboclean_api_request_duration_seconds", fmt::format("route=\"{}\"", route));
  }
  return out;
}

}  // namespace roboclean::api
