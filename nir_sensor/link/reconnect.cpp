#include "nir_sensor/link/reconnect.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace roboclean::nir {

Duration Backoff::next() {
  double base = static_cast<double>(policy_.initial.count());
  for (int i = 0; i < failures_ && base < static_cast<double>(policy_.max.count()); ++i) {
    base *= policy_.factor;
  }
  base = std::min(base, static_cast<double>(policy_.max.count()));
  ++failures_;
  std::uniform_real_distribution<double> u(1.0 - policy_.jitter, 1.0 + policy_.jitter);
  return Duration{static_cast<int64_t>(base * u(rng_))};
}

ReconnectingTransport::ReconnectingTransport(std::unique_ptr<Transport> inner, const Clock& clock,
                                             BackoffPolicy policy)
    : inner_(std::move(inner)), clock_(clock), backoff_(policy) {}

Result<void> ReconnectingTransport::open() {
  if (inner_->is_open()) return {};
  auto now = clock_.steady_now();
  if (now < next_attempt_) {
    return fail(Errc::Offline, fmt::format("{}: reconnecting in {} ms (after {} failures): {}",
                                           describe(), (next_attempt_ - now).count(),
                                           backoff_.failures(), last_error_.message));
  }
  auto r = inner_->open();
  if (r) {
    backoff_.reset();
    return r;
  }
  last_error_ = r.error();
  next_attempt_ = clock_.steady_now() + backoff_.next();
  return r;
}

void ReconnectingTransport::close() {
  inner_->close();
}

void ReconnectingTransport::note_loss(const Error& e) {
  if (e.code != Errc::Transport || inner_->is_open()) return;
  last_error_ = e;
  next_attempt_ = clock_.steady_now();  // first retry at once; failures then back off
}

Result<void> ReconnectingTransport::write(std::span<const uint8_t> bytes) {
  if (auto o = open(); !o) return o;
  auto r = inner_->write(bytes);
  if (!r) note_loss(r.error());
  return r;
}

Result<size_t> ReconnectingTransport::read(std::span<uint8_t> out, SteadyTime deadline) {
  if (auto o = open(); !o) return std::unexpected(o.error());
  auto r = inner_->read(out, deadline);
  if (!r) note_loss(r.error());
  return r;
}

}  // namespace roboclean::nir
