// Reconnection with exponential backoff and jitter around any Transport. BlueZ only reconnects
// audio profiles by itself (reference 2.6), so every sensor link goes through this.
#pragma once

#include <memory>
#include <random>

#include "base/executor.hpp"
#include "serial_link/byte_stream.hpp"

namespace roboclean::nir {

struct BackoffPolicy {
  Duration initial{1000};
  Duration max{60000};
  double factor = 2.0;
  double jitter = 0.2;  // each delay is scaled by a uniform factor in [1 - jitter, 1 + jitter]
  uint64_t seed = 1;
};

class Backoff {
 public:
  explicit Backoff(BackoffPolicy policy) : policy_(policy), rng_(policy.seed) {}
  /// The delay before the next attempt; grows with each call until reset().
  Duration next();
  void reset() { failures_ = 0; }
  int failures() const { return failures_; }

 private:
  BackoffPolicy policy_;
  std::mt19937_64 rng_;
  int failures_ = 0;
};

/// Reopens the inner transport on demand. After a lost connection the first attempt is
/// immediate (an immediate retry usually works after le-connection-abort-by-local); each failed
/// open pushes the next attempt back. Before that time open() fails fast with Errc::Offline, so a
/// caller polling in a loop never hammers the radio or blocks.
class ReconnectingTransport final : public Transport {
 public:
  ReconnectingTransport(std::unique_ptr<Transport> inner, const Clock& clock,
                        BackoffPolicy policy = {});

  Result<void> open() override;
  void close() override;
  bool is_open() const override { return inner_->is_open(); }
  Result<void> write(std::span<const uint8_t> bytes) override;
  Result<size_t> read(std::span<uint8_t> out, SteadyTime deadline) override;
  uint64_t session() const override { return inner_->session(); }
  std::string describe() const override { return inner_->describe(); }

  SteadyTime next_attempt() const { return next_attempt_; }
  int failures() const { return backoff_.failures(); }
  Transport& inner() { return *inner_; }

 private:
  void note_loss(const Error& e);

  std::unique_ptr<Transport> inner_;
  const Clock& clock_;
  Backoff backoff_;
  SteadyTime next_attempt_{};
  Error last_error_;
};

}  // namespace roboclean::nir
