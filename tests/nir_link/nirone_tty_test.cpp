// The NIRONE protocol client over a real pty, against the emulator.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "base/clock.hpp"
#include "nir_sensor/link/emulator_server.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "serial_link/fd_transport.hpp"

namespace roboclean::nir {
namespace {

class TtyProtocol : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = EmulatorServer::open_pty(emulator_);
    ASSERT_TRUE(s) << s.error().message;
    server_ = std::move(*s);
    server_->start();
    transport_ = std::make_unique<TtyTransport>(server_->path(), clock_);
    NironeConfig c;
    c.command_timeout = Duration{300};
    c.scan_margin = Duration{500};
    c.data_timeout = Duration{300};
    client_ = std::make_unique<NironeClient>(*transport_, clock_, c);
  }

  static EmulatorConfig emulator_config() {
    EmulatorConfig c;
    c.noise = 0.0;
    c.material = "peanut_flour";
    return c;
  }

  SystemClock clock_;
  NironeEmulator emulator_{MaterialLibrary::builtin(), emulator_config()};
  std::unique_ptr<EmulatorServer> server_;
  std::unique_ptr<TtyTransport> transport_;
  std::unique_ptr<NironeClient> client_;
};

TEST_F(TtyProtocol, IdentifiesAndScans) {
  ASSERT_TRUE(client_->connect());
  const auto& id = *client_->identity();
  EXPECT_EQ(id.serial, "EMU-0001");
  EXPECT_EQ(id.min_nm, 1550.0);
  EXPECT_EQ(id.max_nm, 1950.0);
  ASSERT_EQ(client_->wavelengths().size(), 201u);
  EXPECT_DOUBLE_EQ(client_->wavelengths()[1], 1552.0);

  auto bright = client_->scan(true);
  ASSERT_TRUE(bright) << bright.error().message;
  auto dark = client_->scan(false);
  ASSERT_TRUE(dark) << dark.error().message;
  ASSERT_EQ(bright->values.size(), 201u);
  ASSERT_TRUE(bright->temperature_c);
  EXPECT_DOUBLE_EQ(*bright->temperature_c, 32.0);
  // Lamp at 60 %: (S - D) / (0.6 * white) recovers the material's reflectance at each point.
  auto lib = MaterialLibrary::builtin();
  for (size_t i = 0; i < 201; i += 20) {
    double nm = bright->wavelengths_nm[i];
    double u = (nm - 1720.0) / 260.0;
    double white = 0.6 * (0.85 - 0.35 * u * u);
    EXPECT_NEAR((bright->values[i] - dark->values[i]) / white, lib.reflectance("peanut_flour", nm),
                1e-5)
        << nm;
  }
  EXPECT_EQ(emulator_.scans(), 2u);
}

TEST_F(TtyProtocol, VectorIsSentOncePerConnection) {
  ASSERT_TRUE(client_->connect());
  uint64_t after_configure = server_->bytes_in();
  ASSERT_TRUE(client_->scan());
  ASSERT_TRUE(client_->scan());
  // Two scans: LI, XM, Xm, St (the lamp only once) - far less than 201 W commands.
  EXPECT_LT(server_->bytes_in() - after_configure, 80u);
  transport_->close();  // a new session must re-send everything
  ASSERT_TRUE(client_->scan());
  EXPECT_GT(server_->bytes_in() - after_configure, 201u * 8);
}

TEST_F(TtyProtocol, MaterialChangesAtRunTime) {
  ASSERT_TRUE(client_->connect());
  auto a = client_->scan();
  ASSERT_TRUE(emulator_.set_material("wheat_flour"));
  EXPECT_FALSE(emulator_.set_material("no_such_powder"));
  auto b = client_->scan();
  ASSERT_TRUE(a && b);
  size_t i1725 = (1725 - 1550) / 2;  // peanut's fat band is much deeper than wheat's
  EXPECT_LT(a->values[i1725] + 0.02f, b->values[i1725]);
}

TEST_F(TtyProtocol, ShortBlockIsAnErrorThenResyncs) {
  ASSERT_TRUE(client_->connect());
  emulator_.inject({.short_blocks = 1});
  auto bad = client_->scan();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, Errc::Timeout);
  EXPECT_NE(bad.error().message.find("short data block"), std::string::npos) << bad.error().message;
  auto good = client_->scan();
  ASSERT_TRUE(good) << good.error().message;
  EXPECT_EQ(good->values.size(), 201u);
  EXPECT_GE(client_->resyncs(), 1u);
}

