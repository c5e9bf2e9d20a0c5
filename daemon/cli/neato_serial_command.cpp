// roboclean neato-serial probe DEVICE [--lds-wait MS]: a site check of a Botvac on its serial
// console in about a minute. It only reads, and turns the laser scanner for one scan: no wheel,
// brush or vacuum moves. The exit code is 0 when every check passed.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <thread>

#include "base/clock.hpp"
#include "daemon/cli/commands.hpp"
#include "neato_serial/console.hpp"
#include "neato_serial/console_device.hpp"
#include "neato_serial/driver.hpp"

namespace roboclean::cli {
namespace {

using namespace neato_serial;

constexpr const char* kUsage =
    "usage: roboclean neato-serial probe DEVICE [--lds-wait MS]\n"
    "  DEVICE: /dev/serial/by-id/..., /dev/ttyACM0, a UART tty, or usb:2108[:PRODUCT]\n"
    "  --lds-wait: how long the scanner spins up before the scan (default 2000 ms)";

struct Probe {
  Console& console;
  int problems = 0;

  void line(const std::string& what, const std::string& text) {
    std::cout << fmt::format("{:<10} {}\n", what, text);
  }
  void problem(const std::string& what, const std::string& text) {
    ++problems;
    line(what, "PROBLEM: " + text);
  }
  template <typename Parse>
  auto read(const std::string& what, const std::string& command, Parse parse)
      -> decltype(parse(std::declval<ConsoleReply>())) {
    auto reply = console.run(command);
    if (!reply) {
      problem(what, reply.error().message);
      return std::unexpected(reply.error());
    }
    auto value = parse(*reply);
    if (!value) problem(what, value.error().message);
    return value;
  }
};

std::string fault_text(const std::optional<ConsoleFault>& f) {
  return f ? fmt::format("{} ({})", f->name, f->code) : "none";
}

void check_scan(Probe& p, Duration spin_up) {
  for (const char* command : {"TestMode On", "SetLDSRotation On"}) {
    auto r = p.console.run(command);
    if (!r || !r->lines.empty()) {
      p.problem("scanner",
                fmt::format("{}: {}", command, r ? r->lines.front() : r.error().message));
      return;
    }
  }
  std::this_thread::sleep_for(spin_up);
  auto scan = p.read("scanner", "GetLDSScan", parse_lds_scan);
  if (scan && scan->rotation_hz <= 0) {
    p.problem("scanner", "not turning (ROTATION_SPEED 0): a dead or unplugged scanner");
  } else if (scan) {
    auto nearest = std::min_element(
        scan->readings.begin(), scan->readings.end(), [](const LdsReading& a, const LdsReading& b) {
          return (a.valid() ? a.distance_mm : 1 << 30) < (b.valid() ? b.distance_mm : 1 << 30);
        });
    int valid = scan->valid_count();
    std::string text = fmt::format("turning at {:.2f} Hz, {} of 360 readings are ranges",
                                   scan->rotation_hz, valid);
    if (valid > 0) {
      text += fmt::format(", nearest {:.2f} m at {} degrees", nearest->distance_mm / 1000.0,
                          nearest - scan->readings.begin());
    }
    if (valid < 180) {
      p.problem("scanner", text + " (fewer than half: a dirty or blocked window?)");
    } else {
      p.line("scanner", text);
    }
  }
  // Hand the robot back to its firmware whatever happened above.
  (void)p.console.run("SetLDSRotation Off");
  (void)p.console.run("TestMode Off");
}

int probe(Args& args) {
  auto device_text = args.next_positional();
  auto wait_text = args.value("--lds-wait");
  args.finish();
  if (!device_text) args.error("missing DEVICE");
  auto wait =
      wait_text ? to_integer(args, "--lds-wait", *wait_text) : std::optional<long long>(2000);
  if (wait && (*wait < 0 || *wait > 10000)) args.error("--lds-wait: 0 to 10000 ms");
  if (!args.ok() || !wait) return usage_error(args, kUsage);
  auto device = ConsoleDevice::parse(*device_text);
  if (!device) {
    std::cerr << "roboclean: " << device.error().message << "\n";
    return kExitCliUsage;
  }
  SystemClock clock;
  ConsoleTransport link(*device, clock);
  Console console(link, clock);
  Probe p{console};
  p.line("device", device->describe());
  auto version = p.read("identity", "GetVersion", parse_version);
  if (!version) return kExitFailure;  // nothing else will answer either
  p.line("identity",
         fmt::format("{}, software {}, serial MAC {}",
                     version->model.empty() ? "model not given" : version->model, version->software,
                     version->serial_mac.empty() ? "not given" : version->serial_mac));
  if (auto c = p.read("battery", "GetCharger", parse_charger)) {
    p.line("battery", fmt::format("{} %{}{}", c->fuel_percent,
                                  c->external_power ? ", on its base or charger" : ", off its base",
                                  c->charging ? " (charging)" : ""));
    if (c->battery_failure) p.problem("battery", "the robot reports a battery failure");
  }
  if (auto e = p.read("errors", "GetErr", parse_errors)) {
    std::string text = "error " + fault_text(e->error) + ", alert " + fault_text(e->alert);
    if (e->error) {
      p.problem("errors", text);
    } else {
      p.line("errors", text);
    }
  }
  if (auto s = p.read("sensors", "GetDigitalSensors", parse_digital_sensors)) {
    std::string text = fmt::format(
        "bin {}, bumper {}, wheels {}", s->bin_in ? "in" : "OUT", s->bumped ? "PRESSED" : "free",
        s->left_wheel_dropped || s->right_wheel_dropped ? "DROPPED" : "down");
    if (!s->bin_in || s->bumped || s->left_wheel_dropped || s->right_wheel_dropped) {
      p.problem("sensors", text);
    } else {
      p.line("sensors", text);
    }
  }
  if (auto d = p.read("drops", "GetAnalogSensors", parse_analog_sensors)) {
    // On its base the floor is right below both: a high reading is a dirty or covered sensor,
    // or a robot held up, and our own driving would stop at every move.
    const int32_t cliff = neato_serial::DriveSettings{}.cliff_mm;
    std::string text =
        fmt::format("drop sensors left {} mm, right {} mm", d->drop_left_mm, d->drop_right_mm);
    if (d->drop_left_mm > cliff || d->drop_right_mm > cliff)
      p.problem("drops", text + fmt::format(" (over {} mm reads as a drop)", cliff));
    else
      p.line("drops", text);
  }
  if (auto m = p.read("wheels", "GetMotors LeftWheel RightWheel", parse_motors)) {
    p.line("wheels", fmt::format("odometry left {} mm, right {} mm", m->left_mm, m->right_mm));
  }
  check_scan(p, Duration(*wait));
  p.line("verdict",
         p.problems == 0 ? "every check passed" : fmt::format("{} problem(s) above", p.problems));
  return p.problems == 0 ? kExitOk : kExitFailure;
}

}  // namespace

int neato_serial_command(Args& args) {
  auto sub = args.next_positional();
  if (sub == "probe") return probe(args);
  args.error(sub ? "unknown neato-serial command '" + *sub + "'" : "missing neato-serial command");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
