#include "neato_client/curl_transport.hpp"

#include <curl/curl.h>

#include <algorithm>
#include <cctype>

namespace roboclean::neato {

std::string HttpResponse::header(std::string_view name) const {
  for (const auto& [k, v] : headers)
    if (k == name) return v;
  return {};
}

struct CurlTransport::Channel {
  std::mutex mutex;  // one transfer at a time per easy handle
  std::unique_ptr<CURL, decltype(&curl_easy_cleanup)> handle{curl_easy_init(), &curl_easy_cleanup};
};

CurlOptions curl_options(const NeatoBackendConfig& config) {
  return CurlOptions{config.timeouts, config.ca_file, config.pinned_public_key, config.user_agent,
                     false};
}

CurlTransport::CurlTransport(CurlOptions options) : options_(std::move(options)) {}
CurlTransport::~CurlTransport() = default;

CurlTransport::Channel& CurlTransport::channel(const std::string& name) {
  std::lock_guard g(mutex_);
  auto& c = channels_[name];
  if (!c) c = std::make_unique<Channel>();
  return *c;
}

TransportStats CurlTransport::stats() const {
  return {requests_.load(), connections_.load()};
}

namespace {

size_t on_body(char* data, size_t size, size_t n, void* user) {
  static_cast<std::string*>(user)->append(data, size * n);
  return size * n;
}

size_t on_header(char* data, size_t size, size_t n, void* user) {
  auto* r = static_cast<HttpResponse*>(user);
  std::string_view line(data, size * n);
  if (line.starts_with("HTTP/")) {
    r->headers.clear();  // a new response (after 100 Continue or a redirect)
    return size * n;
  }
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos) return size * n;
  std::string key(line.substr(0, colon));
  std::transform(key.begin(), key.end(), key.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  std::string_view value = line.substr(colon + 1);
  while (!value.empty() && (value.front() == ' ' || value.front() == '\t'))
    value.remove_prefix(1);
  while (!value.empty() && (value.back() == '\r' || value.back() == '\n' || value.back() == ' '))
    value.remove_suffix(1);
  r->headers.emplace_back(std::move(key), std::string(value));
  return size * n;
}

}  // namespace

Result<HttpResponse> CurlTransport::perform(const HttpRequest& request) {
  Channel& ch = channel(request.channel);
  std::lock_guard g(ch.mutex);
  CURL* h = ch.handle.get();
  if (h == nullptr) return fail(Errc::Transport, "curl_easy_init failed");
  // reset() clears the options but keeps the connection pool and TLS session cache.
  curl_easy_reset(h);

  HttpResponse response;
  char errbuf[CURL_ERROR_SIZE] = {0};
  std::unique_ptr<curl_slist, decltype(&curl_slist_free_all)> headers(nullptr,
                                                                      &curl_slist_free_all);
  for (const auto& [k, v] : request.headers) {
    const std::string line = k + ": " + v;
    headers.reset(curl_slist_append(headers.release(), line.c_str()));
  }
  // libcurl would otherwise add "Expect: 100-continue" to larger POSTs.
  headers.reset(curl_slist_append(headers.release(), "Expect:"));

  const auto& t = options_.timeouts;
  const char* protocols = options_.allow_http ? "https,http" : "https";
  curl_easy_setopt(h, CURLOPT_URL, request.url.c_str());
  curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, protocols);
  curl_easy_setopt(h, CURLOPT_REDIR_PROTOCOLS_STR, protocols);
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, long(t.connect.count()));
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, long(t.total.count()));
  curl_easy_setopt(h, CURLOPT_LOW_SPEED_LIMIT, long(t.low_speed_bytes_per_second));
  curl_easy_setopt(h, CURLOPT_LOW_SPEED_TIME, std::max(1L, long(t.low_speed_time.count() / 1000)));
  curl_easy_setopt(h, CURLOPT_TCP_KEEPALIVE, 1L);
  curl_easy_setopt(h, CURLOPT_SSLVERSION, long(CURL_SSLVERSION_TLSv1_2));
  curl_easy_setopt(h, CURLOPT_SSL_VERIFYPEER, 1L);
  curl_easy_setopt(h, CURLOPT_SSL_VERIFYHOST, 2L);
  if (!options_.ca_file.empty()) curl_easy_setopt(h, CURLOPT_CAINFO, options_.ca_file.c_str());
  if (!options_.pinned_public_key.empty())
    curl_easy_setopt(h, CURLOPT_PINNEDPUBLICKEY, options_.pinned_public_key.c_str());
  curl_easy_setopt(h, CURLOPT_USERAGENT, options_.user_agent.c_str());
  curl_easy_setopt(h, CURLOPT_ACCEPT_ENCODING, "");
  curl_easy_setopt(h, CURLOPT_ERRORBUFFER, errbuf);
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, headers.get());
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, &on_body);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &response.body);
  curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, &on_header);
  curl_easy_setopt(h, CURLOPT_HEADERDATA, &response);
  if (request.method == "POST" || request.method == "PUT") {
    curl_easy_setopt(h, CURLOPT_POSTFIELDS, request.body.data());
    curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, curl_off_t(request.body.size()));
  }
  if (request.method != "GET" && request.method != "POST")
    curl_easy_setopt(h, CURLOPT_CUSTOMREQUEST, request.method.c_str());

  const CURLcode rc = curl_easy_perform(h);
  ++requests_;
  long connects = 0;
  if (curl_easy_getinfo(h, CURLINFO_NUM_CONNECTS, &connects) == CURLE_OK && connects > 0)
    connections_ += uint64_t(connects);
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, nullptr);  // the list dies with this scope
  curl_easy_setopt(h, CURLOPT_ERRORBUFFER, nullptr);
  if (rc != CURLE_OK) {
    // The URL holds no secret (serials are not secret); the error text names the cause.
    std::string what = errbuf[0] != '\0' ? errbuf : curl_easy_strerror(rc);
    const Errc code = rc == CURLE_OPERATION_TIMEDOUT ? Errc::Timeout : Errc::Transport;
    return fail(code, request.method + " " + request.url + ": " + what);
  }
  long status = 0;
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
  response.status = int32_t(status);
  return response;
}

}  // namespace roboclean::neato
