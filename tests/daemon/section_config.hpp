// A config of the bundled simulated factory with one more section, loaded as robocleand would.
#pragma once

#include <string>

#include "daemon/config/config_load.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::testing {

inline Result<config::DaemonConfig> load_with_section(const TempDir& dir,
                                                      const std::string& section,
                                                      const std::string& body) {
  const std::string src = ROBOCLEAN_SOURCE_DIR;
  std::string main =
      dir.write("roboclean.toml",
                "config_version = 1\n[backend.simulator]\n"
                "map = \"" +
                    src +
                    "/config/factory.map\"\n"
                    "[factory]\nzones_file = \"" +
                    src + "/config/factory.zones.toml\"\n[" + section + "]\n" + body);
  config::LoadOptions o;
  o.path = main;
  o.env.state_directory = dir / "state";
  o.env.credentials_directory = dir / "credentials";
  return config::load_config(o);
}

}  // namespace roboclean::testing
