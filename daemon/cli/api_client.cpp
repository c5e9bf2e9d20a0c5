#include "daemon/cli/api_client.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>

#include "daemon/api/token.hpp"

namespace roboclean::cli {

ApiClient ApiClient::from_args(Args& args) {
  ApiClient c;
  if (const char* env = std::getenv("ROBOCLEAN_TOKEN_FILE")) c.token_file_ = env;
  auto api = args.value("--api");
  auto socket = args.value("--socket");
  if (auto t = args.value("--token-file")) c.token_file_ = *t;
  if (api && socket) args.error("give --api or --socket, not both");
  if (api) {
    c.url_ = *api;
  } else if (socket) {
    c.socket_ = *socket;
  } else if (::access("/run/roboclean/api.sock", W_OK) == 0) {
    c.socket_ = "/run/roboclean/api.sock";
  }
  return c;
}

Result<ApiResponse> ApiClient::send(const std::string& method, const std::string& path,
                                    const std::string& body, bool change) {
  std::unique_ptr<httplib::Client> client;
  if (!socket_.empty()) {
    client = std::make_unique<httplib::Client>(socket_, 80);
    client->set_address_family(AF_UNIX);
  } else {
    client = std::make_unique<httplib::Client>(url_);
  }
  client->set_connection_timeout(5, 0);
  client->set_read_timeout(15, 0);
  httplib::Headers headers;
  if (change) {
    auto token = api::read_api_token(token_file_);
    if (!token) {
      return fail(Errc::Io, fmt::format("{} (changes need the API token; see --token-file)",
                                        token.error().message));
    }
    headers.emplace("Authorization", "Bearer " + *token);
  }
  httplib::Result r = method == "GET"    ? client->Get(path, headers)
                      : method == "POST" ? client->Post(path, headers, body, "application/json")
                                         : client->Delete(path, headers);
  if (!r) {
    return fail(Errc::Transport, fmt::format("cannot reach robocleand at {}: {}", where(),
                                             httplib::to_string(r.error())));
  }
  ApiResponse out;
  out.status = r->status;
  out.body = nlohmann::json::parse(r->body, nullptr, false);
  if (out.body.is_discarded()) out.body = r->body;
  return out;
}

Result<ApiResponse> ApiClient::get(const std::string& path) {
  return send("GET", path, "", false);
}
Result<ApiResponse> ApiClient::post(const std::string& path, const nlohmann::json& body) {
  return send("POST", path, body.dump(), true);
}
Result<ApiResponse> ApiClient::del(const std::string& path) {
  return send("DELETE", path, "", true);
}

std::string describe_failure(const ApiResponse& r) {
  std::string message = r.body.is_object() && r.body.contains("error")
                            ? r.body["error"].get<std::string>()
                            : r.body.dump();
  return fmt::format("roboclean: {} (HTTP {})", message, r.status);
}

}  // namespace roboclean::cli
