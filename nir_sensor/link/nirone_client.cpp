#include "nir_sensor/link/nirone_client.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace roboclean::nir {
namespace {

constexpr size_t kMaxLine = 512;  // no NIRONE reply is near this; longer means garbage
constexpr double kMaxMeasurementMs = 3'600'000;  // an hour: far beyond any real exposure

bool is_refusal(const std::string& line) {
  return line.starts_with("Error") || line.starts_with("ERR") || line.starts_with("error") ||
         line.starts_with("?");
}

std::string format_nm(double nm) {
  // One decimal as in the drivers ("W0,1550.0"), two when the grid needs it.
  double tenths = std::round(nm * 10.0) / 10.0;
  if (std::abs(tenths - nm) < 1e-9) return fmt::format("{:.1f}", nm);
  return fmt::format("{:.2f}", nm);
}

}  // namespace

std::string reply_value(const std::string& line) {
  auto pos = line.find(": ");
  if (pos == std::string::npos) return line;
  return line.substr(pos + 2);
}

std::optional<double> parse_number(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t'))
    t.pop_back();
  size_t start = t.find_first_not_of(" \t");
  if (start == std::string::npos) return std::nullopt;
  const char* begin = t.c_str() + start;
  char* end = nullptr;
  double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<double> wavelength_vector(double start_nm, double end_nm, int points) {
  std::vector<double> v;
  if (points <= 0) return v;
  if (points == 1) return {start_nm};
  double step = (end_nm - start_nm) / (points - 1);
  for (int i = 0; i < points; ++i)
    v.push_back(start_nm + step * i);
  return v;
}

NironeClient::NironeClient(Transport& transport, const Clock& clock, NironeConfig config)
    : transport_(transport), clock_(clock), config_(config) {}

template <class T>
Result<T> NironeClient::failed(const Error& e) {
  ++resyncs_;
  rx_.clear();
  if (e.code == Errc::Timeout && ++timeouts_in_row_ >= config_.stale_after_timeouts) {
    timeouts_in_row_ = 0;
    transport_.close();  // the next call reopens the link and re-sends the configuration
    return fail(e.code, e.message + " (link declared stale; it will be reopened)");
  }
  if (e.code != Errc::Timeout) timeouts_in_row_ = 0;
  if (transport_.is_open()) (void)discard_pending();
  return std::unexpected(e);
}

Result<void> NironeClient::discard_pending() {
  // Drop what is already buffered: a stray terminator or the tail of an aborted reply. Bounded
  // so a sensor streaming garbage cannot keep us here.
  std::array<uint8_t, 256> buf{};
  rx_.clear();
  for (int i = 0; i < 64; ++i) {
    auto n = transport_.read(buf, clock_.steady_now() - Duration{1});
    if (!n && n.error().code == Errc::Transport) return std::unexpected(n.error());
    if (!n || *n == 0) break;
  }
  return {};
}

Result<void> NironeClient::send(const std::string& cmd) {
  std::string line = cmd + "\r";
  return transport_.write({reinterpret_cast<const uint8_t*>(line.data()), line.size()});
}

Result<std::string> NironeClient::read_line(SteadyTime deadline) {
  for (;;) {
    // Lines end with CR; LF is ignored, so "\r\n" and a bare "\n" both work; empty lines skip.
    while (!rx_.empty() && (rx_[0] == '\n' || rx_[0] == '\r'))
      rx_.erase(0, 1);
    auto end = rx_.find_first_of("\r\n");
    if (end != std::string::npos) {
      std::string line = rx_.substr(0, end);
      rx_.erase(0, end + 1);
      return line;
    }
    if (rx_.size() > kMaxLine) {
      return fail(Errc::Protocol, fmt::format("{}: reply longer than {} bytes without a line end",
                                              transport_.describe(), kMaxLine));
    }
    std::array<uint8_t, 256> buf{};
    auto n = transport_.read(buf, deadline);
    if (!n) return std::unexpected(n.error());
    rx_.append(reinterpret_cast<const char*>(buf.data()), *n);
  }
}

Result<std::vector<uint8_t>> NironeClient::read_exact(size_t count, SteadyTime deadline) {
  std::vector<uint8_t> out;
  out.reserve(count);
  size_t from_rx = std::min(count, rx_.size());
  out.insert(out.end(), rx_.begin(), rx_.begin() + static_cast<ptrdiff_t>(from_rx));
  rx_.erase(0, from_rx);
  std::vector<uint8_t> buf(4096);
  while (out.size() < count) {
    size_t want = std::min(buf.size(), count - out.size());
    auto n = transport_.read(std::span(buf.data(), want), deadline);
    if (!n) {
      if (n.error().code != Errc::Timeout) return std::unexpected(n.error());
      return fail(Errc::Timeout, fmt::format("{}: short data block: {} of {} bytes",
                                             transport_.describe(), out.size(), count));
    }
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<ptrdiff_t>(*n));
  }
  return out;
}

