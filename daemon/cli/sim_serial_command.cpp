// roboclean sim serial --map FILE [--robot N] [--link PATH] [--time-scale X] [--drop X,Y[,MM]]...
// An emulated Botvac D7's serial console on a pty, the simulator's floor as its physics: what
// the neato_serial layer talks to when there is no robot (docs/neato-serial.md).
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "agents/factory_map.hpp"
#include "daemon/cli/commands.hpp"
#include "neato_serial/skey.hpp"
#include "simulator_backend/botvac/botvac_server.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean sim serial --map FILE [--robot N] [--link PATH] [--time-scale X]\n"
    "                            [--drop X,Y[,MM]]...\n"
    "  serves robot N's console (default 1, from its base on the map) on a new pty; --link\n"
    "  makes PATH a symlink to it (as /dev/serial/by-id/... names a real one); --time-scale 10\n"
    "  runs the robot's physics ten times faster than real time. SIGUSR1 pulls the USB cable\n"
    "  (the pty and the link go; the robot runs on with its last move); the next puts it back.\n"
    "  --drop makes cell X,Y a drop in the floor MM deep (default 80) that the map does not\n"
    "  show: the laser and the bumpers miss it, the drop sensors see it, a wheel falls in";

int failed(const std::string& message) {
  std::cerr << "roboclean: " << message << "\n";
  return kExitFailure;
}

// A symlink at @p link to @p target; an existing symlink is replaced, anything else is kept.
Result<void> make_link(const std::string& link, const std::string& target) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(link, ec)) && !fs::is_symlink(fs::symlink_status(link, ec))) {
    return fail(Errc::Invalid, link + ": exists and is not a symlink; not replaced");
  }
  fs::remove(link, ec);
  fs::create_symlink(target, link, ec);
  if (ec) return fail(Errc::Io, link + ": " + ec.message());
  return {};
}

struct Drop {
  Cell cell;
  double depth_mm = 80.0;
};

// "X,Y" or "X,Y,MM": a cell on @p grid, not a base, and a depth of 1 to 1000 mm.
std::optional<Drop> parse_drop(const std::string& text, const Grid& grid, std::string& why) {
  Drop d;
  int consumed = 0;
  long long x = 0, y = 0, mm = 80;
  const int n = std::sscanf(text.c_str(), "%lld,%lld%n,%lld%n", &x, &y, &consumed, &mm, &consumed);
  if (n < 2 || size_t(consumed) != text.size()) {
    why = "'" + text + "' is not X,Y or X,Y,MM";
    return std::nullopt;
  }
  d.cell = Cell{int32_t(std::clamp<long long>(x, -1, grid.width())),
                int32_t(std::clamp<long long>(y, -1, grid.height()))};
  if (!grid.contains(d.cell)) {
    why = fmt::format("cell {},{} is off the {} x {} map", x, y, grid.width(), grid.height());
    return std::nullopt;
  }
  if (std::ranges::find(grid.bases(), d.cell) != grid.bases().end()) {
    why = fmt::format("cell {},{} is a charge base", x, y);
    return std::nullopt;
  }
  if (mm < 1 || mm > 1000) {
    why = fmt::format("a depth of {} mm: 1 to 1000", mm);
    return std::nullopt;
  }
  d.depth_mm = double(mm);
  return d;
}

}  // namespace

int sim_serial(Args& args) {
  auto map_path = args.value("--map");
  auto robot_text = args.value("--robot");
  auto link = args.value("--link");
  auto scale_text = args.value("--time-scale");
  std::vector<std::string> drop_texts;
  while (auto d = args.value("--drop"))
    drop_texts.push_back(*d);
  args.finish();
  if (!map_path) args.error("missing --map FILE");
  auto robot = robot_text ? to_integer(args, "--robot", *robot_text) : std::optional<long long>(1);
  if (robot && *robot < 1) args.error("--robot: 1 or more");
  double scale = 1.0;
  if (scale_text) {
    char* end = nullptr;
    scale = std::strtod(std::string(*scale_text).c_str(), &end);
    if (end == nullptr || *end != '\0' || !(scale > 0 && scale <= 1000)) {
      args.error("--time-scale: a number above 0, at most 1000");
    }
  }
  if (!args.ok() || !robot) return usage_error(args, kUsage);
  auto map = load_map(std::string(*map_path));
  if (!map) return failed(map.error().message);
  std::vector<Drop> drops;
  for (const std::string& text : drop_texts) {
    std::string why;
    auto d = parse_drop(text, map->grid, why);
    if (!d) return failed("--drop: " + why);
    drops.push_back(*d);
  }

  sigset_t signals = block_stop_signals();
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  sim::BotvacServerOptions options;
  options.robot = RobotId(*robot);
  options.time_scale = scale;
  options.identity.serial_mac = sim::BotvacServer::serial_mac_of(options.robot);
  options.identity.skey = neato_serial::set_event_key(options.identity.serial_mac).value_or("");
  auto server = sim::BotvacServer::open_pty(*map, options);
  if (!server) return failed(server.error().message);
  (*server)->with_robot([&](sim::BotvacBody& body, sim::BotvacConsole&) {
    for (const Drop& d : drops)
      body.set_drop(d.cell, d.depth_mm);
  });
  if (link) {
    if (auto ok = make_link(std::string(*link), (*server)->path()); !ok) {
      return failed(ok.error().message);
    }
  }
  std::cout << fmt::format("roboclean sim: Botvac console of robot {} on {}{}\n", *robot,
                           (*server)->path(), link ? fmt::format(" (link {})", *link) : "")
            << "  any terminal program speaks to it (picocom "
            << (link ? std::string(*link) : (*server)->path())
            << "): GetVersion, TestMode On, SetLDSRotation On, GetLDSScan\n";
  for (const Drop& d : drops)
    std::cout << fmt::format("  a drop of {:.0f} mm at cell {},{} (not on the map)\n", d.depth_mm,
                             d.cell.x, d.cell.y);
  std::cout << std::flush;
  int sig = 0;
  for (bool plugged = true; sigwait(&signals, &sig) == 0 && sig == SIGUSR1;) {
    plugged = !plugged;
    if (!plugged) {
      if (link) ::unlink(std::string(*link).c_str());
      (*server)->unplug();
      std::cout << "roboclean sim: unplugged\n" << std::flush;
      continue;
    }
    if (auto ok = (*server)->replug(); !ok) return failed(ok.error().message);
    if (link) (void)make_link(std::string(*link), (*server)->path());
    std::cout << fmt::format("roboclean sim: plugged in again on {}\n", (*server)->path())
              << std::flush;
  }
  if (link) ::unlink(std::string(*link).c_str());
  std::cout << "roboclean sim: stopping\n" << std::flush;
  return kExitOk;
}

}  // namespace roboclean::cli
