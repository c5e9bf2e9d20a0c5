// Every way a task enters the fleet (API, speech, schedule, ad hoc generator, allergen hits, the
// restart), each assigned a durable id and committed to the store before anyone is told "yes".
#pragma once

#include <spdlog/logger.h>

#include <memory>
#include <string>

#include "agents/fleet.hpp"
#include "base/executor.hpp"
#include "base/logging.hpp"
#include "daemon/api/metrics.hpp"
#include "daemon/api/service_port.hpp"
#include "daemon/store/store.hpp"
#include "nir_sensor/link/allergen_detector.hpp"

namespace roboclean::service {

class TaskIntake final : public api::TaskIntakePort {
 public:
  TaskIntake(Executor& executor, FleetControl& fleet, store::Store& store, api::Metrics& metrics);

  // Reads the highest id ever stored, so new ids never repeat an old one.
  Result<void> init();
  // Submits and stores; Errc::NotFound for an unknown zone, Errc::Io when the store fails
  // (then the fleet forgets the task again).
  Result<TaskRecord> submit(TaskRequest request, const std::string& client = {}) override;
  // Announces the stored unfinished tasks again, with their ids; returns how many.
  Result<size_t> restore();
  // Stores the alert for a sensor's hit and the task it caused (submitted through submit(), or
  // none); counts it.
  // @p evidence: the spectrum and class limits as JSON ("" for none).
  Result<store::AllergenAlert> record_alert(const nir::AllergenHit& hit, std::optional<TaskId> task,
                                            std::string evidence = {});

 private:
  Executor& executor_;
  FleetControl& fleet_;
  store::Store& store_;
  api::Metrics& metrics_;
  std::shared_ptr<spdlog::logger> log_;
  TaskId last_id_ = 0;
};

}  // namespace roboclean::service
