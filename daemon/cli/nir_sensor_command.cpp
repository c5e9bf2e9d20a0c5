// The sensor side of `roboclean nir`: the NIRONE emulator (scan: nir_scan_command.cpp).
// roboclean nir emulate [--pty | --listen PATH] [--material NAME] [--library DIR] [--noise X]
//                       [--seed N]
#include <fmt/format.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string_view>

#include "base/clock.hpp"
#include "daemon/cli/commands.hpp"
#include "nir_sensor/link/emulator_server.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "serial_link/fd_transport.hpp"

namespace roboclean::cli {
namespace {

using namespace roboclean::nir;

constexpr const char* kUsage =
    "usage: roboclean nir emulate [--pty | --listen PATH] [--material NAME] [--library DIR]\n"
    "           [--noise X] [--seed N]";

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) {
  g_stop = 1;
}

int report(const Error& e) {
  std::cerr << "roboclean nir: " << e.message << "\n";
  return kExitFailure;
}

// Serves until SIGINT/SIGTERM or "quit" on stdin; "material NAME" on stdin changes the powder.
int emulate(Args& args) {
  bool pty = args.flag("--pty");
  auto listen = args.value("--listen");
  auto material = args.value("--material");
  auto library_dir = args.value("--library");
  auto noise_word = args.value("--noise");
  auto seed_word = args.value("--seed");
  if (pty && listen) args.error("--pty and --listen exclude each other");
  EmulatorConfig config;
  if (noise_word) {
    char* end = nullptr;
    config.noise = std::strtod(noise_word->c_str(), &end);
    if (*end != '\0' || config.noise < 0) args.error("--noise: '" + *noise_word + "' is not >= 0");
  }
  if (seed_word) {
    if (auto s = to_integer(args, "--seed", *seed_word)) config.seed = static_cast<uint64_t>(*s);
  }
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);

  MaterialLibrary library = MaterialLibrary::builtin();
  if (library_dir) {
    auto loaded = MaterialLibrary::load_directory(*library_dir);
    if (!loaded) return report(loaded.error());
    loaded->add_missing(library);  // floor dust and the white reference tile
    library = std::move(*loaded);
  }
  auto names = library.names();
  config.material = material.value_or(library.contains("dust") ? "dust" : names.front());
  if (!library.contains(config.material)) {
    return report({Errc::NotFound, fmt::format("--material: '{}' is not in the library ({})",
                                               config.material, fmt::join(names, ", "))});
  }
  NironeEmulator emulator(std::move(library), config);
  auto server =
      listen ? EmulatorServer::listen(emulator, *listen) : EmulatorServer::open_pty(emulator);
  if (!server) return report(server.error());
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  (*server)->start();
  std::cout << fmt::format("nir emulate: NIRONE S2.0 emulator on {} (material {}, noise {})\n",
                           (*server)->path(), config.material, config.noise)
            << std::flush;
  bool stdin_open = true;
  std::string pending;
  while (!g_stop) {
    pollfd p{0, POLLIN, 0};
    if (!stdin_open || ::poll(&p, 1, 200) <= 0) {
      if (!stdin_open) ::poll(nullptr, 0, 200);
      continue;
    }
    char buf[256];
    ssize_t n = ::read(0, buf, sizeof buf);
    if (n <= 0) {
      stdin_open = false;  // detached: run until a signal
      continue;
    }
    pending.append(buf, static_cast<size_t>(n));
    for (size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
      std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      if (line == "quit") g_stop = 1;
      if (line.starts_with("material ")) {
        std::string name = line.substr(9);
        std::cout << (emulator.set_material(name) ? "material " + name + "\n"
                                                  : "unknown material " + name + "\n")
                  << std::flush;
      }
    }
  }
  (*server)->stop();
  return kExitOk;
}

}  // namespace

int nir_emulate(Args& args) {
  return emulate(args);
}

}  // namespace roboclean::cli
