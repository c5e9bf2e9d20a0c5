#include "valetudo_client/event_stream.hpp"

#include <curl/curl.h>
#include <fmt/format.h>

#include <memory>

namespace roboclean::valetudo {

Result<void> SseParser::feed(std::string_view bytes,
                             const std::function<void(const SseEvent&)>& on_event) {
  for (char c : bytes) {
    if (c == '\n' && std::exchange(after_cr_, false)) continue;  // the LF of a CRLF
    if (c == '\r' || c == '\n') {
      after_cr_ = c == '\r';
      if (auto ok = line(line_, on_event); !ok) return ok;
      line_.clear();
      continue;
    }
    after_cr_ = false;
    if (line_.size() + event_.data.size() >= max_event_bytes_)
      return fail(Errc::Protocol,
                  fmt::format("an event of the stream is over {} bytes", max_event_bytes_));
    line_ += c;
  }
  return {};
}

Result<void> SseParser::line(std::string_view text,
                             const std::function<void(const SseEvent&)>& on_event) {
  if (text.empty()) {
    if (has_data_) on_event(event_);
    event_ = SseEvent{};
    has_data_ = false;
    return {};
  }
  if (text.front() == ':') return {};  // a comment: the keep-alive
  const size_t colon = text.find(':');
  std::string_view field = text.substr(0, colon);
  std::string_view value = colon == std::string_view::npos ? "" : text.substr(colon + 1);
  if (value.starts_with(' ')) value.remove_prefix(1);
  if (field == "event") {
    event_.type = std::string(value);
  } else if (field == "data") {
    if (has_data_) event_.data += '\n';
    event_.data += value;
    has_data_ = true;
  }
  return {};  // id and retry: Valetudo sends neither, and we reconnect on our own schedule
}

namespace {

struct Stream {
  SseParser parser;
  const EventSource::OnEvent* on_event = nullptr;
  const EventSource::KeepGoing* keep_going = nullptr;
  Error failure;
  bool failed = false;
  bool stopped = false;
};

size_t on_bytes(char* data, size_t size, size_t n, void* user) {
  auto* s = static_cast<Stream*>(user);
  if (auto ok = s->parser.feed(std::string_view(data, size * n), *s->on_event); !ok) {
    s->failure = ok.error();
    s->failed = true;
    return 0;  // CURLE_WRITE_ERROR
  }
  return size * n;
}

// libcurl calls this at least once a second, also while no byte arrives.
int on_progress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
  auto* s = static_cast<Stream*>(user);
  if ((*s->keep_going)()) return 0;
  s->stopped = true;
  return 1;  // CURLE_ABORTED_BY_CALLBACK
}

std::string path_of(const std::string& url) {
  const size_t scheme = url.find("://");
  const size_t slash = url.find('/', scheme == std::string::npos ? 0 : scheme + 3);
  return slash == std::string::npos ? "/" : url.substr(slash);
}

}  // namespace

Result<void> CurlEventSource::follow(const Request& request, const OnEvent& on_event,
                                     const KeepGoing& keep_going) {
  std::unique_ptr<CURL, decltype(&curl_easy_cleanup)> h(curl_easy_init(), &curl_easy_cleanup);
  if (!h) return fail(Errc::Transport, "curl_easy_init failed");
  Stream s{SseParser(options_.max_event_bytes), &on_event, &keep_going, {}, false, false};
  std::unique_ptr<curl_slist, decltype(&curl_slist_free_all)> headers(nullptr,
                                                                      &curl_slist_free_all);
  for (const auto& [k, v] : request.headers) {
    const std::string line = k + ": " + v;
    headers.reset(curl_slist_append(headers.release(), line.c_str()));
  }
  headers.reset(curl_slist_append(headers.release(), "Accept: text/event-stream"));
  char errbuf[CURL_ERROR_SIZE] = {0};
  CURL* c = h.get();
  curl_easy_setopt(c, CURLOPT_URL, request.url.c_str());
  curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, "http,https");
  curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, long(options_.connect.count()));
  curl_easy_setopt(c, CURLOPT_LOW_SPEED_LIMIT, 1L);
  curl_easy_setopt(c, CURLOPT_LOW_SPEED_TIME, std::max(1L, long(options_.idle.count() / 1000)));
  curl_easy_setopt(c, CURLOPT_TCP_KEEPALIVE, 1L);
  curl_easy_setopt(c, CURLOPT_ACCEPT_ENCODING, "");  // Valetudo compresses its streams too
  curl_easy_setopt(c, CURLOPT_FAILONERROR, 1L);      // a 401 or 404 is an error, not a body
  curl_easy_setopt(c, CURLOPT_ERRORBUFFER, errbuf);
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers.get());
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, &on_bytes);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
  curl_easy_setopt(c, CURLOPT_NOPROGRESS, 0L);
  curl_easy_setopt(c, CURLOPT_XFERINFOFUNCTION, &on_progress);
  curl_easy_setopt(c, CURLOPT_XFERINFODATA, &s);
  const CURLcode rc = curl_easy_perform(c);
  if (s.stopped) return {};
  const std::string where = "GET " + path_of(request.url);
  if (s.failed) return fail(s.failure.code, fmt::format("{}: {}", where, s.failure.message));
  if (rc == CURLE_OK) return fail(Errc::Transport, where + ": the stream ended");
  std::string what = errbuf[0] != '\0' ? errbuf : curl_easy_strerror(rc);
  return fail(rc == CURLE_OPERATION_TIMEDOUT ? Errc::Timeout : Errc::Transport,
              fmt::format("{}: {}", where, what));
}

}  // namespace roboclean::valetudo
