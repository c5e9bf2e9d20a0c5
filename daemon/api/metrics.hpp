// Counters and latency histograms for Prometheus /metrics, written in the text exposition
// format by hand (Debian 12 has no prometheus-cpp). Thread-safe: HTTP threads record latencies.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "agents/fleet.hpp"
#include "daemon/api/service_port.hpp"

namespace roboclean::api {

class Histogram {
 public:
  static constexpr std::array<double, 12> kBounds = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                     0.05,   0.1,   0.25,   0.5,   1.0,  2.5};
  // From an allergen hit to its zone's cleaning: half a minute to four hours.
  static constexpr std::array<double, 10> kSpillBounds = {30,  60,   120,  300,  600,
                                                          900, 1800, 3600, 7200, 14400};
  Histogram() : Histogram(kBounds) {}
  template <size_t N>
  explicit Histogram(const std::array<double, N>& bounds)
      : bounds_(bounds.begin(), bounds.end()), buckets_(N, 0) {}
  void observe(double seconds);
  void render(std::string& out, const std::string& name, const std::string& labels) const;
  uint64_t count() const { return count_; }

 private:
  std::vector<double> bounds_;
  std::vector<uint64_t> buckets_;
  uint64_t count_ = 0;
  double sum_ = 0.0;
};

class Metrics {
 public:
  void auction_closed(const AuctionRecord& auction);
  void poll(double seconds, bool ok);
  void command(bool ok);
  void allergen_hit();
  // An allergen task began (time to contain) or its zone was done, @p seconds after the hit.
  void allergen_contained(double seconds);
  void allergen_cleaned(double seconds);
  void api_request(const std::string& route, int status, double seconds);
  void task_submitted(TaskOrigin origin);
  void reload(bool ok);
  // Open tasks past their deadline, and at risk of missing it (DeadlineWatch).
  void deadlines(int64_t overdue, int64_t at_risk);

  // The whole exposition; the gauges come from the fleet snapshot, the voice counters (none
  // without a voice front end) from the front end.
  std::string render(const std::vector<RobotView>& robots,
                     const std::map<TaskState, int64_t>& tasks, size_t zones,
                     const std::optional<VoiceCounts>& voice = std::nullopt,
                     const std::optional<MqttCounts>& mqtt = std::nullopt) const;

 private:
  mutable std::mutex mutex_;
  uint64_t auctions_ = 0, auctions_unawarded_ = 0, proposals_ = 0, refusals_ = 0;
  uint64_t polls_ = 0, poll_errors_ = 0, commands_ = 0, command_errors_ = 0, allergen_hits_ = 0;
  uint64_t reloads_ok_ = 0, reloads_failed_ = 0;
  int64_t overdue_ = 0, at_risk_ = 0;
  std::map<TaskOrigin, uint64_t> submitted_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;
  Histogram poll_latency_, auction_duration_;
  Histogram contained_{Histogram::kSpillBounds}, cleaned_{Histogram::kSpillBounds};
  std::map<std::string, Histogram> api_latency_;
};

}  // namespace roboclean::api
