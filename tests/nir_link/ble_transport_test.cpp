// The BLE UART transport and the NIRONE protocol against a fake bluetoothd on a private bus.
#include "nir_sensor/link/ble_transport.hpp"

#include <gtest/gtest.h>

#include <array>

#include "base/clock.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "nir_sensor/link/reconnect.hpp"
#include "tests/nir_link/fake_bluez.hpp"
#include "tests/nir_link/private_bus.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::nir {
namespace {

using testing::FakeBluez;
using testing::FakeBluezOptions;

testing::PrivateBus& bus() {
  static testing::PrivateBus b;  // one dbus-daemon for the whole binary
  return b;
}

struct ManualClock : Clock {
  TimePoint t{Duration{1'000'000}};
  TimePoint now() const override { return t; }
  SteadyTime steady_now() const override { return SteadyTime{t.time_since_epoch()}; }
};

class Ble : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(bus().address().empty()) << "dbus-daemon did not start"; }

  BleConfig config() {
    BleConfig c;
    c.device_address = "c0:ff:ee:00:00:01";  // BlueZ spells it upper case; either works
    c.bus_address = bus().address();
    c.connect_timeout = Duration{2000};
    c.call_timeout = Duration{1000};
    return c;
  }
  static NironeConfig protocol() {
    NironeConfig c;
    c.points = 41;  // 41 W round trips keep each connect quick
    c.command_timeout = Duration{400};
    c.scan_margin = Duration{600};
    c.data_timeout = Duration{600};
    return c;
  }

  SystemClock clock_;
  NironeEmulator emulator_{MaterialLibrary::builtin(), {.material = "peanut_flour", .noise = 0}};
};

TEST_F(Ble, ScansThroughTheGattBridge) {
  FakeBluez fake(bus().address(), emulator_);
  BleUartTransport ble(config(), clock_);
  NironeClient client(ble, clock_, protocol());
  auto s = client.scan();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->values.size(), 41u);  // 164 bytes, reassembled from 20-byte notifications
  EXPECT_GT(s->values[0], 0.2f);
  EXPECT_EQ(ble.chunk_size(), 20u);
  // A 46-byte command goes out as 20 + 20 + 6 and its refusal comes back whole.
  auto refused = client.command("Q" + std::string(44, 'x'), Duration{400});
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, Errc::Rejected) << refused.error().message;
  EXPECT_NE(refused.error().message.find("unknown command"), std::string::npos);
  EXPECT_EQ(fake.largest_write(), 20u);
  EXPECT_EQ(fake.start_notify_calls(), 1);
  EXPECT_EQ(client.identity()->serial, "EMU-0001");
}

TEST_F(Ble, WaitsForCharacteristicsAppearingAfterServicesResolved) {
  FakeBluez fake(bus().address(), emulator_, {.gatt_delay = Duration{150}});
  BleUartTransport ble(config(), clock_);
  auto t0 = clock_.now();
  auto o = ble.open();
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_GE(clock_.now() - t0, Duration{140});
  NironeClient client(ble, clock_, protocol());
  EXPECT_TRUE(client.scan());
}

TEST_F(Ble, ConnectAbortIsRetried) {
  FakeBluez fake(bus().address(), emulator_);
  fake.fail_next_connects(2, "org.bluez.Error.Failed", "le-connection-abort-by-local");
  BleUartTransport ble(config(), clock_);
  auto o = ble.open();
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(fake.connect_calls(), 3);
}

TEST_F(Ble, PersistentConnectFailureIsReportedVerbatimAndBacksOff) {
  FakeBluez fake(bus().address(), emulator_);
  fake.fail_next_connects(6, "org.bluez.Error.Failed", "le-connection-abort-by-local");
  ManualClock backoff_clock;
  ReconnectingTransport link(std::make_unique<BleUartTransport>(config(), clock_), backoff_clock,
                             {.initial = Duration{1000}, .jitter = 0});
  auto o = link.open();
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message.find("org.bluez.Error.Failed: le-connection-abort-by-local"),
            std::string::npos)
      << o.error().message;
  EXPECT_EQ(fake.connect_calls(), 3);
  EXPECT_FALSE(link.open());  // within the backoff: no new Connect
  EXPECT_EQ(fake.connect_calls(), 3);
  backoff_clock.t += Duration{1000};
  ASSERT_FALSE(link.open());  // three more aborts
  EXPECT_EQ(fake.connect_calls(), 6);
  EXPECT_EQ(link.next_attempt() - backoff_clock.steady_now(), Duration{2000});
  backoff_clock.t += Duration{2000};
  auto ok = link.open();
  EXPECT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(fake.connect_calls(), 7);
}

