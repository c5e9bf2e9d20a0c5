// What the fleet recorder keeps of the auctions: every award and every re-auction that moved a
// task goes to the event log and the event stream; a re-auction that left the task where it
// was only to the metrics (recontracting holds one per held task, per round).
#include "daemon/service/fleet_recorder.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "base/virtual_executor.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/metrics.hpp"
#include "daemon/store/store.hpp"

namespace roboclean::service {
namespace {

struct FleetRecorderAuctions : ::testing::Test {
  VirtualExecutor executor;
  std::unique_ptr<store::Store> store = store::make_memory_store();
  api::EventHub hub;
  api::Metrics metrics;
  FleetRecorder recorder{executor, *store, hub, metrics};
};

TEST_F(FleetRecorderAuctions, AReauctionThatMovedNothingIsNeitherLoggedNorStreamed) {
  auto stream = hub.subscribe();
  auto auction = [](uint64_t id, RobotId winner, std::optional<RobotId> held_by,
                    std::optional<TaskId> exchanged_for = std::nullopt) {
    AuctionRecord a;
    a.id = id;
    a.task = 7;
    a.manager = 1;
    a.winner = winner;
    a.held_by = held_by;
    a.exchanged_for = exchanged_for;
    return a;
  };
  AuctionRecord award = auction(1, 2, std::nullopt);
  AuctionRecord kept = auction(2, 2, 2);
  AuctionRecord moved = auction(3, 3, 2);
  AuctionRecord swapped = auction(4, 1, 3, 8);
  for (const AuctionRecord* a : {&award, &kept, &moved, &swapped})
    recorder.on_auction_closed(*a);
  auto logged = store->events(0, 100);
  ASSERT_TRUE(logged) << logged.error().message;
  std::vector<int> ids;
  for (const auto& e : *logged) {
    EXPECT_EQ(e.kind, "auction");
    ids.push_back(nlohmann::json::parse(e.data)["id"].get<int>());
  }
  EXPECT_EQ(ids, (std::vector<int>{1, 3, 4}));
  ASSERT_EQ(logged->size(), 3U);
  EXPECT_EQ(nlohmann::json::parse(logged->at(2).data)["exchanged_for"], 8);
  int streamed = 0;
  while (auto e = stream->next(Duration(0)))
    streamed += e->find("event: auction") != std::string::npos ? 1 : 0;
  EXPECT_EQ(streamed, 3);
}

// With a thousand robots an auction's bids are some 30 KB: the log and the stream keep the
// decision, the counts and the lowest eight, lowest first; GET /api/v1/auctions has them all.
TEST_F(FleetRecorderAuctions, AnAuctionIsLoggedWithItsLowestBidsAndTheCounts) {
  AuctionRecord a;
  a.id = 1;
  a.task = 7;
  a.manager = 1;
  for (RobotId r = 1; r <= 20; ++r) {
    a.bids.push_back({r, r % 4 == 0 ? std::nullopt : std::optional<double>(100.0 - r)});
  }
  a.winner = 19;
  recorder.on_auction_closed(a);
  auto logged = store->events(0, 10);
  ASSERT_TRUE(logged && logged->size() == 1U);
  auto j = nlohmann::json::parse(logged->front().data);
  EXPECT_EQ(j["proposed"], 15);
  EXPECT_EQ(j["refused"], 5);
  EXPECT_EQ(j["winner"], 19);
  std::vector<int> robots;
  for (const auto& b : j["bids"])
    robots.push_back(b["robot"].get<int>());
  EXPECT_EQ(robots, (std::vector<int>{19, 18, 17, 15, 14, 13, 11, 10}));
  EXPECT_EQ(api::to_json(a)["bids"].size(), 20U);  // the API's auction log keeps every bid
}

}  // namespace
}  // namespace roboclean::service
