// SensorStation against the emulator on a real pty, with the real protocol client and the
// config/nir model: references, calibration, gates, classification, hits, and a loop that keeps
// going through lost links, junk replies and rejected scans.
#include "nir_sensor/station/sensor_station.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <functional>
#include <future>

#include "base/clock.hpp"
#include "nir_sensor/link/emulator_server.hpp"
#include "nir_sensor/link/reconnect.hpp"
#include "serial_link/fd_transport.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::nir {
namespace {

using std::chrono::milliseconds;

// Real time (the pty needs it) plus an offset a test can push forward to age the references.
struct OffsetClock final : Clock {
  SystemClock real;
  std::atomic<int64_t> offset_ms{0};
  TimePoint now() const override { return real.now() + Duration{offset_ms.load()}; }
  SteadyTime steady_now() const override { return real.steady_now(); }
};

MaterialLibrary test_library() {
  auto lib = MaterialLibrary::load_directory(ROBOCLEAN_SOURCE_DIR "/config/nir");
  EXPECT_TRUE(lib) << lib.error().message;
  lib->add_missing(MaterialLibrary::builtin());  // floor dust
  // A black cap over the window: the "nothing there / covered" case of the dark gate.
  lib->add("black_cap", {{1500, 2000}, {0.001, 0.001}});
  return std::move(*lib);
}

class Station : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = AllergenModel::load(ROBOCLEAN_SOURCE_DIR "/config/nir/allergen-model.json");
    ASSERT_TRUE(model) << model.error().message;
    model_ = std::make_shared<const AllergenModel>(std::move(*model));
    auto s = EmulatorServer::open_pty(emulator_);
    ASSERT_TRUE(s) << s.error().message;
    server_ = std::move(*s);
    server_->start();
  }

  // Over the pty by default; over a Unix socket when @p socket_path is given.
  std::unique_ptr<SensorStation> make(bool with_white = true, const std::string& socket_path = {},
                                      const std::function<void(SensorStationConfig&)>& tweak = {}) {
    SensorStationConfig c;
    c.name = "nir-7";
    c.robot = RobotId{2};
    c.detector.consecutive = 3;
    c.detector.allergens = {"peanut_flour", "wheat_flour", "milk_powder"};
    c.link.command_timeout = milliseconds(300);
    c.link.scan_margin = milliseconds(500);
    c.link.data_timeout = milliseconds(300);
    c.scan_interval = milliseconds(5);
    if (tweak) tweak(c);
    BackoffPolicy backoff;
    backoff.initial = milliseconds(5);
    backoff.max = milliseconds(20);
    std::unique_ptr<Transport> inner;
    if (socket_path.empty()) {
      inner = std::make_unique<TtyTransport>(server_->path(), clock_);
    } else {
      inner = std::make_unique<UnixSocketTransport>(socket_path, clock_);
    }
    auto transport = std::make_unique<ReconnectingTransport>(std::move(inner), clock_, backoff);
    WhiteTarget white;
    if (with_white) {
      white = [this](bool on) -> Result<void> {
        if (on && tile_away_) return fail(Errc::NotOnBase, "robot 2 is not on its base");
        emulator_.set_white_tile(on && !tile_missing_);
        return {};
      };
    }
    auto st = std::make_unique<SensorStation>(
        c, std::move(transport), clock_, model_, white,
        [this] { return zone_.load() ? std::optional<ZoneId>(zone_.load()) : std::nullopt; });
    st->on_log([this](const std::string& line) { logs_.push_back(line); });
    return st;
  }

  static EmulatorConfig emulator_config() {
    EmulatorConfig c;
    c.material = "dust";
    c.seed = 7;
    // The config/nir model's unknown-material limits come from spectra with 0.002 absorbance
    // noise; an emulated sensor at its default raw noise (0.002 of the white peak) lands beyond
    // them on every scan, 0.0005 stays well inside.
    c.noise = 0.0005;
    return c;
  }

  OffsetClock clock_;
  NironeEmulator emulator_{test_library(), emulator_config()};
  std::unique_ptr<EmulatorServer> server_;
  std::shared_ptr<const AllergenModel> model_;
  std::atomic<ZoneId> zone_{4};
  std::atomic<bool> tile_missing_{false};
  std::atomic<bool> tile_away_{false};  // the white target cannot present its tile now  // the
                                        // white target "presents" a tile that is not there
  std::vector<std::string> logs_;
};

