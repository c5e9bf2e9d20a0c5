#include "nir_sensor/link/allergen_detector.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>

namespace roboclean::nir {

std::optional<AllergenHit> AllergenDetector::add(const ScanClassification& scan) {
  Run& run = runs_[scan.sensor];
  bool positive = config_.allergens.contains(scan.material) && scan.score >= config_.min_score;
  if (!positive) {
    run = Run{};
    return std::nullopt;
  }
  if (run.count == 0 || run.material != scan.material || run.zone != scan.zone) {
    run = Run{scan.material, scan.zone, 0, 0.0, false};
  }
  ++run.count;
  run.score_sum += scan.score;
  if (run.reported || run.count < config_.consecutive) return std::nullopt;
  run.reported = true;
  return AllergenHit{scan.sensor, scan.robot, scan.zone, scan.material, run.score_sum / run.count,
                     scan.time,   run.count};
}

std::string to_json_line(const AllergenHit& hit) {
  nlohmann::json j;
  j["time"] = format_utc(hit.time, false);
  j["sensor"] = hit.sensor;
  j["robot"] = hit.robot ? nlohmann::json(*hit.robot) : nlohmann::json(nullptr);
  j["zone"] = hit.zone ? nlohmann::json(*hit.zone) : nlohmann::json(nullptr);
  j["material"] = hit.material;
  j["score"] = hit.score;
  j["scans"] = hit.scans;
  return j.dump() + "\n";
}

Result<AllergenLog> AllergenLog::open(const std::string& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (fd < 0) return fail(Errc::Io, path + ": " + std::strerror(errno));
  return AllergenLog(path, fd);
}

AllergenLog::AllergenLog(AllergenLog&& other) noexcept
    : path_(std::move(other.path_)), fd_(other.fd_) {
  other.fd_ = -1;
}

AllergenLog::~AllergenLog() {
  if (fd_ >= 0) ::close(fd_);
}

Result<void> AllergenLog::append(const AllergenHit& hit) {
  std::string line = to_json_line(hit);
  // One write per line with O_APPEND: concurrent writers never interleave inside a line.
  ssize_t n = ::write(fd_, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size())) {
    return fail(Errc::Io, path_ + ": write: " + (n < 0 ? std::strerror(errno) : "short write"));
  }
  if (::fsync(fd_) != 0) return fail(Errc::Io, path_ + ": fsync: " + std::strerror(errno));
  return {};
}

}  // namespace roboclean::nir
