// A software NIRONE S2.0: speaks the reconstructed command set (nirone_client.hpp) and answers
// scans with a material's reflectance under a simulated lamp, plus dark level and noise.
// Reply wordings are invented where the public drivers do not show them.
#pragma once

#include <cstdint>
#include <mutex>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "nir_sensor/link/material_library.hpp"

namespace roboclean::nir {

struct EmulatorConfig {
  std::string material = "dust";
  // Standard deviation of one reading, in units of the full-lamp white signal peak (~0.85); the
  // scan's noise is this over the square root of the averaging the host sets (V command).
  double noise = 0.002;
  uint64_t seed = 1;
  double min_nm = 1550.0;
  double max_nm = 1950.0;
  std::string serial = "EMU-0001";
  int measurement_ms = 5;
  double temperature_c = 32.0;
};

/// One-shot faults, consumed in order by the next replies (for the failure-mode tests).
struct EmulatorFaults {
  int drop_replies = 0;     // swallow the next N replies entirely
  int garbage_replies = 0;  // answer the next N commands with binary junk and no line end
  int short_blocks = 0;     // send only half of the next N data blocks
  int stray_lf = 0;         // end the next N scan-ready lines with CR LF
  int nan_blocks = 0;       // corrupt the next N data blocks with a NaN
};

/// Thread-safe: the protocol side and a simulator thread may call it concurrently.
class NironeEmulator {
 public:
  NironeEmulator(MaterialLibrary library, EmulatorConfig config);

  /// Consumes bytes the host sent; returns the bytes the sensor answers.
  std::string feed(std::string_view bytes);
  /// What the sensor sees from now on; false if the library has no such material.
  bool set_material(const std::string& name);
  std::string material() const;
  /// A white reference tile (PTFE, R = 0.99 flat) over the window, hiding the material while on:
  /// how a robot's base or a fixed station presents its tile. Independent of set_material(), so
  /// a simulator thread changing the powder cannot spoil a white reference.
  void set_white_tile(bool present);
  bool white_tile() const;
  void inject(const EmulatorFaults& faults);
  void set_temperature(double celsius);
  /// The lamp's output relative to new (1): an ageing lamp or a dirty window, which moves the
  /// white tile's spectrum without any temperature change.
  void set_lamp_output(double factor);
  uint64_t scans() const;
  std::vector<std::string> materials() const { return library_.names(); }

 private:
  std::string handle(const std::string& cmd);
  std::string scan_now();

  mutable std::mutex mutex_;
  MaterialLibrary library_;
  EmulatorConfig config_;
  std::mt19937_64 rng_;
  std::string input_;
  std::vector<double> vector_;
  std::vector<float> last_scan_;
  int lamp_ = 0;
  double lamp_output_ = 1.0;
  int averaging_ = 1;  // readings per scan, as set by the host
  bool white_tile_ = false;
  uint64_t scans_ = 0;
  EmulatorFaults faults_;
};

}  // namespace roboclean::nir
