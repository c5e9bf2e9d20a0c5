#include "daemon/service/robocleand.hpp"

#include <curl/curl.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>

#include "daemon/config/config_load.hpp"
#include "daemon/service/daemon.hpp"

namespace roboclean::service {
namespace {

constexpr const char* kUsage =
    "usage: robocleand [--config PATH] [--conf-dir DIR] [--check-config]\n"
    "  --config PATH   main configuration file (default /etc/roboclean/roboclean.toml)\n"
    "  --conf-dir DIR  drop-in directory (default: conf.d next to the main file)\n"
    "  --check-config  validate the configuration, print a summary and exit (0, or 78)\n";

struct Options {
  config::LoadOptions load;
  bool check_only = false;
};

std::optional<Options> parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if ((a == "--config" || a == "--conf-dir") && i + 1 < argc) {
      (a == "--config" ? o.load.path : o.load.dropin_dir.emplace()) = argv[++i];
    } else if (a == "--check-config") {
      o.check_only = true;
    } else {
      std::cerr << "robocleand: unexpected argument '" << a << "'\n" << kUsage;
      return std::nullopt;
    }
  }
  return o;
}

}  // namespace

int robocleand_main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--help") == 0) {
    std::cout << kUsage;
    return kExitOk;
  }
  auto options = parse_args(argc, argv);
  if (!options) return kExitUsage;
  options->load.env = config::Environment::from_process();
  auto config = config::load_config(options->load);
  if (!config) {
    std::cerr << config.error().message << "\n";
    std::cerr << "robocleand: configuration rejected\n";
    return kExitConfig;
  }
  if (options->check_only) {
    std::cout << config::describe(*config) << "configuration OK\n";
    return kExitOk;
  }
  // Before any thread exists, so that only the signalfd sees SIGTERM, SIGINT and SIGHUP.
  Daemon::block_signals();
  init_logging();
  curl_global_init(CURL_GLOBAL_DEFAULT);  // the Neato client's libcurl, before its threads
  int code = Daemon(std::move(*config), options->load).run();
  curl_global_cleanup();
  return code;
}

}  // namespace roboclean::service
