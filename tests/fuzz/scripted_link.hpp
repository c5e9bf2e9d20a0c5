// A clock and a byte stream for fuzz targets of serial protocols: each write of the client
// makes the next part of the input readable; none left: a timeout, as from a silent device.
#pragma once

#include <algorithm>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "base/clock.hpp"
#include "serial_link/byte_stream.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace roboclean::fuzz {

// Every look at the clock moves it on by 10 ms, so deadlines pass without waiting.
class SteppingClock final : public Clock {
 public:
  TimePoint now() const override { return TimePoint{Duration{ms_ += 10}}; }
  SteadyTime steady_now() const override { return SteadyTime{Duration{ms_ += 10}}; }

 private:
  mutable int64_t ms_ = 1'000'000;
};

class ScriptedLink final : public Transport {
 public:
  explicit ScriptedLink(std::string_view script) : parts_(split_parts(script)) {}

  Result<void> open() override {
    if (!open_) ++session_;
    open_ = true;
    return {};
  }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  Result<void> write(std::span<const uint8_t>) override {
    if (!open_) return fail(Errc::Transport, "script: closed");
    if (next_ < parts_.size()) pending_.append(parts_[next_++]);
    return {};
  }
  Result<size_t> read(std::span<uint8_t> out, SteadyTime) override {
    if (!open_) return fail(Errc::Transport, "script: closed");
    if (pending_.empty()) return fail(Errc::Timeout, "script: nothing to read");
    size_t n = std::min(out.size(), pending_.size());
    std::memcpy(out.data(), pending_.data(), n);
    pending_.erase(0, n);
    return n;
  }
  uint64_t session() const override { return session_; }
  std::string describe() const override { return "script"; }

 private:
  std::vector<std::string_view> parts_;
  size_t next_ = 0;
  std::string pending_;
  bool open_ = false;
  uint64_t session_ = 0;
};

}  // namespace roboclean::fuzz
