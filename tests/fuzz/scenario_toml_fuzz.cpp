// Scenario files (daemon/scenario): any document gets a scenario or located errors. The input
// is written as a file beside a copy of the example maps and zones file, which it may name.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "daemon/scenario/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

std::filesystem::path work_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("roboclean-scenario-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    for (const char* f : {"factory.map", "paper-10x10.map", "factory.zones.toml"}) {
      std::ofstream(d / f, std::ios::binary)
          << roboclean::fuzz::source_file(std::string("config/") + f);
    }
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  const auto path = (work_dir() / "fuzz.toml").string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  auto s = scenario::load_scenario(path);
  if (!s && s.error().message.empty()) std::abort();
  return 0;
}
