// The CLI's connection to robocleand's control API: TCP (--api [http://]HOST:PORT, also
// --api unix:PATH) or Unix socket (--socket PATH),
// with the bearer token read from --token-file for changes.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "base/endpoint.hpp"
#include "base/result.hpp"
#include "daemon/cli/args.hpp"

namespace roboclean::cli {

struct ApiResponse {
  int status = 0;
  nlohmann::json body;  // parsed JSON, or the text when the reply is not JSON
  std::string text;     // the body as sent
  std::string next;     // the path of the next page (Link: <...>; rel="next"), if any
};

class ApiClient {
 public:
  // Takes --api, --socket and --token-file out of `args`.
  static ApiClient from_args(Args& args);

  Result<ApiResponse> get(const std::string& path);
  Result<ApiResponse> post(const std::string& path, const nlohmann::json& body);
  Result<ApiResponse> patch(const std::string& path, const nlohmann::json& body);
  Result<ApiResponse> put(const std::string& path, const nlohmann::json& body);
  Result<ApiResponse> del(const std::string& path);
  std::string where() const { return endpoint_.url(); }

 private:
  Result<ApiResponse> send(const std::string& method, const std::string& path,
                           const std::string& body, bool change);

  Endpoint endpoint_ = Endpoint::tcp("127.0.0.1", 8377);
  std::string token_file_ = "/var/lib/roboclean/api-token";
};

// "roboclean: <what the API said>" for a 4xx/5xx, with the status.
// Prints a reply: the JSON with --json, else what @p table makes of it; an error on stderr.
// @returns the exit code.
int show(Result<ApiResponse> r, bool as_json,
         const std::function<void(const nlohmann::json&)>& table);
std::string describe_failure(const ApiResponse& r);

}  // namespace roboclean::cli
