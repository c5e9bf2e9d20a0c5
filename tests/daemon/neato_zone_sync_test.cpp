// A zone changed through the API reaches the robots: robocleand on the Neato backend against
// `roboclean sim serve`; after PUT /api/v1/zones/60 the boundary RoboClean made for zone 60 on
// the robot that cleaned it holds the new rectangle in the cloud's stored boundaries, in place and
// renamed.
#include <curl/curl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "daemon/config/config_load.hpp"
#include "daemon/service/wiring.hpp"
#include "neato_client/curl_transport.hpp"
#include "neato_client/neato_client.hpp"
#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/sim_serve.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace roboclean;
using namespace roboclean::testing;
using namespace std::chrono_literals;

TEST(NeatoZoneSync, AChangedRectangleIsSeenInTheCloudsStoredBoundaries) {
  curl_global_init(CURL_GLOBAL_DEFAULT);
  TempDir dir;
  SimServe cloud(dir);
  json creds = cloud.wait_ready();
  ASSERT_TRUE(creds.contains("beehive_url")) << cloud.output();
  std::vector<std::string> serials;
  const std::string config_path = dir.write(
      "roboclean.toml",
      cloud.neato_config(creds, serials) +
          "[fleet]\npoll_interval = \"200ms\"\n[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
          (dir / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir / "state") +
          "\"\nlogs_dir = \"" + (dir / "logs") + "\"\n");
  DaemonProcess daemon(config_path, dir.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  auto api = [&] { return unix_client(dir / "api.sock"); };
  std::ifstream token_file(dir / "state/api-token");
  std::string token;
  token_file >> token;
  const httplib::Headers auth = {{"Authorization", "Bearer " + token}};

  // A clean of zone 60 makes its boundary on the robot that wins it.
  auto t = api()->Post("/api/v1/tasks", auth, R"({"zone": 60, "priority": 0})", "application/json");
  ASSERT_TRUE(t && t->status == 201) << (t ? t->body : "no reply");
  const std::string task_path = "/api/v1/tasks/" + json::parse(t->body)["id"].dump();
  RobotId robot = 0;
  ASSERT_TRUE(eventually(
      [&] {
        auto r = api()->Get(task_path);
        json j = r ? json::parse(r->body, nullptr, false) : json();
        if (!j.is_object() || j.value("state", "") != "done") return false;
        robot = j["robot"].get<RobotId>();
        return true;
      },
      30s))
      << daemon.output();

  auto put = api()->Put("/api/v1/zones/60", auth, R"({"name": "Base apron", "rect": [4, 6, 7, 9]})",
                        "application/json");
  ASSERT_TRUE(put && put->status == 200) << (put ? put->body : "no reply");

  // Read the cloud as the daemon does: the same config, our own client.
  config::LoadOptions o;
  o.path = config_path;
  auto loaded = config::load_config(o);
  ASSERT_TRUE(loaded) << loaded.error().message;
  neato::NeatoBackendConfig nc = service::neato_config(*loaded);
  neato::CurlTransport curl(neato::curl_options(nc));
  neato::NeatoClient client(nc, curl, neato::Environment::system());
  ASSERT_TRUE(client.discover());
  auto maps = client.persistent_maps(robot);
  ASSERT_TRUE(maps && !maps->empty());
  const Zone changed{60, "Base apron", {}, {4, 6, 7, 9}};
  const json want = neato::zone_boundary(changed, loaded->factory_map->grid);
  json seen;
  EXPECT_TRUE(eventually(
      [&] {
        auto list = client.get_map_boundaries(robot, maps->front().id);
        if (!list) return false;
        seen = *list;
        int ours = 0;
        bool fits = false;
        for (const auto& b : *list) {
          if (!neato::is_zone_boundary_name(b.value("name", ""), 60)) continue;
          ++ours;
          fits = b["name"] == "RoboClean 60 Base apron" && b["vertices"] == want["vertices"];
        }
        return ours == 1 && fits;
      },
      10s))
      << seen.dump(2) << "\n"
      << daemon.output();
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();
  curl_global_cleanup();
}

}  // namespace
