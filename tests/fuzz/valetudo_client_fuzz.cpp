// A Valetudo robot's replies (valetudo_client/): robot info, state attributes, the map, the zone
// limits, commands whose answers are settled from the state, locate, events and their dismissal.
// Each HTTP exchange gets the next reply of the input; any reply must give a value or an error,
// never an exception or undefined behaviour.
#include "tests/fuzz/fake_http.hpp"
#include "valetudo_client/valetudo_client.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  fuzz::ScriptedHttp http(fuzz::as_text(data, size));
  valetudo::ValetudoRobotConfig config{"http://10.0.0.9", "fleet", "fuzz", {}, ""};
  valetudo::ValetudoClient client(1, config, http, {}, [](Duration) {});
  (void)client.identity();
  if (auto a = client.attributes()) (void)to_status(*a);
  (void)client.map_pose();
  (void)client.zone_count();
  (void)client.command(valetudo::Command::Zone, {{100, 100, 400, 300}, {400, 100, 700, 300}});
  (void)client.command(valetudo::Command::Home);
  (void)client.locate();
  if (auto ev = client.events()) {
    for (const auto& id : ev->bin_full)
      (void)client.dismiss(id);
  }
  (void)client.attributes();
  return 0;
}
