#include "mqtt_client/mosquitto_link.hpp"

#include <mosquitto.h>
#include <mqtt_protocol.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "base/caught.hpp"
#include "base/logging.hpp"

namespace roboclean::mqtt {
namespace {

constexpr size_t kMaxInFlight = 100;
constexpr Duration kConnackTimeout{10'000};
constexpr char kOnline[] = "online";
constexpr char kOffline[] = "offline";

SteadyTime steady_now() {
  return std::chrono::time_point_cast<Duration>(std::chrono::steady_clock::now());
}

std::string error_text(int rc) {
  if (rc == MOSQ_ERR_ERRNO) return std::strerror(errno);
  return mosquitto_strerror(rc);
}

void init_library() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

}  // namespace

MosquittoLink::MosquittoLink(LinkOptions options, Executor& executor, ConnectedHandler on_connected,
                             MessageHandler on_message)
    : options_(std::move(options)),
      executor_(executor),
      on_connected_(std::move(on_connected)),
      on_message_(std::move(on_message)),
      log_(logger("mqtt")),
      outbox_(options_.outbox_capacity) {
  init_library();
}

MosquittoLink::~MosquittoLink() {
  *alive_ = false;
  stopping_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void MosquittoLink::start() {
  thread_ = std::thread([this] { run(); });
}

void MosquittoLink::stop(Duration grace) {
  *alive_ = false;
  {
    std::lock_guard lock(mutex_);
    grace_ = grace;
  }
  stopping_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void MosquittoLink::publish(OutMessage message) {
  std::optional<OutMessage> dropped;
  {
    std::lock_guard lock(mutex_);
    dropped = outbox_.push(std::move(message));
  }
  if (dropped) {
    log_->error(
        "outbox full ({} messages) while the broker is away: event on {} dropped ({} so far)",
        options_.outbox_capacity, dropped->topic, counts().dropped_events);
  }
}

void MosquittoLink::subscribe(const std::string& filter) {
  std::lock_guard lock(mutex_);
  if (filters_.insert(filter).second) new_filters_.push_back(filter);
}

LinkCounts MosquittoLink::counts() const {
  std::lock_guard lock(mutex_);
  LinkCounts c = counts_;
  c.dropped_state = outbox_.dropped_state();
  c.dropped_events = outbox_.dropped_events();
  c.queued = outbox_.size();
  return c;
}

void MosquittoLink::deliver(std::function<void()> fn) {
  executor_.post([alive = alive_, fn = std::move(fn)] {
    if (*alive) fn();
  });
}

void MosquittoLink::wait(Duration d) {
  std::unique_lock lock(mutex_);
  wake_.wait_for(lock, d, [this] { return stopping_.load(); });
}

void MosquittoLink::run() {
  Duration backoff = options_.backoff_min;
  while (!stopping_) {
    try {
      if (client_ == nullptr && !open()) {
        wait(backoff);
        backoff = std::min(backoff * 2, options_.backoff_max);
        continue;
      }
      bool busy = false;
      {
        std::lock_guard lock(mutex_);
        busy = connected_ && outbox_.size() > outbox_.in_flight();
      }
      int rc = mosquitto_loop(client_, busy ? 5 : 100, 1);
      if (rc != MOSQ_ERR_SUCCESS && !lost_) {
        log_->warn("connection to {}:{} lost: {}", options_.broker.host, options_.broker.port,
                   error_text(rc));
        lost_ = true;
      }
      if (!connected_ && !lost_ && steady_now() - opened_at_ > kConnackTimeout) {
        log_->warn("{}:{} did not answer the connect in {} s", options_.broker.host,
                   options_.broker.port, kConnackTimeout.count() / 1000);
        lost_ = true;
      }
      if (lost_) {
        close();
        wait(backoff);
        backoff = std::min(backoff * 2, options_.backoff_max);
        continue;
      }
      if (connected_) {
        backoff = options_.backoff_min;
        if (just_connected_) announce();
        subscribe_new();
        drain();
      }
    } catch (const std::exception& e) {
      count_caught("mqtt");
      log_->error("link thread: {}; the client is built again", e.what());
      close();
      wait(backoff);
    }
  }
  Duration grace;
  {
    std::lock_guard lock(mutex_);
    grace = grace_;
  }
  finish(grace);
}

bool MosquittoLink::open() {
  lost_ = false;
  connected_ = false;
  just_connected_ = false;
  client_ = mosquitto_new(options_.client_id.c_str(), true, this);
  if (client_ == nullptr) {
    log_->error("mosquitto_new: {}", std::strerror(errno));
    return false;
  }
  mosquitto_int_option(client_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  mosquitto_int_option(client_, MOSQ_OPT_TCP_NODELAY, 1);
  const auto& o = options_;
  auto refuse = [&](const char* what, int rc) {
    log_->error("{}: {}", what, error_text(rc));
    {
      std::lock_guard lock(mutex_);
      ++counts_.connect_failures;
    }
    close();
    return false;
  };
  if (!o.username.empty()) {
    int rc = mosquitto_username_pw_set(client_, o.username.c_str(),
                                       o.password.empty() ? nullptr : o.password.c_str());
    if (rc != MOSQ_ERR_SUCCESS) return refuse("username", rc);
  }
  if (o.broker.tls) {
    if (o.ca_file.empty()) mosquitto_int_option(client_, MOSQ_OPT_TLS_USE_OS_CERTS, 1);
    auto opt = [](const std::string& s) { return s.empty() ? nullptr : s.c_str(); };
    int rc = mosquitto_tls_set(client_, opt(o.ca_file), nullptr, opt(o.cert_file), opt(o.key_file),
                               nullptr);
    if (rc != MOSQ_ERR_SUCCESS) return refuse("TLS files", rc);
  }
  if (!o.availability_topic.empty()) {
    int rc = mosquitto_will_set_v5(client_, o.availability_topic.c_str(), int(strlen(kOffline)),
                                   kOffline, 1, true, nullptr);
    if (rc != MOSQ_ERR_SUCCESS) return refuse("last will", rc);
  }
  mosquitto_connect_v5_callback_set(client_, &MosquittoLink::on_connect);
  mosquitto_disconnect_v5_callback_set(client_, &MosquittoLink::on_disconnect);
  mosquitto_publish_v5_callback_set(client_, &MosquittoLink::on_publish);
  mosquitto_message_v5_callback_set(client_, &MosquittoLink::on_message);
  int keepalive = int(std::chrono::duration_cast<std::chrono::seconds>(o.keepalive).count());
  opened_at_ = steady_now();
  int rc = mosquitto_connect_bind_v5(client_, o.broker.host.c_str(), o.broker.port, keepalive,
                                     nullptr, nullptr);
  if (rc != MOSQ_ERR_SUCCESS) {
    std::string why = error_text(rc);
    log_->warn("cannot reach the broker {}:{}: {}", o.broker.host, o.broker.port, why);
    {
      std::lock_guard lock(mutex_);
      ++counts_.connect_failures;
    }
    close();
    return false;
  }
  return true;
}

void MosquittoLink::close() {
  if (client_ == nullptr) return;
  mosquitto_destroy(client_);
  client_ = nullptr;
  connected_ = false;
  std::lock_guard lock(mutex_);
  counts_.connected = false;
  outbox_.connection_lost();
  new_filters_.assign(filters_.begin(), filters_.end());  // the next session subscribes anew
}

void MosquittoLink::subscribe_new() {
  std::vector<std::string> filters;
  {
    std::lock_guard lock(mutex_);
    filters.swap(new_filters_);
  }
  for (const auto& f : filters) {
    int rc = mosquitto_subscribe_v5(client_, nullptr, f.c_str(), 1, 0, nullptr);
    if (rc != MOSQ_ERR_SUCCESS) log_->error("subscribe {}: {}", f, error_text(rc));
  }
}

// Our lock is never held across a libmosquitto call (its callbacks take it under the library's
// own locks). Nothing can acknowledge a message between take() and sent(): callbacks run only
// inside mosquitto_loop(), on this thread.
void MosquittoLink::drain() {
  for (;;) {
    std::optional<OutMessage> m;
    {
      std::lock_guard lock(mutex_);
      if (outbox_.in_flight() >= kMaxInFlight) return;
      m = outbox_.take();
    }
    if (!m) return;
    mosquitto_property* props = nullptr;
    if (!m->correlation.empty()) {
      mosquitto_property_add_binary(&props, MQTT_PROP_CORRELATION_DATA, m->correlation.data(),
                                    uint16_t(std::min<size_t>(m->correlation.size(), 65535)));
    }
    int mid = 0;
    int rc = mosquitto_publish_v5(client_, &mid, m->topic.c_str(), int(m->payload.size()),
                                  m->payload.data(), 1, m->retain, props);
    mosquitto_property_free_all(&props);
    std::lock_guard lock(mutex_);
    if (rc == MOSQ_ERR_SUCCESS) {
      outbox_.sent(mid, std::move(*m));
    } else if (rc == MOSQ_ERR_NO_CONN || rc == MOSQ_ERR_ERRNO) {
      outbox_.put_back(std::move(*m));
      return;
    } else {
      ++counts_.refused;
      log_->error("publish on {} refused by the library: {}", m->topic, error_text(rc));
    }
  }
}

// Stopping: "offline" goes out before the DISCONNECT (a normal one cancels the last will).
void MosquittoLink::finish(Duration grace) {
  if (client_ != nullptr && connected_) {
    if (!options_.availability_topic.empty()) {
      publish({options_.availability_topic, kOffline, Delivery::Event, true, {}});
    }
    SteadyTime until = steady_now() + grace;
    while (connected_ && !lost_ && steady_now() < until) {
      drain();
      {
        std::lock_guard lock(mutex_);
        if (outbox_.size() == 0) break;
      }
      if (mosquitto_loop(client_, 20, 1) != MOSQ_ERR_SUCCESS) break;
    }
    mosquitto_disconnect_v5(client_, MQTT_RC_NORMAL_DISCONNECTION, nullptr);
    mosquitto_loop(client_, 20, 1);
  }
  close();
  size_t left = counts().queued;
  if (left > 0) log_->warn("stopped with {} messages not acknowledged by the broker", left);
}

void MosquittoLink::on_connect(mosquitto* /*m*/, void* self_ptr, int rc, int /*flags*/,
                               const mosquitto_property* /*props*/) {
  auto* self = static_cast<MosquittoLink*>(self_ptr);
  if (rc != 0) {
    self->log_->error("the broker {}:{} refused the connection: {}", self->options_.broker.host,
                      self->options_.broker.port, mosquitto_reason_string(rc));
    std::lock_guard lock(self->mutex_);
    ++self->counts_.connect_failures;
    self->lost_ = true;
    return;
  }
  self->connected_ = true;
  self->just_connected_ = true;  // run() announces it: no libmosquitto call inside a callback
  std::lock_guard lock(self->mutex_);
  self->counts_.connected = true;
  ++self->counts_.connects;
}

// After CONNACK: "online", the subscriptions, then the owner hears of it (and publishes).
void MosquittoLink::announce() {
  just_connected_ = false;
  const std::string& avail = options_.availability_topic;
  if (!avail.empty()) {
    mosquitto_publish_v5(client_, nullptr, avail.c_str(), int(strlen(kOnline)), kOnline, 1, true,
                         nullptr);
  }
  log_->info("connected to {}:{} as {}", options_.broker.host, options_.broker.port,
             options_.client_id);
  subscribe_new();
  if (on_connected_) deliver(on_connected_);
}

void MosquittoLink::on_disconnect(mosquitto* /*m*/, void* self_ptr, int rc,
                                  const mosquitto_property* /*props*/) {
  auto* self = static_cast<MosquittoLink*>(self_ptr);
  if (rc != 0 && !self->lost_) {
    self->log_->warn("the broker closed the connection: {}", mosquitto_reason_string(rc));
  }
  self->lost_ = true;
  self->connected_ = false;
}

void MosquittoLink::on_publish(mosquitto* /*m*/, void* self_ptr, int mid, int rc,
                               const mosquitto_property* /*props*/) {
  auto* self = static_cast<MosquittoLink*>(self_ptr);
  std::lock_guard lock(self->mutex_);
  auto done = self->outbox_.acknowledged(mid);
  if (!done) return;
  if (rc >= 0x80) {
    ++self->counts_.refused;
    self->log_->error("the broker refused a publish on {}: {}", done->topic,
                      mosquitto_reason_string(rc));
  } else {
    ++self->counts_.published;
  }
}

void MosquittoLink::on_message(mosquitto* /*m*/, void* self_ptr, const mosquitto_message* message,
                               const mosquitto_property* props) {
  auto* self = static_cast<MosquittoLink*>(self_ptr);
  InMessage in;
  in.topic = message->topic != nullptr ? message->topic : "";
  if (message->payload != nullptr && message->payloadlen > 0) {
    in.payload.assign(static_cast<const char*>(message->payload), size_t(message->payloadlen));
  }
  in.retained = message->retain;
  char* response = nullptr;
  if (mosquitto_property_read_string(props, MQTT_PROP_RESPONSE_TOPIC, &response, false)) {
    in.response_topic = response;
    free(response);  // NOLINT: allocated by libmosquitto with malloc
  }
  void* data = nullptr;
  uint16_t length = 0;
  if (mosquitto_property_read_binary(props, MQTT_PROP_CORRELATION_DATA, &data, &length, false)) {
    in.correlation.assign(static_cast<const char*>(data), length);
    free(data);  // NOLINT: as above
  }
  {
    std::lock_guard lock(self->mutex_);
    ++self->counts_.received;
  }
  if (self->on_message_) {
    self->deliver(
        [handler = self->on_message_, in = std::move(in)]() mutable { handler(std::move(in)); });
  }
}

}  // namespace roboclean::mqtt
