#include "neato_client/curl_transport.hpp"

#include <curl/curl.h>
#include <fmt/format.h>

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

bool never_sent(int curl_code, long request_bytes) {
  switch (CURLcode(curl_code)) {
    case CURLE_UNSUPPORTED_PROTOCOL:
    case CURLE_URL_MALFORMAT:
    case CURLE_COULDNT_RESOLVE_PROXY:
    case CURLE_COULDNT_RESOLVE_HOST:
    case CURLE_COULDNT_CONNECT:
    case CURLE_SSL_CONNECT_ERROR:  // the handshake comes before the request
    case CURLE_PEER_FAILED_VERIFICATION:
    case CURLE_SSL_CERTPROBLEM:
    case CURLE_SSL_CIPHER:
    case CURLE_SSL_CACERT_BADFILE:
    case CURLE_SSL_PINNEDPUBKEYNOTMATCH:
    case CURLE_SSL_ENGINE_INITFAILED:
      return true;
    case CURLE_OPERATION_TIMEDOUT:
      // A connect or handshake timeout: not one byte of the request was written.
      return request_bytes == 0;
    default:
      // RECV_ERROR, GOT_NOTHING, SEND_ERROR, PARTIAL_FILE, a timeout after sending, our own
      // size limits: the server may have acted on the request.
      return false;
  }
}

namespace {

// What the callbacks fill in; the limits make them abort the transfer.
struct Sink {
  HttpResponse response;
  size_t max_body = 0, max_header = 0, header_bytes = 0;
  bool body_too_big = false, headers_too_big = false;
};

size_t on_body(char* data, size_t size, size_t n, void* user) {
  auto* s = static_cast<Sink*>(user);
  if (s->response.body.size() + size * n > s->max_body) {
    s->body_too_big = true;
    return 0;  // CURLE_WRITE_ERROR
  }
  s->response.body.append(data, size * n);
  return size * n;
}

size_t on_header(char* data, size_t size, size_t n, void* user) {
  auto* s = static_cast<Sink*>(user);
  HttpResponse* r = &s->response;
  s->header_bytes += size * n;
  if (s->header_bytes > s->max_header) {
    s->headers_too_big = true;
    return 0;
  }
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
  return exchange(request).result;
}

// The URL without scheme, host and query: what an error may name (no secret is in a path).
static std::string url_path(const std::string& url) {
  const size_t scheme = url.find("://");
  const size_t slash = url.find('/', scheme == std::string::npos ? 0 : scheme + 3);
  std::string path = slash == std::string::npos ? "/" : url.substr(slash);
  return path.substr(0, path.find('?'));
}

Exchange CurlTransport::exchange(const HttpRequest& request) {
  Channel& ch = channel(request.channel);
  std::lock_guard g(ch.mutex);
  CURL* h = ch.handle.get();
  if (h == nullptr) return {fail(Errc::Transport, "curl_easy_init failed"), false};
  // reset() clears the options but keeps the connection pool and TLS session cache.
  curl_easy_reset(h);

  Sink sink;
  sink.max_body = options_.max_body_bytes;
  sink.max_header = options_.max_header_bytes;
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
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &sink);
  curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, &on_header);
  curl_easy_setopt(h, CURLOPT_HEADERDATA, &sink);
  curl_easy_setopt(h, CURLOPT_MAXFILESIZE_LARGE, curl_off_t(options_.max_body_bytes));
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
    long request_bytes = 0;
    curl_easy_getinfo(h, CURLINFO_REQUEST_SIZE, &request_bytes);
    const std::string where = request.method + " " + url_path(request.url);
    if (sink.body_too_big || rc == CURLE_FILESIZE_EXCEEDED)
      return {fail(Errc::Protocol, fmt::format("{}: reply body over {} bytes, cut off", where,
                                               options_.max_body_bytes)),
              true};
    if (sink.headers_too_big)
      return {fail(Errc::Protocol, fmt::format("{}: reply headers over {} bytes, cut off", where,
                                               options_.max_header_bytes)),
              true};
    // The path holds no secret (serials are not secret); the error text names the cause.
    std::string what = errbuf[0] != '\0' ? errbuf : curl_easy_strerror(rc);
    const Errc code = rc == CURLE_OPERATION_TIMEDOUT ? Errc::Timeout : Errc::Transport;
    return {fail(code, where + ": " + what), !never_sent(rc, request_bytes)};
  }
  long status = 0;
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
  sink.response.status = int32_t(status);
  return {std::move(sink.response), true};
}

}  // namespace roboclean::neato
