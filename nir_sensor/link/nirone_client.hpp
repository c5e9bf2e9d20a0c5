// The NIRONE S2.0 command protocol over any byte-stream Transport.
//
// What is reconstructed from public drivers and NOT confirmed against a vendor document
// (nirone-sensor-and-nir.md sections 1.3, 1.4 and 5):
//  - commands end with CR; replies are text lines ended by CR (LF ignored), "Label: value";
//  - `!` wakes the sensor (any non-empty reply); h0/h1/h2/i identify it; h3/h4 give the limits;
//  - `W<i>,<nm>` sets one vector entry per round trip; `V<point>,<scan>` is the averaging (the
//    meaning of the two numbers is inferred); `E0` is the measurement time in ms;
//  - `LI<0..100>` lamp power; `XM` starts a scan and `Measurement ready` ends it;
//  - `Xm0,<N>` returns exactly 4*N bytes of little-endian float32 with no header or terminator
//    (byte order and the absence of a trailer are the likeliest reading, not certain);
//  - `St` temperature in "Label: 3.20e+01" form.
// Error replies are not documented anywhere public: a line starting with "Error", "ERR" or "?"
// is taken as a refusal. Anything else unexpected is Errc::Protocol and a resynchronisation.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "base/executor.hpp"
#include "base/result.hpp"
#include "serial_link/byte_stream.hpp"

namespace roboclean::nir {

struct NironeConfig {
  double start_nm = 1550.0;  // clipped to the sensor's h3/h4 limits
  double end_nm = 1950.0;
  int points = 201;  // 2 nm over the S2.0 band; the drivers allow up to 512
  int point_averaging = 100;
  int scan_averaging = 1;
  int lamp_percent = 60;
  Duration command_timeout{1000};
  Duration scan_margin{3000};   // added to the sensor's E0 measurement time
  Duration data_timeout{3000};  // for the 4*N-byte block
  // Consecutive timeouts after which the link is declared stale and reopened (a BLE bridge that
  // silently lost its notification session looks exactly like this).
  int stale_after_timeouts = 2;
};

struct SensorIdentity {
  std::string type;
  std::string hardware;
  std::string serial;
  std::string firmware;
  double min_nm = 0;
  double max_nm = 0;
};

struct RawScan {
  std::vector<double> wavelengths_nm;
  std::vector<float> values;  // raw detector values, one per wavelength
  std::optional<double> temperature_c;
  bool lamp_on = true;
  TimePoint time{};
};

class NironeClient {
 public:
  NironeClient(Transport& transport, const Clock& clock, NironeConfig config = {});

  /// Opens the transport if needed and, once per transport session, identifies the sensor,
  /// reads its limits and sends the wavelength vector and the averaging.
  Result<void> connect();
  /// Lamp power in percent (0 = off). Sent only when it changes.
  Result<void> set_lamp(int percent);
  /// One scan: lamp (on at the configured power, or off for a dark reference), XM, wait for
  /// "Measurement ready", read the float32 block, read the temperature.
  Result<RawScan> scan(bool lamp_on = true);
  Result<double> temperature();

  const std::optional<SensorIdentity>& identity() const { return identity_; }
  const std::vector<double>& wavelengths() const { return wavelengths_; }
  /// Resynchronisations so far (for tests and the status line).
  uint64_t resyncs() const { return resyncs_; }

  /// Sends one command and returns its reply line (exposed for diagnostics and tests).
  Result<std::string> command(const std::string& cmd, Duration timeout);

 private:
  Result<void> configure();
  Result<std::string> read_line(SteadyTime deadline);
  Result<std::vector<uint8_t>> read_exact(size_t count, SteadyTime deadline);
  Result<void> send(const std::string& cmd);
  Result<void> discard_pending();
  template <class T>
  Result<T> failed(const Error& e);  // resynchronises, then returns e
  Result<double> query_number(const std::string& cmd);

  Transport& transport_;
  const Clock& clock_;
  NironeConfig config_;
  std::string rx_;  // bytes read but not consumed
  std::optional<SensorIdentity> identity_;
  std::vector<double> wavelengths_;
  uint64_t configured_session_ = 0;
  std::optional<int> lamp_;
  Duration measurement_time_{0};
  int timeouts_in_row_ = 0;
  uint64_t resyncs_ = 0;
};

/// The value after the first ": " of a "Label: value" reply (the whole line if there is none).
std::string reply_value(const std::string& line);
/// Strict decimal/exponent parse of a reply value.
std::optional<double> parse_number(const std::string& text);
/// The S2.0 default wavelength vector: `points` values evenly from start to end.
std::vector<double> wavelength_vector(double start_nm, double end_nm, int points);

}  // namespace roboclean::nir
