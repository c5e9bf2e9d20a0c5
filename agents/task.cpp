#include "agents/task.hpp"

#include <array>

#include <fmt/format.h>

namespace roboclean {
namespace {
constexpr std::array<const char*, 7> kStateNames = {"queued",    "announced", "allocated", "running",
                                                    "done",      "failed",    "cancelled"};
constexpr std::array<const char*, 4> kOriginNames = {"schedule", "operator", "speech", "allergen"};
}  // namespace

const char* to_string(TaskState state) { return kStateNames[size_t(state)]; }
const char* to_string(TaskOrigin origin) { return kOriginNames[size_t(origin)]; }

std::optional<TaskState> task_state_from_string(std::string_view text) {
  for (size_t i = 0; i < kStateNames.size(); ++i) {
    if (text == kStateNames[i]) return TaskState(i);
  }
  return std::nullopt;
}

std::optional<TaskOrigin> task_origin_from_string(std::string_view text) {
  for (size_t i = 0; i < kOriginNames.size(); ++i) {
    if (text == kOriginNames[i]) return TaskOrigin(i);
  }
  return std::nullopt;
}

std::string format_clock(TimePoint t) {
  auto since_midnight = t - std::chrono::floor<std::chrono::days>(t);
  auto minutes = std::chrono::duration_cast<std::chrono::minutes>(since_midnight).count();
  auto seconds = std::chrono::duration_cast<std::chrono::seconds>(since_midnight).count() % 60;
  if (seconds != 0) return fmt::format("{:02}:{:02}:{:02}", minutes / 60, minutes % 60, seconds);
  return fmt::format("{:02}:{:02}", minutes / 60, minutes % 60);
}

}  // namespace roboclean