TEST_F(Station, ReferencesThenClassifiesPeanutAndHitsAfterMPositives) {
  auto st = make();
  ASSERT_TRUE(emulator_.set_material("peanut_flour"));
  std::vector<StationHit> hits;
  st->on_hit([&](const StationHit& h) { hits.push_back(h); });

  auto first = st->step();
  ASSERT_EQ(first.kind, StepReport::Kind::Classified) << first.message;
  EXPECT_TRUE(first.referenced);
  EXPECT_FALSE(emulator_.white_tile());  // withdrawn after the white reference
  ASSERT_TRUE(first.classification);
  EXPECT_EQ(first.classification->label, "peanut_flour");
  EXPECT_FALSE(first.classification->unknown);
  EXPECT_FALSE(first.hit);
  auto second = st->step();
  EXPECT_FALSE(second.referenced);  // still fresh
  EXPECT_FALSE(second.hit);
  auto third = st->step();
  ASSERT_TRUE(third.hit) << third.message;
  EXPECT_EQ(third.hit->sensor, "nir-7");
  EXPECT_EQ(third.hit->robot, RobotId{2});
  EXPECT_EQ(third.hit->zone, ZoneId{4});
  EXPECT_EQ(third.hit->material, "peanut_flour");
  EXPECT_EQ(third.hit->scans, 3);
  ASSERT_EQ(hits.size(), 1u);
  // The run has reported; it must break before the same material hits again.
  EXPECT_FALSE(st->step().hit);
  auto c = st->counters();
  EXPECT_EQ(c.references, 1u);
  EXPECT_EQ(c.scans, 4u);
  EXPECT_EQ(c.positives, 4u);
  EXPECT_EQ(c.hits, 1u);
  EXPECT_EQ(c.errors, 0u);
}

TEST_F(Station, PlainDustNeverHits) {
  auto st = make();
  for (int i = 0; i < 6; ++i) {
    auto r = st->step();
    ASSERT_EQ(r.kind, StepReport::Kind::Classified) << r.message;
    EXPECT_FALSE(r.hit);
  }
  EXPECT_EQ(st->counters().positives, 0u);
}

TEST_F(Station, ReReferencesWhenExpiredOrOnTemperatureDrift) {
  auto st = make();
  ASSERT_TRUE(st->step().referenced);
  clock_.offset_ms += 31 * 60 * 1000;  // past the 30 min default
  EXPECT_TRUE(st->step().referenced);
  EXPECT_FALSE(st->step().referenced);
  emulator_.set_temperature(35.0);  // 3 degC above the references
  auto drifted = st->step();
  EXPECT_EQ(drifted.kind, StepReport::Kind::Rejected);
  EXPECT_NE(drifted.message.find("references taken at 32.0"), std::string::npos) << drifted.message;
  auto again = st->step();
  EXPECT_TRUE(again.referenced);
  EXPECT_EQ(again.kind, StepReport::Kind::Classified) << again.message;
  EXPECT_EQ(st->counters().references, 3u);
}

TEST_F(Station, QualityGatesRejectCoveredWindowAndHotSensor) {
  auto st = make();
  ASSERT_EQ(st->step().kind, StepReport::Kind::Classified);
  ASSERT_TRUE(emulator_.set_material("black_cap"));
  auto dark = st->step();
  EXPECT_EQ(dark.kind, StepReport::Kind::Rejected);
  EXPECT_NE(dark.message.find("too dark"), std::string::npos) << dark.message;
  ASSERT_TRUE(emulator_.set_material("dust"));
  emulator_.set_temperature(60.0);  // outside 0..50 degC: re-referencing cannot fix that
  (void)st->step();                 // rejected for drift, marks the references stale
  auto hot = st->step();
  EXPECT_EQ(hot.kind, StepReport::Kind::Rejected);
  EXPECT_NE(hot.message.find("temperature out of range"), std::string::npos) << hot.message;
  EXPECT_GE(st->counters().rejected, 3u);
}

