// Record mode: wraps the real transport and writes the conversation as a cassette, with every
// secret replaced by a placeholder before anything reaches the disk.
#pragma once

#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "neato_client/http_transport.hpp"

namespace roboclean::neato {

class RecordingTransport final : public HttpTransport {
 public:
  // @p secrets: known secret values and their placeholders, e.g. {password, "${PASSWORD}"}.
  // Access tokens and robot secret keys seen in replies are added as they appear.
  RecordingTransport(HttpTransport& inner,
                     std::vector<std::pair<std::string, std::string>> secrets);

  Result<HttpResponse> perform(const HttpRequest& request) override;
  nlohmann::json cassette(const std::string& description) const;
  Result<void> write(const std::string& path, const std::string& description) const;

 private:
  void learn(const nlohmann::json& reply);
  std::string censor(std::string text) const;
  nlohmann::json censor_json(const nlohmann::json& value) const;

  HttpTransport& inner_;
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, std::string>> secrets_;
  nlohmann::json robots_ = nlohmann::json::object();
  nlohmann::json interactions_ = nlohmann::json::array();
};

// Problems that make a cassette unsafe to commit: secrets, e-mail addresses, credentials.
std::vector<std::string> scan_cassette_for_secrets(const nlohmann::json& cassette);

}  // namespace roboclean::neato