TEST_F(Ble, OtherConnectErrorsAreNotRetried) {
  FakeBluez fake(bus().address(), emulator_);
  fake.fail_next_connects(1, "org.bluez.Error.NotReady", "Resource Not Ready");
  BleUartTransport ble(config(), clock_);
  auto o = ble.open();
  ASSERT_FALSE(o);
  EXPECT_EQ(fake.connect_calls(), 1);
  EXPECT_NE(o.error().message.find("org.bluez.Error.NotReady"), std::string::npos);
}

TEST_F(Ble, DeviceVanishes) {
  FakeBluez fake(bus().address(), emulator_);
  BleUartTransport ble(config(), clock_);
  NironeClient client(ble, clock_, protocol());
  ASSERT_TRUE(client.scan());
  fake.remove_device();
  // Either the InterfacesRemoved signal closes the link first, or the next command sees it.
  auto r = client.scan();
  ASSERT_FALSE(r);
  EXPECT_TRUE(r.error().code == Errc::Transport || r.error().code == Errc::NotFound)
      << r.error().message;
  EXPECT_FALSE(ble.is_open());
  auto again = ble.open();
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, Errc::NotFound) << again.error().message;
}

TEST_F(Ble, RemovedDeviceIsNoticedWithoutTraffic) {
  FakeBluez fake(bus().address(), emulator_);
  BleUartTransport ble(config(), clock_);
  ASSERT_TRUE(ble.open());
  fake.remove_device();
  std::array<uint8_t, 8> buf{};
  auto r = ble.read(buf, clock_.steady_now() + Duration{2000});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Transport);
  EXPECT_NE(r.error().message.find("was removed"), std::string::npos) << r.error().message;
}

TEST_F(Ble, LinkLossIsNoticedAndReconnected) {
  FakeBluez fake(bus().address(), emulator_);
  BleUartTransport ble(config(), clock_);
  NironeClient client(ble, clock_, protocol());
  ASSERT_TRUE(client.scan());
  fake.link_lost();  // the transport hears of it on its D-Bus thread
  EXPECT_TRUE(testing::eventually([&] { return !ble.is_open(); }, std::chrono::seconds(2)))
      << "the transport noticed the lost link";
  auto s = client.scan();  // reopens: Connect, StartNotify, the vector again
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(fake.connect_calls(), 2);
  EXPECT_EQ(fake.start_notify_calls(), 2);
  EXPECT_EQ(ble.session(), 2u);
}

TEST_F(Ble, SilentNotificationsLeadToAFreshSubscription) {
  FakeBluez fake(bus().address(), emulator_);
  BleUartTransport ble(config(), clock_);
  NironeClient client(ble, clock_, protocol());
  ASSERT_TRUE(client.scan());
  fake.drop_notify_session();
  EXPECT_FALSE(client.temperature());
  auto stale = client.temperature();
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.error().message.find("stale"), std::string::npos) << stale.error().message;
  auto s = client.scan();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(fake.start_notify_calls(), 2);
}

TEST_F(Ble, BluetoothdRestart) {
  auto fake = std::make_unique<FakeBluez>(bus().address(), emulator_);
  BleUartTransport ble(config(), clock_);
  NironeClient client(ble, clock_, protocol());
  ASSERT_TRUE(client.scan());
  fake.reset();  // org.bluez loses its owner
  std::array<uint8_t, 8> buf{};
  auto r = ble.read(buf, clock_.steady_now() + Duration{2000});  // woken by NameOwnerChanged
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Transport) << r.error().message;
  EXPECT_NE(r.error().message.find("bluetoothd left the bus"), std::string::npos)
      << r.error().message;
  auto down = ble.open();
  ASSERT_FALSE(down);
  EXPECT_NE(down.error().message.find("not running"), std::string::npos) << down.error().message;
  fake = std::make_unique<FakeBluez>(bus().address(), emulator_);  // it comes back
  auto s = client.scan();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(fake->start_notify_calls(), 1);
}

}  // namespace
}  // namespace roboclean::nir