TEST_F(Station, SurvivesJunkRepliesAndALostLink) {
  auto path =
      (std::filesystem::temp_directory_path() / ("station-" + std::to_string(::getpid()) + ".sock"))
          .string();
  auto listening = EmulatorServer::listen(emulator_, path);
  ASSERT_TRUE(listening) << listening.error().message;
  server_->stop();
  server_ = std::move(*listening);  // a socket survives a hang-up, as a re-plugged sensor does
  server_->start();
  auto st = make(true, path);
  ASSERT_EQ(st->step().kind, StepReport::Kind::Classified);
  emulator_.inject({.garbage_replies = 1});
  EXPECT_EQ(st->step().kind, StepReport::Kind::Error);
  EXPECT_EQ(st->step().kind, StepReport::Kind::Classified);
  emulator_.inject({.nan_blocks = 1});
  EXPECT_EQ(st->step().kind, StepReport::Kind::Error);
  EXPECT_EQ(st->step().kind, StepReport::Kind::Classified);

  server_->hang_up();  // the link drops; the next client connect is a new session
  bool referenced = false;
  int errors = 0;
  EXPECT_TRUE(testing::eventually(
      [&] {
        auto r = st->step();
        if (r.kind == StepReport::Kind::Error) ++errors;
        referenced = r.referenced;
        return r.kind == StepReport::Kind::Classified;
      },
      std::chrono::seconds(5)))
      << "a classified scan over the new link";
  EXPECT_GE(errors, 1);
  EXPECT_TRUE(referenced);  // a new link session may be another sensor
  EXPECT_GE(st->counters().errors, 3u);
  EXPECT_FALSE(logs_.empty());
  EXPECT_EQ(logs_.front().rfind("nir-7: ", 0), 0u);
  std::filesystem::remove(path);
}

TEST_F(Station, WithoutAWhiteTileItReportsAndKeepsTrying) {
  auto st = make(false);
  for (int i = 0; i < 3; ++i) {
    auto r = st->step();
    EXPECT_EQ(r.kind, StepReport::Kind::Error);
    EXPECT_NE(r.message.find("white reference tile"), std::string::npos) << r.message;
  }
  EXPECT_EQ(st->counters().references, 0u);
}

TEST_F(Station, LampWarmUpComesBeforeTheFirstReferenceAndScan) {
  auto st = make(true, {}, [](SensorStationConfig& c) { c.warm_up = std::chrono::minutes(2); });
  auto first = st->step();
  EXPECT_EQ(first.kind, StepReport::Kind::WarmingUp);
  EXPECT_EQ(first.message, "lamp warming up: 120 s left");
  auto c = st->counters();
  EXPECT_TRUE(c.warming_up);
  EXPECT_GT(c.warm_up_remaining, std::chrono::seconds(110));
  EXPECT_EQ(c.references, 0u);
  EXPECT_EQ(emulator_.scans(), 0u);  // the lamp is on, nothing scanned
  clock_.offset_ms += 60'000;
  EXPECT_EQ(st->step().kind, StepReport::Kind::WarmingUp);
  clock_.offset_ms += 61'000;
  auto ready = st->step();
  EXPECT_EQ(ready.kind, StepReport::Kind::Classified) << ready.message;
  EXPECT_TRUE(ready.referenced);
  EXPECT_FALSE(st->counters().warming_up);
  EXPECT_EQ(st->counters().warm_up_remaining, Duration{0});
}

TEST_F(Station, RefusesAWhiteReferenceThatLooksWrong) {
  auto st = make();
  ASSERT_TRUE(st->step().referenced);
  ASSERT_TRUE(emulator_.set_material("peanut_flour"));
  tile_missing_ = true;  // the tile is not where the white target put it: the powder is seen
  clock_.offset_ms += 31 * 60 * 1000;
  auto refused = st->step();
  EXPECT_EQ(refused.kind, StepReport::Kind::Error);
  EXPECT_NE(refused.message.find("white reference refused"), std::string::npos) << refused.message;
  EXPECT_EQ(st->counters().white_refused, 1u);
  EXPECT_EQ(st->counters().references, 1u);
  tile_missing_ = false;
  auto fixed = st->step();
  EXPECT_TRUE(fixed.referenced);
  EXPECT_EQ(fixed.kind, StepReport::Kind::Classified) << fixed.message;
  EXPECT_EQ(st->counters().references, 2u);
}