Result<std::string> NironeClient::command(const std::string& cmd, Duration timeout) {
  if (auto o = transport_.open(); !o) return std::unexpected(o.error());
  // A loss noticed while draining must not be papered over by a silent reconnect: the new
  // session has to be configured first.
  if (auto d = discard_pending(); !d) return failed<std::string>(d.error());
  if (auto s = send(cmd); !s) return failed<std::string>(s.error());
  auto line = read_line(clock_.steady_now() + timeout);
  if (!line) {
    return failed<std::string>(
        Error{line.error().code, fmt::format("{} (command '{}')", line.error().message, cmd)});
  }
  if (is_refusal(*line)) {
    return failed<std::string>(Error{
        Errc::Rejected, fmt::format("{}: '{}' refused: {}", transport_.describe(), cmd, *line)});
  }
  timeouts_in_row_ = 0;
  return line;
}

Result<double> NironeClient::query_number(const std::string& cmd) {
  auto line = command(cmd, config_.command_timeout);
  if (!line) return std::unexpected(line.error());
  auto v = parse_number(reply_value(*line));
  if (!v) {
    return failed<double>(Error{Errc::Protocol, fmt::format("{}: '{}': expected a number, got '{}'",
                                                            transport_.describe(), cmd, *line)});
  }
  return *v;
}

Result<void> NironeClient::connect() {
  if (auto o = transport_.open(); !o) return std::unexpected(o.error());
  if (configured_session_ == transport_.session() && identity_) return {};
  auto r = configure();
  if (!r) {
    identity_.reset();
    return r;
  }
  configured_session_ = transport_.session();
  return {};
}

