#include "neato_serial/console_device.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <vector>

namespace roboclean::neato_serial {
namespace {

namespace fs = std::filesystem;

std::optional<uint16_t> hex_id(std::string_view s) {
  uint16_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v, 16);
  if (s.empty() || s.size() > 4 || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    return std::nullopt;
  }
  return v;
}

std::optional<uint16_t> read_id(const fs::path& file) {
  std::ifstream in(file);
  std::string text;
  if (!(in >> text)) return std::nullopt;
  return hex_id(text);
}

// The USB device of a tty: the nearest ancestor of its "device" link with an idVendor file
// (the interface's parent for CDC-ACM, a grandparent for some USB-serial bridges).
std::optional<fs::path> usb_device_of(const fs::path& tty) {
  std::error_code ec;
  fs::path p = fs::canonical(tty / "device", ec);
  for (int up = 0; !ec && up < 4 && !p.empty(); ++up, p = p.parent_path()) {
    if (fs::exists(p / "idVendor", ec)) return p;
  }
  return std::nullopt;
}

}  // namespace

Result<ConsoleDevice> ConsoleDevice::parse(const std::string& spec) {
  ConsoleDevice d;
  if (spec.rfind("usb:", 0) != 0) {
    if (spec.empty() || spec.front() != '/') {
      return fail(Errc::Invalid, fmt::format("device '{}': an absolute tty path or usb:VID[:PID]",
                                             spec.substr(0, 80)));
    }
    d.path = spec;
    return d;
  }
  std::string_view ids = std::string_view(spec).substr(4);
  size_t colon = ids.find(':');
  auto vendor = hex_id(ids.substr(0, colon));
  auto product = colon == std::string_view::npos ? std::nullopt : hex_id(ids.substr(colon + 1));
  if (!vendor || (colon != std::string_view::npos && !product)) {
    return fail(Errc::Invalid, fmt::format("device '{}': usb: takes hex ids, as in usb:2108:780c",
                                           spec.substr(0, 80)));
  }
  d.vendor = *vendor;
  d.product = product;
  return d;
}

std::string ConsoleDevice::describe() const {
  if (!path.empty()) return "tty " + path;
  return product ? fmt::format("usb {:04x}:{:04x}", vendor, *product)
                 : fmt::format("usb {:04x}", vendor);
}

Result<std::string> find_usb_tty(uint16_t vendor, std::optional<uint16_t> product,
                                 const fs::path& sys_root, const fs::path& dev_root) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(sys_root / "class" / "tty", ec)) {
    std::string name = entry.path().filename().string();
    if (name.rfind("ttyACM", 0) == 0 || name.rfind("ttyUSB", 0) == 0) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    auto usb = usb_device_of(sys_root / "class" / "tty" / name);
    if (!usb || read_id(*usb / "idVendor") != vendor) continue;
    if (product && read_id(*usb / "idProduct") != *product) continue;
    return (dev_root / name).string();
  }
  return fail(
      Errc::NotFound,
      product ? fmt::format("no tty of USB device {:04x}:{:04x} is plugged in", vendor, *product)
              : fmt::format("no tty of a USB device of vendor {:04x} is "
                            "plugged in",
                            vendor));
}

Result<int> ConsoleTransport::connect_fd() {
  if (!device_.path.empty()) return open_raw_tty(device_.path, describe());
  auto path = find_usb_tty(device_.vendor, device_.product, sys_root_, dev_root_);
  if (!path) return std::unexpected(path.error());
  return open_raw_tty(*path, describe() + " (" + *path + ")");
}

}  // namespace roboclean::neato_serial
