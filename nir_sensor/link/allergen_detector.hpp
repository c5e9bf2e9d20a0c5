// From per-scan classifications to allergen hits: M consecutive positive scans of the same
// material in the same zone make one hit; the run must break before that material/zone can hit
// again. Pure and clock-free: times come with the scans.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "agents/task.hpp"
#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean::nir {

struct ScanClassification {
  std::string sensor;
  std::optional<RobotId> robot;
  std::optional<ZoneId> zone;  // the zone the robot cleans, or the sensor's fixed zone
  std::string material;        // the classifier's label ("unknown" when rejected)
  double score = 0;            // the classifier's confidence for that label
  TimePoint time{};
};

struct AllergenHit {
  std::string sensor;
  std::optional<RobotId> robot;
  std::optional<ZoneId> zone;
  std::string material;
  double score = 0;  // mean score over the run's scans
  TimePoint time{};  // time of the scan that completed the run
  int scans = 0;
};

struct AllergenDetectorConfig {
  int consecutive = 3;                                             // M
  std::set<std::string> allergens{"peanut_flour", "wheat_flour"};  // labels that count
  double min_score = 0.0;  // a positive scan below this score counts as negative
};

class AllergenDetector {
 public:
  explicit AllergenDetector(AllergenDetectorConfig config) : config_(std::move(config)) {}
  /// Feeds one scan; returns a hit when this scan completes a run of M.
  std::optional<AllergenHit> add(const ScanClassification& scan);
  const AllergenDetectorConfig& config() const { return config_; }

 private:
  struct Run {
    std::string material;
    std::optional<ZoneId> zone;
    int count = 0;
    double score_sum = 0;
    bool reported = false;
  };
  AllergenDetectorConfig config_;
  std::map<std::string, Run> runs_;  // per sensor
};

/// Appends hits as JSON lines, fsync'ed one by one so an alert survives a power cut.
class AllergenLog {
 public:
  static Result<AllergenLog> open(const std::string& path);
  AllergenLog(AllergenLog&& other) noexcept;
  AllergenLog& operator=(AllergenLog&&) = delete;
  ~AllergenLog();

  Result<void> append(const AllergenHit& hit);
  const std::string& path() const { return path_; }

 private:
  AllergenLog(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  std::string path_;
  int fd_ = -1;
};

/// {"time":"2026-...Z","sensor":...,"robot":2|null,"zone":5|null,"material":...,"score":...}
std::string to_json_line(const AllergenHit& hit);

}  // namespace roboclean::nir
