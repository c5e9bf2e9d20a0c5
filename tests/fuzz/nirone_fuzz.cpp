// The NIRONE client over a scripted transport (nir_sensor/link/nirone_client): the text replies
// (identity, limits, vector, averaging, measurement time, lamp, scan, temperature) and the
// float32 block. The first byte sets the point count (1..16, so blocks stay small); each write
// of the client makes the next part of the input readable; none left: a timeout, as from a
// silent sensor. Any reply must give a value or an error.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "base/clock.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace roboclean;

// Every look at the clock moves it on by 10 ms, so deadlines pass without waiting.
class SteppingClock final : public Clock {
 public:
  TimePoint now() const override { return TimePoint{Duration{ms_ += 10}}; }
  SteadyTime steady_now() const override { return SteadyTime{Duration{ms_ += 10}}; }

 private:
  mutable int64_t ms_ = 1'000'000;
};

class ScriptedLink final : public nir::Transport {
 public:
  explicit ScriptedLink(std::string_view script) : parts_(fuzz::split_parts(script)) {}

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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  SteppingClock clock;
  ScriptedLink link(fuzz::as_text(data + 1, size - 1));
  nir::NironeConfig config;
  config.points = 1 + data[0] % 16;
  nir::NironeClient client(link, clock, config);
  for (int round = 0; round < 3; ++round) {
    if (!client.connect()) continue;
    auto scan = client.scan(round != 1);
    if (scan) {
      if (scan->values.size() != client.wavelengths().size()) std::abort();
      for (float v : scan->values)
        if (!std::isfinite(v)) std::abort();
    }
    (void)client.temperature();
  }
  return 0;
}
