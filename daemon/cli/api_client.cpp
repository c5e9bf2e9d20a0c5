#include "daemon/cli/api_client.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "daemon/api/token.hpp"
#include "daemon/cli/commands.hpp"

namespace roboclean::cli {
namespace {

// --api as the daemon prints it ("http://127.0.0.1:8377") or as the config writes it.
Result<Endpoint> parse_api_option(std::string_view text) {
  if (text.starts_with("http://")) {
    text.remove_prefix(7);
  } else if (text.find("://") != std::string_view::npos) {
    return fail(Errc::Invalid, "only http:// URLs (or unix:PATH) reach robocleand");
  }
  if (text.ends_with('/')) text.remove_suffix(1);
  auto e = parse_endpoint(text);
  if (e && e->is_tcp() && e->port == 0) return fail(Errc::Invalid, "port 0 is for listening only");
  return e;
}

}  // namespace

ApiClient ApiClient::from_args(Args& args) {
  ApiClient c;
  if (const char* env = std::getenv("ROBOCLEAN_TOKEN_FILE")) c.token_file_ = env;
  auto api = args.value("--api");
  auto socket = args.value("--socket");
  if (auto t = args.value("--token-file")) c.token_file_ = *t;
  if (api && socket) args.error("give --api or --socket, not both");
  auto take = [&](const char* option, Result<Endpoint> e) {
    if (e)
      c.endpoint_ = std::move(*e);
    else
      args.error(fmt::format("{}: {}", option, e.error().message));
  };
  if (api) {
    take("--api", parse_api_option(*api));
  } else if (socket) {
    take("--socket", parse_socket_path(*socket));
  } else if (::access("/run/roboclean/api.sock", W_OK) == 0) {
    c.endpoint_ = Endpoint::unix_socket("/run/roboclean/api.sock");
  }
  return c;
}

Result<ApiResponse> ApiClient::send(const std::string& method, const std::string& path,
                                    const std::string& body, bool change) {
  std::unique_ptr<httplib::Client> client;
  if (endpoint_.is_tcp()) {
    client = std::make_unique<httplib::Client>(endpoint_.host, endpoint_.port);
  } else {
    client = std::make_unique<httplib::Client>(endpoint_.path, 80);
    client->set_address_family(AF_UNIX);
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
  httplib::Result r = method == "GET"     ? client->Get(path, headers)
                      : method == "POST"  ? client->Post(path, headers, body, "application/json")
                      : method == "PATCH" ? client->Patch(path, headers, body, "application/json")
                      : method == "PUT"   ? client->Put(path, headers, body, "application/json")
                                          : client->Delete(path, headers);
  if (!r) {
    return fail(Errc::Transport, fmt::format("cannot reach robocleand at {}: {}", where(),
                                             httplib::to_string(r.error())));
  }
  ApiResponse out;
  out.status = r->status;
  out.body = nlohmann::json::parse(r->body, nullptr, false);
  if (out.body.is_discarded()) out.body = r->body;
  out.text = std::move(r->body);
  // RFC 8288: Link: <PATH>; rel="next"
  const std::string link = r->get_header_value("Link");
  if (auto open = link.find('<'), close = link.find('>');
      open == 0 && close != std::string::npos &&
      link.find("rel=\"next\"", close) != std::string::npos)
    out.next = link.substr(1, close - 1);
  return out;
}

Result<ApiResponse> ApiClient::get(const std::string& path) {
  return send("GET", path, "", false);
}
Result<ApiResponse> ApiClient::post(const std::string& path, const nlohmann::json& body) {
  return send("POST", path, body.dump(), true);
}
Result<ApiResponse> ApiClient::patch(const std::string& path, const nlohmann::json& body) {
  return send("PATCH", path, body.dump(), true);
}
Result<ApiResponse> ApiClient::put(const std::string& path, const nlohmann::json& body) {
  return send("PUT", path, body.dump(), true);
}
Result<ApiResponse> ApiClient::del(const std::string& path) {
  return send("DELETE", path, "", true);
}

// Runs one request; prints the JSON (--json) or hands it to `table`. Returns the exit code.
int show(Result<ApiResponse> r, bool as_json,
         const std::function<void(const nlohmann::json&)>& table) {
  if (!r) {
    std::cerr << "roboclean: " << r.error().message << "\n";
    return kExitFailure;
  }
  if (r->status >= 400) {
    std::cerr << describe_failure(*r) << "\n";
    return kExitFailure;
  }
  if (as_json) {
    std::cout << r->body.dump(2) << "\n";
  } else {
    table(r->body);
  }
  return kExitOk;
}

std::string describe_failure(const ApiResponse& r) {
  std::string message = r.body.is_object() && r.body.contains("error")
                            ? r.body["error"].get<std::string>()
                            : r.body.dump();
  return fmt::format("roboclean: {} (HTTP {})", message, r.status);
}

}  // namespace roboclean::cli
