// The Botvac console (neato_serial/console, console_reply) over a scripted transport: each
// command the console sends makes the next part of the input readable as the robot's answer
// (stale replies, cut frames and runaway streams included), and each reply that comes through
// goes to its parser. Any bytes must give a value or an error.
#include <cstdlib>

#include "neato_serial/console.hpp"
#include "tests/fuzz/scripted_link.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  using namespace roboclean::neato_serial;
  fuzz::SteppingClock clock;
  fuzz::ScriptedLink link(fuzz::as_text(data, size));
  ConsoleTiming timing;
  timing.gap = timing.gap_after_test_mode = Duration(0);
  timing.max_reply = 16 * 1024;
  Console console(link, clock, timing);
  auto reply = [&](const char* command) { return console.run(command); };
  if (auto r = reply("GetVersion")) (void)parse_version(*r);
  if (auto r = reply("GetCharger")) (void)parse_charger(*r);
  if (auto r = reply("GetErr")) (void)parse_errors(*r);
  if (auto r = reply("GetLDSScan")) {
    auto scan = parse_lds_scan(*r);
    if (scan && scan->valid_count() > 360) std::abort();
  }
  if (auto r = reply("GetMotors LeftWheel RightWheel")) (void)parse_motors(*r);
  if (auto r = reply("GetDigitalSensors")) (void)parse_digital_sensors(*r);
  if (auto r = reply("GetAnalogSensors")) {
    auto a = parse_analog_sensors(*r);
    if (a && (a->drop_left_mm < 0 || a->drop_right_mm < 0)) std::abort();
  }
  return 0;
}
