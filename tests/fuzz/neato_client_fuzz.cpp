// The Neato client over a scripted transport (neato_client/): login, the robot list, robot
// state, commands, persistent maps and boundaries (a zone clean that creates its boundary), and
// Retry-After on 429/5xx. Each HTTP exchange gets the next reply of the input; any reply must
// give a value or an error, never an exception or undefined behaviour.
#include <memory>

#include "agents/factory_map.hpp"
#include "neato_client/neato_client.hpp"
#include "tests/fuzz/fake_http.hpp"

namespace {

using namespace roboclean;

std::shared_ptr<const FactoryMap> example_map() {
  static const auto map = [] {
    auto m = parse_factory_map(fuzz::source_file("config/paper-10x10.map"), "paper-10x10.map");
    if (!m) std::abort();
    return std::make_shared<const FactoryMap>(std::move(*m));
  }();
  return map;
}

neato::Environment fake_environment() {
  neato::Environment env;
  env.now = [] { return TimePoint{std::chrono::seconds{1'700'000'000}}; };
  auto steady = std::make_shared<int64_t>(0);
  env.steady_now = [steady] { return SteadyTime{Duration{*steady += 1000}}; };
  env.sleep = [](Duration) {};
  env.random = [] { return uint64_t{0x9e3779b97f4a7c15}; };
  return env;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::ScriptedHttp http(fuzz::as_text(data, size));
  neato::NeatoBackendConfig config;
  config.beehive_url = "https://beehive.example/";
  config.email = "fuzz@example.invalid";
  config.password = "fuzz";
  config.create_boundaries = true;
  config.factory_map = example_map();
  config.retry.max_attempts = 2;
  neato::NeatoClient client(config, http, fake_environment());
  (void)client.discover();
  (void)client.state(1);
  (void)client.command(1, "startCleaning");
  Zone zone{1, "fuzz zone", {}, Rect{1, 1, 3, 3}};
  (void)client.clean_zone(1, zone);
  (void)client.command(1, "sendToBase");
  (void)client.persistent_maps(1);
  (void)client.get_map_boundaries(1, "fuzz-map");
  (void)client.state(2);
  return 0;
}
