// Serves a NironeEmulator on a pseudo-terminal (as a USB CDC-ACM sensor appears) or on a Unix
// stream socket, from its own thread.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "base/result.hpp"
#include "nir_sensor/link/nirone_emulator.hpp"

namespace roboclean::nir {

class EmulatorServer {
 public:
  /// A pty pair (posix_openpt); path() is the slave device a client opens like /dev/ttyACM0.
  static Result<std::unique_ptr<EmulatorServer>> open_pty(NironeEmulator& emulator);
  /// A listening Unix socket at @p path (replaced if it exists); one client at a time.
  static Result<std::unique_ptr<EmulatorServer>> listen(NironeEmulator& emulator,
                                                        const std::string& path);
  ~EmulatorServer();
  EmulatorServer(const EmulatorServer&) = delete;
  EmulatorServer& operator=(const EmulatorServer&) = delete;

  const std::string& path() const { return path_; }
  void start();
  void stop();
  /// Tests: drop the current client (socket) or destroy the pty (the device "unplugged").
  void hang_up();
  uint64_t bytes_in() const { return bytes_in_; }

 private:
  EmulatorServer(NironeEmulator& emulator, std::string path, int fd, bool is_pty);
  void serve();
  bool pump(int fd);  // false when the peer went away

  NironeEmulator& emulator_;
  std::string path_;
  int fd_;          // pty master or listening socket
  int slave_ = -1;  // held open so the master never sees a hang-up between clients
  bool is_pty_;
  int wake_[2] = {-1, -1};
  std::atomic<int> client_{-1};
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> bytes_in_{0};
  std::thread thread_;
};

}  // namespace roboclean::nir
