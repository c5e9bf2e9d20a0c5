// How simulation steps map to time, in one place: the real period of a simulated step (a map's
// STEP_MS, or what the configuration says) and a scenario's factory seconds per step.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>

#include "agents/factory_map.hpp"
#include "base/time.hpp"

namespace roboclean::config {

/// Real time per step of a simulation of @p map: @p configured if set, else the map's STEP_MS,
/// but never less than @p floor (a map's 0 means "as fast as possible", which a timer cannot).
inline Duration step_period(const FactoryMap& map, std::optional<Duration> configured = {},
                            Duration floor = Duration{1}) {
  return configured.value_or(std::max(floor, Duration{map.step_ms}));
}

/// Factory time per step of a scenario with @p seconds_per_step.
inline Duration scenario_step_period(int64_t seconds_per_step) {
  return std::chrono::seconds(seconds_per_step);
}

/// Seconds after a scenario's start at which step @p step begins.
inline int64_t scenario_seconds_at(int64_t step, int64_t seconds_per_step) {
  return step * seconds_per_step;
}

/// The step that @p seconds after a scenario's start fall in.
inline int64_t scenario_step_at(int64_t seconds, int64_t seconds_per_step) {
  return seconds / std::max<int64_t>(1, seconds_per_step);
}

}  // namespace roboclean::config
