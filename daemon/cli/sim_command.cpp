// roboclean sim serve --map FILE [--zones ZONES] --port N [--tls-cert C --tls-key K]
//                     [--credentials-out FILE] [--seed N] [--admin] [--speed X]
// A Neato-compatible cloud (Beehive + Nucleo over HTTPS) in front of the simulator.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <iostream>

#include "agents/factory_map.hpp"
#include "base/files.hpp"
#include "base/real_executor.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/config/zones_file.hpp"
#include "simulator_backend/neato_server/neato_server.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean sim serve --map FILE [--zones ZONES.toml] --port N\n"
    "                           [--tls-cert CERT.pem --tls-key KEY.pem] [--credentials-out FILE]\n"
    "                           [--seed N] [--admin] [--step-ms MS]\n"
    "  without --tls-cert a throwaway CA is made; its certificate goes into the credentials";

bool write_private(const std::string& path, const std::string& text) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  ::fchmod(fd, 0600);
  const bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
  return ::close(fd) == 0 && ok;
}

int serve(Args& args) {
  auto map_path = args.value("--map");
  auto zones_path = args.value("--zones");
  auto port_text = args.value("--port");
  auto cert_path = args.value("--tls-cert");
  auto key_path = args.value("--tls-key");
  auto creds_path = args.value("--credentials-out");
  auto seed_text = args.value("--seed");
  auto step_text = args.value("--step-ms");
  const bool admin = args.flag("--admin");
  args.finish();
  if (!map_path) args.error("missing --map FILE");
  if (!port_text) args.error("missing --port N");
  if (cert_path.has_value() != key_path.has_value())
    args.error("--tls-cert and --tls-key go together");
  auto port = port_text ? to_integer(args, "--port", *port_text) : std::nullopt;
  auto seed = seed_text ? to_integer(args, "--seed", *seed_text) : std::optional<long long>(0);
  auto step = step_text ? to_integer(args, "--step-ms", *step_text) : std::nullopt;
  if (port && (*port < 0 || *port > 65535)) args.error("--port: out of range");
  if (!args.ok()) return usage_error(args, kUsage);

  auto text = read_text_file(*map_path);
  auto map = text ? parse_factory_map(*text, *map_path)
                  : Result<FactoryMap>(std::unexpected(text.error()));
  if (!map) {
    std::cerr << "roboclean: " << map.error().message << "\n";
    return kExitFailure;
  }
  std::vector<Zone> zones;
  if (zones_path) {
    auto z = config::load_zones_file(*zones_path, &map->grid);
    if (!z) {
      std::cerr << "roboclean: " << z.error().message << "\n";
      return kExitFailure;
    }
    zones = std::move(*z);
  }
  sim::TlsMaterial tls;
  if (cert_path) {
    auto c = read_text_file(*cert_path);
    auto k = read_text_file(*key_path);
    if (!c || !k) {
      std::cerr << "roboclean: " << (!c ? c.error().message : k.error().message) << "\n";
      return kExitFailure;
    }
    tls.cert_pem = *c;
    tls.key_pem = *k;
  } else {
    auto made = sim::make_tls_material({"127.0.0.1", "localhost"});
    if (!made) {
      std::cerr << "roboclean: " << made.error().message << "\n";
      return kExitFailure;
    }
    tls = *made;
  }

  // Signals are taken synchronously below; block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const Duration step_period{step ? *step : std::max<int64_t>(map->step_ms, 1000)};
  RealExecutor executor;
  executor.start_thread();
  const size_t robots = map->grid.bases().size();
  sim::SimulatorBackend backend(
      executor, std::make_unique<sim::SimWorld>(*map, sim::SimulatorConfig{}), step_period);
  executor.post([&] { backend.start(); });
  sim::NeatoServerOptions options;
  options.https.port = int(*port);
  options.https.threads = std::max<size_t>(64, robots + 16);
  options.seed = uint64_t(*seed);
  options.admin = admin;
  auto server = sim::NeatoServer::create(executor, backend, zones, tls, options);
  if (!server) {
    std::cerr << "roboclean: " << server.error().message << "\n";
    return kExitFailure;
  }
  auto bound = (*server)->start();
  if (!bound) {
    std::cerr << "roboclean: " << bound.error().message << "\n";
    return kExitFailure;
  }
  nlohmann::json creds = (*server)->credentials();
  if (!cert_path) creds["ca_pem"] = tls.ca_pem;
  std::cout << fmt::format("roboclean sim: {} robots, {} zones, Beehive and Nucleo at {}\n", robots,
                           zones.size(), (*server)->base_url());
  for (const auto& r : (*server)->robots())
    std::cout << fmt::format("  robot {} serial {}\n", r.id, r.serial);
  if (creds_path) {
    if (!write_private(*creds_path, creds.dump(1) + "\n")) {
      std::cerr << "roboclean: " << *creds_path << ": cannot write\n";
      return kExitFailure;
    }
    std::cout << "  credentials (secret keys, login, CA) in " << *creds_path << "\n";
  } else {
    // Throwaway simulator secrets, printed because there is nowhere else to put them.
    std::cout << creds.dump(1) << "\n";
  }
  std::cout << std::flush;
  int sig = 0;
  sigwait(&signals, &sig);
  std::cout << "roboclean sim: stopping\n" << std::flush;
  // Idle keep-alive connections would hold an orderly shutdown for minutes; nothing to save.
  ::_exit(kExitOk);
}

}  // namespace

int sim_command(Args& args) {
  auto sub = args.next_positional();
  if (sub && *sub == "serve") return serve(args);
  args.error(sub ? "unknown sim command '" + *sub + "'" : "missing sim command");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
