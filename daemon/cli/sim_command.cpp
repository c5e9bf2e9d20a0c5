// roboclean sim serve --map FILE [--zones ZONES] --port N [--tls-cert C --tls-key K]
//                     [--credentials-out FILE] [--seed N] [--admin] [--speed X]
//                     [--faults RATE [--fault-seed N] [--fault-hang-ms MS]]
// A Neato-compatible cloud (Beehive + Nucleo over HTTPS) in front of the simulator.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "agents/factory_map.hpp"
#include "base/endpoint.hpp"
#include "base/files.hpp"
#include "base/real_executor.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/config/step_period.hpp"
#include "daemon/config/zones_file.hpp"
#include "simulator_backend/neato_server/neato_server.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean sim serve --map FILE [--zones ZONES.toml] --port N\n"
    "                           [--tls-cert CERT.pem --tls-key KEY.pem] [--credentials-out FILE]\n"
    "                           [--seed N] [--admin] [--step-ms MS] [--keep-alive S]\n"
    "                           [--faults RATE [--fault-seed N] [--fault-hang-ms MS]]\n"
    "  without --tls-cert a throwaway CA is made; its certificate goes into the credentials\n"
    "  --faults 0.1: about 10 % of requests get a 5xx, a 429, a hang, a dropped connection\n"
    "  (before or after the command ran) or malformed JSON, drawn from --fault-seed\n"
    "  --keep-alive 0: close a connection as soon as no request waits on it, as servers that\n"
    "  drop idle connections do (default 130 s, longer than libcurl keeps one idle)";

bool write_private(const std::string& path, const std::string& text) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  ::fchmod(fd, 0600);
  const bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
  return ::close(fd) == 0 && ok;
}

struct ServeOptions {
  std::string map_path;
  std::optional<std::string> zones_path;
  uint16_t port = 0;
  std::optional<std::string> cert_path, key_path;  // both or neither
  std::optional<std::string> credentials_path;
  uint64_t seed = 0;
  std::optional<Duration> step;  // --step-ms; default: the map's STEP_MS, at least a second
  bool admin = false;
  sim::RandomFaults faults;
  std::optional<int> keep_alive_seconds;
};

// Without --step-ms, sim serve paces at least a second per step (as it always has), whatever
// the map's STEP_MS says.
constexpr Duration kMinServeStep{1000};

// Takes the options out of @p args; nullopt when they are wrong (the errors are in @p args).
std::optional<ServeOptions> parse_serve_options(Args& args) {
  auto map_path = args.value("--map");
  auto zones_path = args.value("--zones");
  auto port_text = args.value("--port");
  auto cert_path = args.value("--tls-cert");
  auto key_path = args.value("--tls-key");
  auto creds_path = args.value("--credentials-out");
  auto seed_text = args.value("--seed");
  auto step_text = args.value("--step-ms");
  auto faults_text = args.value("--faults");
  auto fault_seed_text = args.value("--fault-seed");
  auto hang_text = args.value("--fault-hang-ms");
  auto keep_alive_text = args.value("--keep-alive");
  const bool admin = args.flag("--admin");
  args.finish();
  std::optional<double> rate;
  if (faults_text) {
    char* end = nullptr;
    const double v = std::strtod(faults_text->c_str(), &end);
    if (end == faults_text->c_str() || *end != '\0' || !(v >= 0 && v <= 1))
      args.error("--faults: \"" + *faults_text + "\" is not a share between 0 and 1");
    else
      rate = v;
  }
  auto fault_seed =
      fault_seed_text ? to_integer(args, "--fault-seed", *fault_seed_text) : std::nullopt;
  auto hang = hang_text ? to_integer(args, "--fault-hang-ms", *hang_text) : std::nullopt;
  if (hang && (*hang < 0 || *hang > 3'600'000)) args.error("--fault-hang-ms: 0 to 3600000");
  auto keep_alive =
      keep_alive_text ? to_integer(args, "--keep-alive", *keep_alive_text) : std::nullopt;
  if (keep_alive && (*keep_alive < 0 || *keep_alive > 3600)) args.error("--keep-alive: 0 to 3600");
  if (!map_path) args.error("missing --map FILE");
  if (!port_text) args.error("missing --port N");
  if (cert_path.has_value() != key_path.has_value())
    args.error("--tls-cert and --tls-key go together");
  auto port = port_text ? parse_port(*port_text) : Result<uint16_t>(0);
  if (!port) args.error("--port: " + port.error().message);
  auto seed = seed_text ? to_integer(args, "--seed", *seed_text) : std::optional<long long>(0);
  auto step = step_text ? to_integer(args, "--step-ms", *step_text) : std::nullopt;
  if (!args.ok()) return std::nullopt;
  ServeOptions o;
  o.map_path = *map_path;
  o.zones_path = zones_path;
  o.port = *port;
  o.cert_path = cert_path;
  o.key_path = key_path;
  o.credentials_path = creds_path;
  o.seed = uint64_t(*seed);
  if (step) o.step = Duration{*step};
  o.admin = admin;
  if (rate) o.faults.rate = *rate;
  if (fault_seed) o.faults.seed = uint64_t(*fault_seed);
  if (hang) o.faults.hang_ms = int32_t(*hang);
  if (keep_alive) o.keep_alive_seconds = int(*keep_alive);
  return o;
}

