// RobotBackend over the Neato cloud. HTTP runs on a small worker pool (one strand per robot),
// completions come back through Executor::post.
#pragma once

#include <atomic>
#include <memory>

#include "agents/estimates.hpp"
#include "agents/in_flight.hpp"
#include "agents/robot_backend.hpp"
#include "base/executor.hpp"
#include "neato_client/curl_transport.hpp"
#include "neato_client/neato_client.hpp"
#include "neato_client/work_pool.hpp"

namespace roboclean::neato {

class NeatoBackend final : public RobotBackend {
 public:
  // Production: libcurl transport built from the config, the system clock.
  NeatoBackend(Executor& executor, NeatoBackendConfig config);
  // Tests: any transport and environment; @p transport must outlive the backend.
  NeatoBackend(Executor& executor, NeatoBackendConfig config, HttpTransport& transport,
               Environment env);
  ~NeatoBackend() override;
  NeatoBackend(const NeatoBackend&) = delete;
  NeatoBackend& operator=(const NeatoBackend&) = delete;

  // The cloud needs no warm-up; stop() waits for the requests in flight.
  void start() override {}
  void stop(Duration grace, StoppedCallback stopped) override;
  void discover(DiscoverCallback done) override;
  void query_status(RobotId robot, StatusCallback done) override;
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override;
  void stop_cleaning(RobotId robot, CommandCallback done) override;
  void pause(RobotId robot, CommandCallback done) override;
  void resume(RobotId robot, CommandCallback done) override;
  void send_to_base(RobotId robot, CommandCallback done) override;
  void find_me(RobotId robot, CommandCallback done) override;
  // A Botvac notices an emptied bin itself; what remains is its alert: dismissCurrentAlert.
  void bin_emptied(RobotId robot, CommandCallback done) override;
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override;

  // A zone changed at run time: each robot's boundary for it follows (NeatoClient::update_zone),
  // on that robot's strand; @p done gets each robot's answer (true: its boundary was changed).
  void update_zone(const Zone& zone, std::function<void(RobotId, Result<bool>)> done);
  NeatoClient& client() { return *client_; }
  // Transport counters when the backend owns a CurlTransport (zeros otherwise).
  TransportStats transport_stats() const;
  // Requests waiting for a worker (memory bound checks).
  size_t queued() const { return pool_.queued(); }

 private:
  template <class T>
  void run(RobotId robot, std::function<void(T)> done, std::function<T()> work);
  void command(RobotId robot, const char* cmd, CommandCallback done);

  Executor& executor_;
  std::unique_ptr<CurlTransport> owned_transport_;
  std::unique_ptr<NeatoClient> client_;
  std::unique_ptr<Estimator> estimator_;
  InFlight in_flight_;
  bool stopped_ = false;
  std::shared_ptr<std::atomic<bool>> alive_ = std::make_shared<std::atomic<bool>>(true);
  WorkPool pool_;  // last: its threads stop before the client goes away
};

}  // namespace roboclean::neato