TEST_F(TtyProtocol, GarbageAndNanAreProtocolErrors) {
  ASSERT_TRUE(client_->connect());
  emulator_.inject({.garbage_replies = 1});
  auto bad = client_->temperature();
  ASSERT_FALSE(bad);
  emulator_.inject({.nan_blocks = 1});
  auto nan = client_->scan();
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().code, Errc::Protocol);
  EXPECT_NE(nan.error().message.find("not finite"), std::string::npos);
  auto good = client_->scan();
  ASSERT_TRUE(good) << good.error().message;
}

TEST_F(TtyProtocol, StrayLineFeedBeforeTheBlockIsDrained) {
  ASSERT_TRUE(client_->connect());
  emulator_.inject({.stray_lf = 3});
  for (int i = 0; i < 3; ++i) {
    auto s = client_->scan();
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_GT(s->values[0], 0.1f);  // aligned floats, not a shifted byte soup
    EXPECT_LT(s->values[0], 1.0f);
  }
}

TEST_F(TtyProtocol, SilentSensorTimesOutAndIsReopened) {
  ASSERT_TRUE(client_->connect());
  uint64_t session = transport_->session();
  emulator_.inject({.drop_replies = 2});
  auto t0 = clock_.now();
  auto first = client_->temperature();
  ASSERT_FALSE(first);
  EXPECT_EQ(first.error().code, Errc::Timeout);
  auto second = client_->temperature();
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("stale"), std::string::npos) << second.error().message;
  EXPECT_LT(clock_.now() - t0, Duration{2000});  // bounded by the per-command timeouts
  auto scan = client_->scan();
  ASSERT_TRUE(scan) << scan.error().message;
  EXPECT_EQ(transport_->session(), session + 1);
}

TEST_F(TtyProtocol, UnknownCommandIsRefused) {
  auto r = client_->command("Qz", Duration{300});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
}

TEST_F(TtyProtocol, UnpluggedDeviceIsLostThenNotFound) {
  ASSERT_TRUE(client_->connect());
  server_->hang_up();
  auto r = client_->scan();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Transport) << r.error().message;
  EXPECT_FALSE(transport_->is_open());
  auto again = client_->connect();
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, Errc::NotFound) << again.error().message;
}

TEST(TtyTransport, RegularFileIsNotATerminal) {
  SystemClock clock;
  auto path = std::filesystem::temp_directory_path() / "nirlink_not_a_tty";
  std::ofstream(path) << "x";
  TtyTransport t(path.string(), clock);
  auto r = t.open();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Invalid);
  std::filesystem::remove(path);
}

TEST(UnixSocket, ProtocolOverTheListeningEmulator) {
  SystemClock clock;
  NironeEmulator emulator(MaterialLibrary::builtin(), {});
  auto path = (std::filesystem::temp_directory_path() / "nirlink_emu.sock").string();
  auto server = EmulatorServer::listen(emulator, path);
  ASSERT_TRUE(server) << server.error().message;
  (*server)->start();
  UnixSocketTransport t(path, clock);
  NironeClient client(t, clock);
  auto s = client.scan();
  ASSERT_TRUE(s) << s.error().message;
  (*server)->hang_up();
  auto lost = client.scan();
  ASSERT_FALSE(lost);
  EXPECT_EQ(lost.error().code, Errc::Transport);
  auto back = client.scan();  // the server accepts again: a new session, reconfigured
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(t.session(), 2u);
}

}  // namespace
}  // namespace roboclean::nir

namespace roboclean::nir {
namespace {

TEST(MaterialLibrary, LoadsAbsorbanceCsvAndNamesBadCells) {
  auto dir = std::filesystem::temp_directory_path() / "nirlink_lib";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "materials.csv") << "label,1550,1560\npeanut_flour,0.5,1.0\n"
                                          "peanut_flour,0.5,1.0\nsugar,0,0\n";
  auto lib = MaterialLibrary::load_directory(dir.string());
  ASSERT_TRUE(lib) << lib.error().message;
  EXPECT_NEAR(lib->reflectance("peanut_flour", 1550), std::pow(10.0, -0.5), 1e-12);
  EXPECT_NEAR(lib->reflectance("peanut_flour", 1555), (std::pow(10.0, -0.5) + 0.1) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(lib->reflectance("sugar", 1900), 1.0);
  std::ofstream(dir / "materials.csv") << "label,1550,1560\nsugar,0,x\n";
  auto bad = MaterialLibrary::load_directory(dir.string());
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("materials.csv:2:9: 'x'"), std::string::npos)
      << bad.error().message;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace roboclean::nir
