#include "agents/in_flight.hpp"

#include <gtest/gtest.h>

#include "base/virtual_executor.hpp"

namespace roboclean {
namespace {

using std::chrono::seconds;

TEST(InFlight, DrainWaitsForTheLastAnswer) {
  VirtualExecutor ex;
  InFlight in_flight(ex);
  std::function<void(int)> a = in_flight.track(std::function<void(int)>([](int) {}));
  std::function<void(int)> b = in_flight.track(std::function<void(int)>([](int) {}));
  bool stopped = false;
  in_flight.drain(seconds(5), [&] { stopped = true; });
  a(1);
  EXPECT_FALSE(stopped) << "one answer is still due";
  b(2);
  EXPECT_TRUE(stopped);
  ex.run_for(seconds(10));  // the grace timer was cancelled: no second call
  EXPECT_TRUE(stopped);
}

TEST(InFlight, DrainGivesUpAfterTheGrace) {
  VirtualExecutor ex;
  InFlight in_flight(ex);
  auto lost = in_flight.track(std::function<void()>([] {}));  // never answered
  int stopped = 0;
  in_flight.drain(seconds(5), [&] { ++stopped; });
  ex.run_for(seconds(4));
  EXPECT_EQ(stopped, 0);
  ex.run_for(seconds(1));
  EXPECT_EQ(stopped, 1);
  lost();  // a late answer after the grace does not stop twice
  EXPECT_EQ(stopped, 1);
}

TEST(InFlight, DrainWithNothingInFlightStopsAtOnce) {
  VirtualExecutor ex;
  InFlight in_flight(ex);
  bool stopped = false;
  in_flight.drain(seconds(5), [&] { stopped = true; });
  EXPECT_TRUE(stopped);
}

}  // namespace
}  // namespace roboclean
