// The localiser on an emulated Botvac driving tours of the bundled factory: it stays within a
// few centimetres of the truth, copes with a scan half flagged, and says it is lost when the
// robot is carried off or started from the wrong cell. The figures are a benchmark
// (roboclean bench localisation, docs/neato-serial.md); this guards them on a few seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "daemon/scenario/localisation_run.hpp"
#include "tests/support/bundled_map.hpp"

namespace roboclean::scenario {
namespace {

using testing::bundled_factory_map;

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

bool ever_lost(const LocalisationResult& r) {
  return std::find(r.lost.begin(), r.lost.end(), true) != r.lost.end();
}

TEST(Localisation, FollowsATourOfTheFactoryWithinAFewCentimetres) {
  FactoryMap map = bundled_factory_map();
  for (uint64_t seed : {1, 2}) {
    LocalisationOptions o;
    o.seed = seed;
    o.robot = RobotId(1 + seed % 3);
    auto r = run_localisation(map, o);
    ASSERT_GT(r.errors_mm.size(), 40u) << "seed " << seed;
    EXPECT_GT(r.driven_mm, 10'000) << "seed " << seed;
    EXPECT_LT(percentile(r.errors_mm, 0.95), 120.0) << "seed " << seed;
    EXPECT_LT(std::accumulate(r.errors_mm.begin(), r.errors_mm.end(), 0.0) / r.errors_mm.size(),
              60.0)
        << "seed " << seed;
    EXPECT_FALSE(ever_lost(r)) << "seed " << seed;
  }
}

TEST(Localisation, AScanWithHalfItsReadingsFlaggedStillLocalises) {
  LocalisationOptions o;
  o.before_scan = [](int32_t, sim::BotvacBody&, neato_serial::Ranges& ranges) {
    for (size_t a = 0; a < 180; ++a)
      ranges[a] = 0;  // the left half
  };
  auto r = run_localisation(bundled_factory_map(), o);
  EXPECT_LT(percentile(r.errors_mm, 0.95), 150.0);
  EXPECT_FALSE(ever_lost(r));
}

TEST(Localisation, ARobotCarriedOffIsReportedLost) {
  LocalisationOptions o;
  int32_t kidnapped_at = 20;
  o.before_scan = [&](int32_t scan, sim::BotvacBody& body, neato_serial::Ranges&) {
    if (scan != kidnapped_at) return;
    sim::Pose p = body.pose();
    // Picked up and put down 2 m away, turned round: the wheels never knew.
    for (double dx : {2000.0, -2000.0}) {
      sim::Pose q{p.x + dx, p.y, p.theta + 3.0};
      sim::BotvacBody probe = body;
      probe.place(q);
      if (!probe.bumpers().any() && probe.ray(q.theta) > 0) {
        body.place(q);
        return;
      }
    }
  };
  auto r = run_localisation(bundled_factory_map(), o);
  ASSERT_GT(r.lost.size(), size_t(kidnapped_at + 5));
  EXPECT_FALSE(std::find(r.lost.begin(), r.lost.begin() + kidnapped_at, true) !=
               r.lost.begin() + kidnapped_at)
      << "not lost before";
  EXPECT_TRUE(std::find(r.lost.begin() + kidnapped_at, r.lost.begin() + kidnapped_at + 5, true) !=
              r.lost.begin() + kidnapped_at + 5)
      << "lost within five scans of the kidnap";
}

TEST(Localisation, AWrongStartCellIsReportedLost) {
  LocalisationOptions o;
  o.start_offset_mm = 1500;  // the config names a base cell 4.5 cells off
  auto r = run_localisation(bundled_factory_map(), o);
  ASSERT_GT(r.lost.size(), 5u);
  EXPECT_TRUE(std::find(r.lost.begin(), r.lost.begin() + 5, true) != r.lost.begin() + 5);
}

}  // namespace
}  // namespace roboclean::scenario
