// Where the control API listens and what it serves ([api] in the config).
#pragma once

#include <string>
#include <vector>

#include "base/endpoint.hpp"

namespace roboclean::api {

struct ApiSettings {
  std::vector<Endpoint> listen{Endpoint::tcp("127.0.0.1", 8377)};  // port 0 = any free port
  std::string socket;                                              // Unix socket path; empty = none
  std::string token_file;                                          // default <state_dir>/api-token
  std::string static_dir;  // the web dashboard's files, served at /; empty = no dashboard
};

}  // namespace roboclean::api
