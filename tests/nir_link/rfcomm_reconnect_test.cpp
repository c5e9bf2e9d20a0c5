// RFCOMM without a radio: address parsing, the kernel refusing AF_BLUETOOTH, and the stream part
// after connect (through an injected connector to the emulator's socket); backoff on a manual
// clock.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "nir_sensor/link/emulator_server.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "nir_sensor/link/reconnect.hpp"
#include "nir_sensor/link/rfcomm_transport.hpp"
#include "serial_link/fd_transport.hpp"

namespace roboclean::nir {
namespace {

struct ManualClock : Clock {
  TimePoint t{Duration{1'000'000}};
  TimePoint now() const override { return t; }
  SteadyTime steady_now() const override { return SteadyTime{t.time_since_epoch()}; }
};

TEST(RfcommAddress, ParsesAndRejects) {
  auto a = parse_rfcomm_address("00:1a:7D:DA:71:13", 3);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->bytes[0], 0x00);
  EXPECT_EQ(a->bytes[1], 0x1a);
  EXPECT_EQ(a->bytes[5], 0x13);
  EXPECT_EQ(a->text(), "00:1A:7D:DA:71:13 channel 3");
  EXPECT_FALSE(parse_rfcomm_address("00:1A:7D:DA:71", 1));
  EXPECT_FALSE(parse_rfcomm_address("00-1A-7D-DA-71-13", 1));
  EXPECT_FALSE(parse_rfcomm_address("00:1A:7D:DA:71:1G", 1));
  auto ch = parse_rfcomm_address("00:1A:7D:DA:71:13", 31);
  ASSERT_FALSE(ch);
  EXPECT_NE(ch.error().message.find("channel 31"), std::string::npos);
}

TEST(RfcommTransport, RealSocketFailsCleanlyWithoutARadio) {
  // This machine type has no Bluetooth in the kernel (reference 2.9): socket() gives
  // EAFNOSUPPORT. On a laptop with an adapter, nobody answers at this address: Offline/Timeout.
  ManualClock clock;
  auto addr = parse_rfcomm_address("00:00:00:00:00:01", 1);
  RfcommTransport t(*addr, clock, Duration{300});
  auto r = t.open();
  ASSERT_FALSE(r);
  EXPECT_TRUE(r.error().code == Errc::Unsupported || r.error().code == Errc::Offline ||
              r.error().code == Errc::Timeout || r.error().code == Errc::Transport)
      << r.error().message;
  EXPECT_NE(r.error().message.find("rfcomm 00:00:00:00:00:01 channel 1"), std::string::npos);
  EXPECT_FALSE(t.is_open());
}

class RfcommStream : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() / "nirlink_rfcomm.sock").string();
    auto s = EmulatorServer::listen(emulator_, path_);
    ASSERT_TRUE(s) << s.error().message;
    server_ = std::move(*s);
    server_->start();
  }
  // After connect(), an RFCOMM socket is a plain stream fd: connect to the emulator instead.
  RfcommTransport::Connector connector() {
    return [this](const RfcommAddress& a, Duration) -> Result<int> {
      ++attempts_;
      if (refuse_) return fail(Errc::Offline, "rfcomm " + a.text() + ": connection refused");
      int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      std::strcpy(addr.sun_path, path_.c_str());
      if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return fail(Errc::Offline, "connect failed");
      }
      return fd;
    };
  }

  NironeEmulator emulator_{MaterialLibrary::builtin(), {}};
  std::string path_;
  std::unique_ptr<EmulatorServer> server_;
  int attempts_ = 0;
  bool refuse_ = false;
};

TEST_F(RfcommStream, PeerResetIsLostAndBackoffGrows) {
  ManualClock clock;
  auto addr = parse_rfcomm_address("00:1A:7D:DA:71:13", 1);
  auto rfcomm = std::make_unique<RfcommTransport>(*addr, clock, Duration{300}, connector());
  ReconnectingTransport link(std::move(rfcomm), clock, {.initial = Duration{1000}, .jitter = 0});
  NironeClient client(link, clock);
  auto scan = client.scan();
  ASSERT_TRUE(scan) << scan.error().message;

  server_->hang_up();  // the SPP module reset: end of stream
  refuse_ = true;
  auto lost = client.scan();
  ASSERT_FALSE(lost);
  EXPECT_EQ(lost.error().code, Errc::Transport) << lost.error().message;

  // The next call reopens at once and is refused; then 1 s, 2 s, 4 s between attempts.
  auto r1 = client.scan();
  ASSERT_FALSE(r1);
  EXPECT_EQ(r1.error().code, Errc::Offline) << r1.error().message;
  EXPECT_EQ(attempts_, 2);
  EXPECT_EQ(link.next_attempt() - clock.steady_now(), Duration{1000});
  auto fast = client.scan();  // inside the backoff: fails fast, no connect attempt
  ASSERT_FALSE(fast);
  EXPECT_EQ(fast.error().code, Errc::Offline);
  EXPECT_NE(fast.error().message.find("reconnecting in 1000 ms"), std::string::npos)
      << fast.error().message;
  EXPECT_EQ(attempts_, 2);
  clock.t += Duration{1000};
  ASSERT_FALSE(client.scan());
  EXPECT_EQ(attempts_, 3);
  EXPECT_EQ(link.next_attempt() - clock.steady_now(), Duration{2000});

  refuse_ = false;
  clock.t += Duration{2000};
  auto back = client.scan();
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(link.failures(), 0);
  EXPECT_EQ(link.session(), 2u);
}

TEST(Backoff, DoublesToTheCapWithBoundedJitter) {
  Backoff b({.initial = Duration{1000}, .max = Duration{60000}, .jitter = 0.2, .seed = 7});
  std::vector<int64_t> d;
  for (int i = 0; i < 9; ++i)
    d.push_back(b.next().count());
  for (size_t i = 0; i < d.size(); ++i) {
    double base = std::min(1000.0 * (1 << i), 60000.0);
    EXPECT_GE(d[i], 0.8 * base - 1) << i;
    EXPECT_LE(d[i], 1.2 * base + 1) << i;
  }
  b.reset();
  EXPECT_LE(b.next().count(), 1200);
}

}  // namespace
}  // namespace roboclean::nir