TEST_F(Station, DriftCheckAsksForNewReferencesWhenTheWhiteTileMoves) {
  auto st = make();
  ASSERT_TRUE(st->step().referenced);
  clock_.offset_ms += 6 * 60 * 1000;  // past the 5 min drift check interval
  auto steady = st->step();
  EXPECT_FALSE(steady.referenced);
  EXPECT_EQ(steady.kind, StepReport::Kind::Classified) << steady.message;
  EXPECT_EQ(st->counters().drift_checks, 1u);
  EXPECT_EQ(st->counters().drift_rereferences, 0u);
  emulator_.set_lamp_output(0.95);      // the lamp dims by 5 %, at the same temperature
  EXPECT_FALSE(st->step().referenced);  // not due yet
  clock_.offset_ms += 6 * 60 * 1000;
  auto drifted = st->step();
  EXPECT_TRUE(drifted.referenced);
  EXPECT_EQ(drifted.kind, StepReport::Kind::Classified) << drifted.message;
  auto c = st->counters();
  EXPECT_EQ(c.drift_checks, 2u);
  EXPECT_EQ(c.drift_rereferences, 1u);
  EXPECT_EQ(c.references, 2u);
  bool asked = false;
  for (const auto& l : logs_)
    asked |= l.find("new references needed") != std::string::npos;
  EXPECT_TRUE(asked);
}

Scan flat_scan(double level, double tilt = 0) {
  Scan s;
  for (int i = 0; i < 50; ++i) {
    s.raw.wavelengths_nm.push_back(1550 + 8 * i);
    s.raw.values.push_back(level * (1 + tilt * (i - 25) / 25.0) + 20 * std::sin(i / 7.0) + 50);
  }
  return s;
}

TEST(WhiteCheck, RefusesLampOffLevelJumpsAndShapeChanges) {
  WhiteCheck check;
  Scan dark = flat_scan(0);
  auto good = make_references(dark, flat_scan(1000));
  ASSERT_TRUE(good);
  EXPECT_TRUE(check_white(*good, nullptr, check));
  auto lamp_off = make_references(dark, flat_scan(5));  // barely above dark
  ASSERT_TRUE(lamp_off);
  EXPECT_NE(check_white(*lamp_off, nullptr, check).error().message.find("lamp off"),
            std::string::npos);
  auto dimmer = make_references(dark, flat_scan(900));  // -10 %: ageing, accepted
  EXPECT_TRUE(check_white(*dimmer, &*good, check));
  auto half = make_references(dark, flat_scan(500));
  EXPECT_NE(check_white(*half, &*good, check).error().message.find("50% of the previous"),
            std::string::npos);
  auto tilted = make_references(dark, flat_scan(1000, 0.2));
  EXPECT_NE(check_white(*tilted, &*good, check).error().message.find("differs in shape"),
            std::string::npos);
  auto drift = white_drift(flat_scan(1030).raw, *good);
  ASSERT_TRUE(drift);
  EXPECT_NEAR(*drift, 0.03, 1e-9);
}

TEST_F(Station, WorkerThreadDeliversHitsAndStops) {
  // Before the station, whose worker may still call on_hit when an ASSERT returns early.
  std::promise<AllergenHit> got;
  std::atomic<bool> once{false};
  auto st = make();
  ASSERT_TRUE(emulator_.set_material("wheat_flour"));
  st->on_hit([&](const StationHit& h) {
    if (!once.exchange(true)) got.set_value(h.hit);
  });
  st->start();
  EXPECT_TRUE(st->running());
  auto f = got.get_future();
  ASSERT_EQ(f.wait_for(testing::scaled(std::chrono::seconds(5))), std::future_status::ready);
  EXPECT_EQ(f.get().material, "wheat_flour");
  st->stop();
  EXPECT_FALSE(st->running());
  // Six scan intervals without a step: the worker is gone, not just paused.
  auto steps = st->counters().steps;
  EXPECT_FALSE(testing::eventually([&] { return st->counters().steps != steps; }, milliseconds(30)))
      << "a step after stop()";
}

}  // namespace
}  // namespace roboclean::nir