Result<std::vector<Zone>> load_zones(const std::optional<std::string>& path, const Grid& grid) {
  if (!path) return std::vector<Zone>{};
  return config::load_zones_file(*path, &grid);
}

// The given certificate and key, or a throwaway CA and server certificate for this machine.
Result<sim::TlsMaterial> load_tls(const ServeOptions& o) {
  if (!o.cert_path) return sim::make_tls_material({"127.0.0.1", "localhost"});
  auto c = read_text_file(*o.cert_path);
  auto k = read_text_file(*o.key_path);
  if (!c || !k) return std::unexpected(!c ? c.error() : k.error());
  sim::TlsMaterial tls;
  tls.cert_pem = *c;
  tls.key_pem = *k;
  return tls;
}

void print_banner(const sim::NeatoServer& server, size_t robots, size_t zones) {
  std::cout << fmt::format("roboclean sim: {} robots, {} zones, Beehive and Nucleo at {}\n", robots,
                           zones, server.base_url());
  for (const auto& r : server.robots())
    std::cout << fmt::format("  robot {} serial {}\n", r.id, r.serial);
}

// The robots' secret keys and the login (and a throwaway CA): into a 0600 file if asked.
Result<void> publish_credentials(const sim::NeatoServer& server, const ServeOptions& o,
                                 const sim::TlsMaterial& tls) {
  nlohmann::json creds = server.credentials();
  if (!o.cert_path) creds["ca_pem"] = tls.ca_pem;
  if (o.credentials_path) {
    if (!write_private(*o.credentials_path, creds.dump(1) + "\n")) {
      return fail(Errc::Io, *o.credentials_path + ": cannot write");
    }
    std::cout << "  credentials (secret keys, login, CA) in " << *o.credentials_path << "\n";
  } else {
    // Throwaway simulator secrets, printed because there is nowhere else to put them.
    std::cout << creds.dump(1) << "\n";
  }
  return {};
}

int failed(const Error& e) {
  std::cerr << "roboclean: " << e.message << "\n";
  return kExitFailure;
}

int serve(Args& args) {
  auto o = parse_serve_options(args);
  if (!o) return usage_error(args, kUsage);
  auto map = load_map(o->map_path);
  if (!map) return failed(map.error());
  auto zones = load_zones(o->zones_path, map->grid);
  if (!zones) return failed(zones.error());
  auto tls = load_tls(*o);
  if (!tls) return failed(tls.error());
  sigset_t signals = block_stop_signals();

  RealExecutor executor;
  executor.start_thread();
  const size_t robots = map->grid.bases().size();
  sim::SimulatorBackend backend(executor,
                                std::make_unique<sim::SimWorld>(*map, sim::SimulatorConfig{}),
                                config::step_period(*map, o->step, kMinServeStep));
  executor.post([&] { backend.start(); });
  sim::NeatoServerOptions options;
  options.https.port = o->port;
  options.https.threads = std::max<size_t>(64, robots + 16);
  if (o->keep_alive_seconds) options.https.keep_alive_seconds = *o->keep_alive_seconds;
  options.seed = o->seed;
  options.admin = o->admin;
  options.faults = o->faults;
  if (o->faults.rate > 0)
    std::cout << fmt::format("roboclean sim: faults on {:.0f} % of requests (seed {})\n",
                             o->faults.rate * 100, o->faults.seed);
  auto server = sim::NeatoServer::create(executor, backend, *zones, *tls, options);
  if (!server) return failed(server.error());
  if (auto bound = (*server)->start(); !bound) return failed(bound.error());
  print_banner(**server, robots, zones->size());
  if (auto ok = publish_credentials(**server, *o, *tls); !ok) return failed(ok.error());
  std::cout << std::flush;
  int sig = 0;
  sigwait(&signals, &sig);
  std::cout << "roboclean sim: stopping\n" << std::flush;
  // Idle keep-alive connections would hold an orderly shutdown for minutes; nothing to save.
  ::_exit(kExitOk);
}

}  // namespace

sigset_t block_stop_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

int sim_command(Args& args) {
  auto sub = args.next_positional();
  if (sub && *sub == "serve") return serve(args);
  if (sub && *sub == "valetudo") return sim_valetudo(args);
  if (sub && *sub == "serial") return sim_serial(args);
  args.error(sub ? "unknown sim command '" + *sub + "'" : "missing sim command");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
