#include "agents/task.hpp"

#include <fmt/format.h>

#include <array>

namespace roboclean {
namespace {
constexpr std::array<const char*, 8> kStateNames = {
    "queued", "announced", "allocated", "running", "suspended", "done", "failed", "cancelled"};
constexpr std::array<const char*, 4> kOriginNames = {"schedule", "operator", "speech", "allergen"};
}  // namespace

const char* to_string(TaskState state) {
  return kStateNames[size_t(state)];
}
const char* to_string(TaskOrigin origin) {
  return kOriginNames[size_t(origin)];
}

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

}  // namespace roboclean
