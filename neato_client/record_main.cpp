// neato-record: captures a new cassette from a real Neato account (or `roboclean sim serve`).
// Credentials come from the environment, never from the command line:
//   ROBOCLEAN_NEATO_EMAIL + ROBOCLEAN_NEATO_PASSWORD, or ROBOCLEAN_NEATO_TOKEN.
// usage: neato-record --out FILE [--beehive URL] [--ca-file PEM] [--polls N] [--description T]
#include <curl/curl.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "neato_client/curl_transport.hpp"
#include "neato_client/neato_client.hpp"
#include "neato_client/recording_transport.hpp"

using namespace roboclean;
using namespace roboclean::neato;

namespace {
std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}
}  // namespace

int main(int argc, char** argv) {
  NeatoBackendConfig config;
  std::string out, description = "recorded with neato-record";
  int polls = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--out")
      out = v;
    else if (k == "--beehive")
      config.beehive_url = v;
    else if (k == "--ca-file")
      config.ca_file = v;
    else if (k == "--polls")
      polls = std::atoi(v.c_str());
    else if (k == "--description")
      description = v;
    else {
      std::cerr << "neato-record: unknown option " << k << "\n";
      return 2;
    }
  }
  if (out.empty()) {
    std::cerr << "usage: neato-record --out FILE [--beehive URL] [--ca-file PEM] [--polls N]\n";
    return 2;
  }
  config.email = env("ROBOCLEAN_NEATO_EMAIL");
  config.password = env("ROBOCLEAN_NEATO_PASSWORD");
  config.token = env("ROBOCLEAN_NEATO_TOKEN");
  config.auth = config.token.empty() ? AuthMode::Password : AuthMode::Token;
  config.retry.max_attempts = 1;  // record what happened, not what the retries hid
  curl_global_init(CURL_GLOBAL_DEFAULT);
  int rc = 0;
  {
    CurlTransport curl(curl_options(config));
    RecordingTransport recorder(curl, {{config.password, "${PASSWORD}"},
                                       {config.email, "${EMAIL}"},
                                       {config.token, "${ACCESS_TOKEN}"}});
    NeatoClient client(config, recorder, Environment::system());
    auto robots = client.discover();
    if (!robots) {
      std::cerr << "neato-record: " << robots.error().message << "\n";
      rc = 1;
    } else {
      for (const auto& r : *robots) {
        for (int p = 0; p < polls; ++p) {
          auto s = client.state(r.id);
          std::cout << r.name << ": " << (s ? to_string(s->status.state) : s.error().message)
                    << "\n";
        }
        auto maps = client.persistent_maps(r.id);
        if (maps && !maps->empty()) (void)client.get_map_boundaries(r.id, maps->front().id);
      }
    }
    if (auto w = recorder.write(out, description); !w) {
      std::cerr << "neato-record: " << w.error().message << "\n";
      rc = 1;
    } else {
      std::cout << "wrote " << out << "\n";
    }
  }
  curl_global_cleanup();
  return rc;
}
