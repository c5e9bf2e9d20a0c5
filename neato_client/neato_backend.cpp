#include "neato_client/neato_backend.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <exception>

#include "base/caught.hpp"

namespace roboclean::neato {

NeatoBackend::NeatoBackend(Executor& executor, NeatoBackendConfig config)
    : executor_(executor),
      owned_transport_(std::make_unique<CurlTransport>(curl_options(config))),
      client_(std::make_unique<NeatoClient>(config, *owned_transport_, Environment::system())),
      in_flight_(executor),
      pool_(config.worker_threads) {
  if (client_->config().factory_map)
    estimator_ = std::make_unique<Estimator>(client_->config().factory_map->grid);
}

NeatoBackend::NeatoBackend(Executor& executor, NeatoBackendConfig config, HttpTransport& transport,
                           Environment env)
    : executor_(executor),
      client_(std::make_unique<NeatoClient>(config, transport, std::move(env))),
      in_flight_(executor),
      pool_(config.worker_threads) {
  if (client_->config().factory_map)
    estimator_ = std::make_unique<Estimator>(client_->config().factory_map->grid);
}

NeatoBackend::~NeatoBackend() {
  alive_->store(false);
  pool_.stop();
}

TransportStats NeatoBackend::transport_stats() const {
  return owned_transport_ ? owned_transport_->stats() : TransportStats{};
}

void NeatoBackend::stop(Duration grace, StoppedCallback stopped) {
  stopped_ = true;
  in_flight_.drain(grace, std::move(stopped));
}

template <class T>
void NeatoBackend::run(RobotId robot, std::function<void(T)> done, std::function<T()> work) {
  done = in_flight_.track(std::move(done));
  if (stopped_) {
    executor_.post([done = std::move(done)]() mutable {
      done(T(fail(Errc::Offline, "the Neato backend is stopping")));
    });
    return;
  }
  pool_.call<T>(fmt::format("robot:{}", robot), executor_, alive_, "neato",
                fmt::format("robot {}", robot), std::move(work), std::move(done));
}

void NeatoBackend::discover(DiscoverCallback done) {
  run<Result<std::vector<RobotInfo>>>(0, std::move(done), [this] { return client_->discover(); });
}

void NeatoBackend::query_status(RobotId robot, StatusCallback done) {
  run<Result<RobotStatus>>(robot, std::move(done), [this, robot]() -> Result<RobotStatus> {
    auto s = client_->state(robot);
    if (!s) return std::unexpected(s.error());
    return s->status;
  });
}

void NeatoBackend::clean_zone(RobotId robot, const Zone& zone, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this, robot, zone]() -> Result<void> {
    auto s = client_->clean_zone(robot, zone);
    if (!s) return std::unexpected(s.error());
    return {};
  });
}

void NeatoBackend::command(RobotId robot, const char* cmd, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this, robot, cmd]() -> Result<void> {
    auto s = client_->command(robot, cmd);
    if (!s) return std::unexpected(s.error());
    return {};
  });
}

void NeatoBackend::stop_cleaning(RobotId robot, CommandCallback done) {
  command(robot, "stopCleaning", std::move(done));
}
void NeatoBackend::pause(RobotId robot, CommandCallback done) {
  command(robot, "pauseCleaning", std::move(done));
}
void NeatoBackend::resume(RobotId robot, CommandCallback done) {
  command(robot, "resumeCleaning", std::move(done));
}
void NeatoBackend::send_to_base(RobotId robot, CommandCallback done) {
  command(robot, "sendToBase", std::move(done));
}
void NeatoBackend::find_me(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this, robot] { return client_->find_me(robot); });
}

void NeatoBackend::bin_emptied(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done),
                    [this, robot] { return client_->dismiss_current_alert(robot); });
}

void NeatoBackend::update_zone(const Zone& zone, std::function<void(RobotId, Result<bool>)> done) {
  for (RobotId robot = 1; client_->serial(robot); ++robot) {
    run<Result<bool>>(
        robot, [robot, done](Result<bool> r) { done(robot, std::move(r)); },
        [this, robot, zone] { return client_->update_zone(robot, zone); });
  }
}

Result<Estimate> NeatoBackend::estimate(RobotId robot, const Zone& zone) {
  if (!estimator_)
    return fail(Errc::Unsupported, "estimates need the factory map in the neato config");
  auto serial = client_->serial(robot);
  if (!serial) return fail(Errc::NotFound, fmt::format("no Neato robot {}", robot));
  for (const auto& p : client_->config().placements) {
    if (p.serial != *serial) continue;
    // A real robot cannot report its position: MoveTime is base -> zone only.
    auto move = estimator_->base_to_zone(p.base_index, zone.rect);
    if (!move) return std::unexpected(move.error());
    return Estimate{*move, Estimator::clean_time(zone.rect)};
  }
  return fail(Errc::Unsupported, fmt::format("robot {} has no base on the factory map", *serial));
}

}  // namespace roboclean::neato