Result<void> NironeClient::configure() {
  lamp_.reset();
  auto awake = command("!", config_.command_timeout);
  if (!awake) return std::unexpected(awake.error());
  SensorIdentity id;
  std::pair<const char*, std::string*> texts[] = {
      {"h0", &id.type}, {"h1", &id.hardware}, {"h2", &id.serial}, {"i", &id.firmware}};
  for (auto& [cmd, field] : texts) {
    auto line = command(cmd, config_.command_timeout);
    if (!line) return std::unexpected(line.error());
    *field = reply_value(*line);
  }
  auto lo = query_number("h3");
  if (!lo) return std::unexpected(lo.error());
  auto hi = query_number("h4");
  if (!hi) return std::unexpected(hi.error());
  if (!(*lo < *hi)) {
    return fail(Errc::Protocol, fmt::format("{}: wavelength limits {}..{} nm make no sense",
                                            transport_.describe(), *lo, *hi));
  }
  id.min_nm = *lo;
  id.max_nm = *hi;
  if (config_.points < 1 || config_.points > 512) {
    return fail(Errc::Invalid, fmt::format("points: {} is outside 1..512", config_.points));
  }
  // Clip to what the device reports, as the lerobot driver does.
  double start = std::max(config_.start_nm, *lo);
  double end = std::min(config_.end_nm, *hi);
  if (!(start < end) && config_.points > 1) {
    return fail(Errc::Invalid, fmt::format("wavelengths {}..{} nm are outside the sensor's {}..{}",
                                           config_.start_nm, config_.end_nm, *lo, *hi));
  }
  auto vec = wavelength_vector(start, end, config_.points);
  for (size_t i = 0; i < vec.size(); ++i) {
    auto ok = command(fmt::format("W{},{}", i, format_nm(vec[i])), config_.command_timeout);
    if (!ok) return std::unexpected(ok.error());
  }
  auto avg = command(fmt::format("V{},{}", config_.point_averaging, config_.scan_averaging),
                     config_.command_timeout);
  if (!avg) return std::unexpected(avg.error());
  auto ms = query_number("E0");
  if (!ms) return std::unexpected(ms.error());
  if (*ms > kMaxMeasurementMs) {
    return fail(Errc::Protocol, fmt::format("{}: measurement time {} ms (E0) makes no sense",
                                            transport_.describe(), *ms));
  }
  measurement_time_ = Duration{static_cast<int64_t>(std::max(0.0, *ms))};
  wavelengths_ = std::move(vec);
  identity_ = std::move(id);
  return {};
}

Result<void> NironeClient::set_lamp(int percent) {
  percent = std::clamp(percent, 0, 100);
  if (auto c = connect(); !c) return c;
  if (lamp_ == percent) return {};
  auto r = command(fmt::format("LI{}", percent), config_.command_timeout);
  if (!r) return std::unexpected(r.error());
  lamp_ = percent;
  return {};
}

Result<RawScan> NironeClient::scan(bool lamp_on) {
  if (auto l = set_lamp(lamp_on ? config_.lamp_percent : 0); !l) return std::unexpected(l.error());
  RawScan out;
  out.lamp_on = lamp_on;
  auto ready = [&]() -> Result<void> {
    auto deadline = clock_.steady_now() + measurement_time_ + config_.scan_margin;
    auto line = command("XM", config_.scan_margin + measurement_time_);
    // Progress chatter before the ready line is skipped, always within the same deadline.
    while (line && line->find("Measurement ready") == std::string::npos) {
      line = read_line(deadline);
      if (line && is_refusal(*line)) {
        return failed<void>(Error{Errc::Rejected, transport_.describe() + ": XM: " + *line});
      }
    }
    if (!line) return failed<void>(line.error());
    return {};
  }();
  if (!ready) return std::unexpected(ready.error());

  const size_t n = wavelengths_.size();
  // A stray LF here would shift every float of the block.
  if (auto d = discard_pending(); !d) return failed<RawScan>(d.error());
  if (auto s = send(fmt::format("Xm0,{}", n)); !s) return failed<RawScan>(s.error());
  auto block = read_exact(4 * n, clock_.steady_now() + config_.data_timeout);
  if (!block) return failed<RawScan>(block.error());
  out.values.resize(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t bits = 0;
    std::memcpy(&bits, block->data() + 4 * i, 4);
    if constexpr (std::endian::native == std::endian::big) bits = std::byteswap(bits);
    float v = std::bit_cast<float>(bits);
    if (!std::isfinite(v)) {
      return failed<RawScan>(Error{Errc::Protocol, fmt::format("{}: data block value {} is not "
                                                               "finite (misaligned block?)",
                                                               transport_.describe(), i)});
    }
    out.values[i] = v;
  }
  out.wavelengths_nm = wavelengths_;
  out.time = clock_.now();
  if (auto t = temperature(); t) out.temperature_c = *t;  // a scan without it is still valid
  return out;
}

Result<double> NironeClient::temperature() {
  return query_number("St");
}

}  // namespace roboclean::nir
