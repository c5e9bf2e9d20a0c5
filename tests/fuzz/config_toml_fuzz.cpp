// robocleand's configuration (daemon/config): any document gets a config or located errors.
// Relative paths in it resolve against config/ of the source tree, so the examples' map and
// zones files are found.
#include <cstdlib>
#include <filesystem>

#include "daemon/config/config_load.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  static const std::string source = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/fuzz.toml";
  static const config::Environment env = [] {
    config::Environment e;
    auto dir = std::filesystem::temp_directory_path() / "roboclean-config-fuzz";
    std::filesystem::create_directories(dir);
    e.state_directory = (dir / "state").string();
    e.logs_directory = (dir / "logs").string();
    e.credentials_directory = (dir / "credentials").string();
    e.runtime_directory = (dir / "run").string();
    return e;
  }();
  auto doc = config::parse_toml(fuzz::as_text(data, size), source);
  if (!doc) {
    if (doc.error().message.find("fuzz.toml") == std::string::npos) std::abort();
    return 0;
  }
  config::ErrorList errors(source);
  auto c = config::parse_config(*doc, env, errors);
  if (errors.empty()) (void)config::describe(c);
  (void)errors.joined();
  return 0;
}
