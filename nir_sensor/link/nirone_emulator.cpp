#include "nir_sensor/link/nirone_emulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "nir_sensor/link/nirone_client.hpp"

namespace roboclean::nir {
namespace {

double white_signal(double nm) {  // lamp x detector response, peaking near 1720 nm
  double u = (nm - 1720.0) / 260.0;
  return 0.85 - 0.35 * u * u;
}
constexpr double kWhiteTileReflectance = 0.99;  // sintered PTFE in the NIR

double dark_signal(double nm) {
  return 0.02 + 0.005 * (nm - 1550.0) / 400.0;
}

std::optional<long> to_long(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (*end != '\0') return std::nullopt;
  return v;
}

}  // namespace

NironeEmulator::NironeEmulator(MaterialLibrary library, EmulatorConfig config)
    : library_(std::move(library)), config_(std::move(config)), rng_(config_.seed) {}

bool NironeEmulator::set_material(const std::string& name) {
  std::lock_guard lock(mutex_);
  if (!library_.contains(name)) return false;
  config_.material = name;
  return true;
}

std::string NironeEmulator::material() const {
  std::lock_guard lock(mutex_);
  return config_.material;
}

void NironeEmulator::set_white_tile(bool present) {
  std::lock_guard lock(mutex_);
  white_tile_ = present;
}

bool NironeEmulator::white_tile() const {
  std::lock_guard lock(mutex_);
  return white_tile_;
}

void NironeEmulator::inject(const EmulatorFaults& faults) {
  std::lock_guard lock(mutex_);
  faults_ = faults;
}

void NironeEmulator::set_lamp_output(double factor) {
  std::lock_guard lock(mutex_);
  lamp_output_ = factor;
}

void NironeEmulator::set_temperature(double celsius) {
  std::lock_guard lock(mutex_);
  config_.temperature_c = celsius;
}

uint64_t NironeEmulator::scans() const {
  std::lock_guard lock(mutex_);
  return scans_;
}

std::string NironeEmulator::feed(std::string_view bytes) {
  std::lock_guard lock(mutex_);
  input_.append(bytes);
  std::string out;
  for (;;) {
    auto end = input_.find_first_of("\r\n");
    if (end == std::string::npos) break;
    std::string cmd = input_.substr(0, end);
    input_.erase(0, end + 1);
    if (cmd.empty()) continue;
    std::string reply = handle(cmd);
    if (faults_.drop_replies > 0) {
      --faults_.drop_replies;
      continue;
    }
    if (faults_.garbage_replies > 0 && !cmd.starts_with("Xm")) {
      --faults_.garbage_replies;
      out += std::string("\x01\xfe\x7f garbage", 11);
      continue;
    }
    out += reply;
  }
  if (input_.size() > 4096) input_.clear();  // a host sending junk without line ends
  return out;
}

std::string NironeEmulator::scan_now() {
  std::normal_distribution<double> noise(0.0, config_.noise / std::sqrt(double(averaging_)));
  last_scan_.clear();
  for (double nm : vector_) {
    double white = white_signal(nm) * lamp_output_ * lamp_ / 100.0;
    double r = white_tile_ ? kWhiteTileReflectance : library_.reflectance(config_.material, nm);
    last_scan_.push_back(static_cast<float>(dark_signal(nm) + white * r + noise(rng_)));
  }
  ++scans_;
  return "Measurement ready\r";
}

std::string NironeEmulator::handle(const std::string& cmd) {
  auto line = [](const std::string& text) { return text + "\r"; };
  if (cmd == "!") return line("NIRONE ready");
  if (cmd == "h0") return line("Sensor type: NIRONE S2.0 (emulated)");
  if (cmd == "h1") return line("Hardware version: 2.0");
  if (cmd == "h2") return line("Serial number: " + config_.serial);
  if (cmd == "h3") return line(fmt::format("Minimum wavelength: {:.1f}", config_.min_nm));
  if (cmd == "h4") return line(fmt::format("Maximum wavelength: {:.1f}", config_.max_nm));
  if (cmd == "i") return line("Firmware version: emu-1.0");
  if (cmd == "m") return line(fmt::format("Number of wavelengths: {}", vector_.size()));
  if (cmd == "E0") return line(fmt::format("Measurement time: {}", config_.measurement_ms));
  if (cmd == "St") return line(fmt::format("Temperature: {:.2e}", config_.temperature_c));
  if (cmd == "XM") {
    if (vector_.empty()) return line("Error: no wavelength vector");
    std::string ready = scan_now();
    if (faults_.stray_lf > 0) {
      --faults_.stray_lf;
      ready += '\n';  // a CR LF ending whose LF the host has not read before asking for data
    }
    return ready;
  }
  if (cmd.starts_with("LI")) {
    auto v = to_long(cmd.substr(2));
    if (!v || *v < 0 || *v > 100) return line("Error: lamp power must be 0..100");
    lamp_ = static_cast<int>(*v);
    return line(fmt::format("Lamp intensity: {}", lamp_));
  }
  if (cmd.starts_with("LM")) return line("Light source mode: " + cmd.substr(2));
  if (cmd.starts_with("V")) {
    // "V<point>,<scan>": the sensor averages point x scan readings, so its noise falls by the
    // square root of that.
    int point = 1, scan = 1;
    if (std::sscanf(cmd.c_str() + 1, "%d,%d", &point, &scan) >= 1) {
      averaging_ = std::max(1, point) * std::max(1, scan);
    }
    return line("Averaging: " + cmd.substr(1));
  }
  auto comma = cmd.find(',');
  if (cmd.starts_with("W") && comma != std::string::npos) {
    auto index = to_long(cmd.substr(1, comma - 1));
    auto nm = parse_number(cmd.substr(comma + 1));
    if (!index || *index < 0 || *index >= 512 || !nm || *nm < config_.min_nm ||
        *nm > config_.max_nm) {
      return line("Error: bad wavelength entry '" + cmd + "'");
    }
    if (static_cast<size_t>(*index) > vector_.size()) return line("Error: index out of order");
    vector_.resize(static_cast<size_t>(*index));  // writing entry i ends the vector at i
    vector_.push_back(*nm);
    return line(fmt::format("Wavelength {}: {:.2f}", *index, *nm));
  }
  if (cmd.starts_with("Xm") && comma != std::string::npos) {
    auto start = to_long(cmd.substr(2, comma - 2));
    auto count = to_long(cmd.substr(comma + 1));
    if (!start || !count || *start < 0 || *count < 0 ||
        static_cast<size_t>(*start + *count) > last_scan_.size()) {
      return line("Error: no such results");
    }
    std::string block;
    for (long i = *start; i < *start + *count; ++i) {
      char b[4];
      float v = last_scan_[static_cast<size_t>(i)];
      if (faults_.nan_blocks > 0 && i == *start) v = std::nanf("");
      std::memcpy(b, &v, 4);  // little-endian hosts only, like the sensor's ARM core
      block.append(b, 4);
    }
    if (faults_.nan_blocks > 0) --faults_.nan_blocks;
    if (faults_.short_blocks > 0) {
      --faults_.short_blocks;
      block.resize(block.size() / 2);
    }
    return block;
  }
  return line("Error: unknown command '" + cmd + "'");
}

}  // namespace roboclean::nir
