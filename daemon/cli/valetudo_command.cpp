// roboclean valetudo calibrate ROBOT [--config FILE] [--check]
//   the robot's charger and position in its own frame, to pair with grid cells; --check fits
//   the configured pairs and prints each one's residual in cells.
// roboclean sim valetudo --map FILE [--port N] [--step-ms MS]
//   Valetudo-compatible robots (one HTTP port each) on the simulator, for trying the backend.
#include <curl/curl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "base/files.hpp"
#include "base/real_executor.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/config/secrets.hpp"
#include "daemon/config/step_period.hpp"
#include "neato_client/curl_transport.hpp"
#include "simulator_backend/valetudo_server/valetudo_server.hpp"
#include "valetudo_client/valetudo_client.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kCalibrateUsage =
    "usage: roboclean valetudo calibrate ROBOT [--config FILE] [--check]\n"
    "  ROBOT: 1 for the first [[backend.valetudo.robots]] entry, and so on";
constexpr const char* kSimUsage =
    "usage: roboclean sim valetudo --map FILE [--port N] [--step-ms MS]";
constexpr double kWarnCells = 1.0;

int failed(const std::string& message) {
  std::cerr << "roboclean: " << message << "\n";
  return kExitFailure;
}

// The robot's entry as written, read without validating the rest of the config (the calibration
// may be exactly what is missing, and the service's paths do not matter here).
Result<valetudo::ValetudoRobotConfig> robot_entry(const config::LoadOptions& options, int64_t n) {
  std::vector<std::string> files;
  auto root = config::read_merged(options, files);
  if (!root) return std::unexpected(root.error());
  const toml::array* robots = root->at_path("backend.valetudo.robots").as_array();
  if (robots == nullptr || n < 1 || size_t(n) > robots->size())
    return fail(Errc::NotFound,
                fmt::format("{}: no backend.valetudo.robots entry {}", options.path, n));
  const toml::table* t = (*robots)[size_t(n - 1)].as_table();
  if (t == nullptr) return fail(Errc::Invalid, "backend.valetudo.robots: entries must be tables");
  valetudo::ValetudoRobotConfig r;
  r.url = (*t)["url"].value_or(std::string());
  r.username = (*t)["username"].value_or(std::string());
  config::SecretRef ref{(*t)["password_credential"].value_or(std::string()),
                        (*t)["password_file"].value_or(std::string())};
  if (!ref.credential.empty() || !ref.file.empty()) {
    auto secret = config::read_secret(ref, options.env.credentials_directory);
    if (!secret) return std::unexpected(secret.error());
    r.password = secret->reveal();
  }
  if (r.url.empty()) return fail(Errc::Invalid, fmt::format("robot {}: no url", n));
  r.map_id = (*t)["map_id"].value_or(std::string());
  if (const toml::array* points = (*t)["calibration"].as_array()) {
    for (const toml::node& p : *points) {
      const toml::array* a = p.as_array();
      if (a == nullptr || a->size() != 4)
        return fail(Errc::Invalid, "calibration: each point is [grid x, grid y, robot x, robot y]");
      auto num = [&](size_t k) { return (*a)[k].value<double>().value_or(0); };
      r.calibration.push_back({{int32_t(num(0)), int32_t(num(1))}, {num(2), num(3)}});
    }
  }
  return r;
}

void print_point(const char* what, const std::optional<valetudo::RobotPoint>& p) {
  if (p)
    std::cout << fmt::format("  {:<8} at ({:.0f}, {:.0f}) cm\n", what, p->x, p->y);
  else
    std::cout << fmt::format("  {:<8} not on the robot's map\n", what);
}

// Fits the configured pairs; false when one is more than kWarnCells off.
bool check(const valetudo::ValetudoRobotConfig& r, const valetudo::MapPose& pose) {
  auto fit = valetudo::Calibration::fit(r.calibration);
  if (!fit) {
    std::cout << "  calibration: " << fit.error().message << "\n";
    return false;
  }
  std::cout << fmt::format("  calibration: {} points, one grid cell is {:.1f} cm\n",
                           r.calibration.size(), fit->cell_size_cm());
  const std::vector<double> residuals = fit->residuals_in_cells();
  bool good = true;
  for (size_t i = 0; i < residuals.size(); ++i) {
    const auto& p = r.calibration[i];
    const bool off = residuals[i] > kWarnCells;
    good = good && !off;
    std::cout << fmt::format("    [{}, {}, {:.0f}, {:.0f}]  residual {:.2f} cells{}\n", p.cell.x,
                             p.cell.y, p.robot.x, p.robot.y, residuals[i],
                             off ? "  <- more than one cell off: measure this pair again" : "");
  }
  if (!good) {
    const size_t worst =
        size_t(std::max_element(residuals.begin(), residuals.end()) - residuals.begin());
    std::cout << fmt::format("  the pair furthest off is [{}, {}, ...]: check it first\n",
                             r.calibration[worst].cell.x, r.calibration[worst].cell.y);
  }
  if (r.calibration.size() == 3)
    std::cout << "  (three points always fit exactly: a fourth shows whether they are right)\n";
  if (pose.robot) {
    const Cell at = fit->to_cell(*pose.robot);
    std::cout << fmt::format("  by this fit the robot stands on grid cell ({}, {})\n", at.x, at.y);
  }
  if (!r.map_id.empty() && !pose.map_id.empty() && r.map_id != pose.map_id) {
    std::cout << fmt::format(
        "  warning: calibrated on map {}, the robot now has map {}: "
        "measure again and set map_id\n",
        r.map_id, pose.map_id);
    good = false;
  }
  return good;
}

