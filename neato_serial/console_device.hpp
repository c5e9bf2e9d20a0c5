// Where a Botvac's console is: a tty path, or a USB vendor and product id looked up in sysfs each
// time the device is opened, so that a robot plugged back in under a new ttyACM number is found.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "base/result.hpp"
#include "serial_link/fd_transport.hpp"

namespace roboclean::neato_serial {

inline constexpr uint16_t kNeatoVendor = 0x2108;

// "usb:2108:780c", "usb:2108" (any product), or a path: /dev/serial/by-id/..., /dev/ttyACM0,
// a UART such as /dev/ttyAMA0.
struct ConsoleDevice {
  std::string path;  // empty for a USB id
  uint16_t vendor = 0;
  std::optional<uint16_t> product;

  static Result<ConsoleDevice> parse(const std::string& spec);
  std::string describe() const;
};

// The /dev path of the first tty (by name) whose USB device has @p vendor and, when given,
// @p product; Errc::NotFound when none is plugged in.
Result<std::string> find_usb_tty(uint16_t vendor, std::optional<uint16_t> product,
                                 const std::filesystem::path& sys_root = "/sys",
                                 const std::filesystem::path& dev_root = "/dev");

/// The console's tty, found again at every open().
class ConsoleTransport final : public FdTransport {
 public:
  ConsoleTransport(ConsoleDevice device, const Clock& clock,
                   std::filesystem::path sys_root = "/sys", std::filesystem::path dev_root = "/dev")
      : FdTransport(clock),
        device_(std::move(device)),
        sys_root_(std::move(sys_root)),
        dev_root_(std::move(dev_root)) {}
  std::string describe() const override { return device_.describe(); }

 protected:
  Result<int> connect_fd() override;

 private:
  ConsoleDevice device_;
  std::filesystem::path sys_root_;
  std::filesystem::path dev_root_;
};

}  // namespace roboclean::neato_serial