int calibrate(Args& args) {
  auto robot_text = args.next_positional();
  auto config_path = args.value("--config");
  const bool with_check = args.flag("--check");
  args.finish();
  if (!robot_text) args.error("missing ROBOT");
  auto n = robot_text ? to_integer(args, "ROBOT", *robot_text) : std::nullopt;
  if (!args.ok() || !n) return usage_error(args, kCalibrateUsage);
  config::LoadOptions options;
  if (config_path) options.path = *config_path;
  options.env = config::Environment::from_process();
  auto entry = robot_entry(options, *n);
  if (!entry) return failed(entry.error().message);

  curl_global_init(CURL_GLOBAL_DEFAULT);
  neato::CurlOptions co;
  co.allow_http = true;
  co.timeouts = valetudo::ValetudoBackendConfig{}.timeouts;
  co.max_body_bytes = valetudo::ValetudoBackendConfig{}.max_body_bytes;
  neato::CurlTransport transport(co);
  valetudo::ValetudoClient client(RobotId(*n), *entry, transport, co.timeouts, [](Duration) {});
  auto id = client.identity();
  if (!id) return failed(id.error().message);
  auto pose = client.map_pose();
  if (!pose) return failed(pose.error().message);
  std::cout << fmt::format("{}: {} {}, map id {}\n", client.name(), id->manufacturer, id->model,
                           pose->map_id.empty() ? "(none given)" : pose->map_id);
  print_point("charger", pose->charger);
  print_point("robot", pose->robot);
  if (!with_check) {
    std::cout << "Pair robot-frame points with grid cells: drive or carry the robot onto a cell "
                 "you can find on factory.map\n(a corner, a pillar, its base), run this again, "
                 "and write [grid x, grid y, robot x, robot y]\ninto calibration = [...]. Three "
                 "pairs not on one line are enough; a fourth lets --check find a wrong one.\n";
    return kExitOk;
  }
  return check(*entry, *pose) ? kExitOk : kExitFailure;
}

}  // namespace

int valetudo_command(Args& args) {
  auto sub = args.next_positional();
  if (sub && *sub == "calibrate") return calibrate(args);
  args.error(sub ? "unknown valetudo command '" + *sub + "'" : "missing valetudo command");
  return usage_error(args, kCalibrateUsage);
}

int sim_valetudo(Args& args) {
  auto map_path = args.value("--map");
  auto port_text = args.value("--port");
  auto step_text = args.value("--step-ms");
  args.finish();
  if (!map_path) args.error("missing --map FILE");
  auto port = port_text ? to_integer(args, "--port", *port_text) : std::optional<long long>(0);
  if (port && (*port < 0 || *port > 65000)) args.error("--port: 0 to 65000");
  auto step = step_text ? to_integer(args, "--step-ms", *step_text) : std::nullopt;
  if (!args.ok()) return usage_error(args, kSimUsage);
  auto map = load_map(*map_path);
  if (!map) return failed(map.error().message);

  sigset_t signals = block_stop_signals();
  RealExecutor executor;
  executor.start_thread();
  const std::optional<Duration> step_ms =
      step ? std::optional<Duration>(Duration{*step}) : std::nullopt;
  sim::SimulatorBackend backend(executor,
                                std::make_unique<sim::SimWorld>(*map, sim::SimulatorConfig{}),
                                config::step_period(*map, step_ms, Duration{200}));
  executor.post([&] { backend.start(); });
  sim::ValetudoServerOptions options;
  options.first_port = int(*port);
  sim::ValetudoServer server(executor, backend, options);
  if (auto ok = server.start(); !ok) return failed(ok.error().message);
  std::cout << fmt::format("roboclean sim: {} Valetudo robots on {}\n", map->grid.bases().size(),
                           *map_path);
  std::cout << "[backend]\nkind = \"valetudo\"\n";
  for (RobotId id = 1; size_t(id) <= map->grid.bases().size(); ++id) {
    // The simulator knows each frame exactly; a real robot is measured (valetudo calibrate).
    const sim::ValetudoFrame f = server.frame(id);
    std::string points;
    for (Cell c : {Cell{0, 0}, Cell{map->grid.width() - 1, 0}, Cell{0, map->grid.height() - 1}}) {
      auto [x, y] = f.to_robot(c.x + 0.5, c.y + 0.5);
      points +=
          fmt::format("{}[{}, {}, {:.0f}, {:.0f}]", points.empty() ? "" : ", ", c.x, c.y, x, y);
    }
    std::cout << fmt::format("\n[[backend.valetudo.robots]]\nurl = \"{}\"\ncalibration = [{}]\n",
                             server.url(id), points);
  }
  std::cout << std::flush;
  int sig = 0;
  sigwait(&signals, &sig);
  std::cout << "roboclean sim: stopping\n" << std::flush;
  ::_exit(kExitOk);
}

}  // namespace roboclean::cli
