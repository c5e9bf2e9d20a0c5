// CurlTransport over loopback HTTPS at its edges: size limits on replies, and which failures
// count as "never sent" (so a command may go again) and which may have reached the server.
#include "neato_client/curl_transport.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "simulator_backend/neato_server/https_server.hpp"
#include "simulator_backend/neato_server/tls_certs.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::neato {
namespace {

using roboclean::testing::scaled;

// How long /hang takes; the client's limit is half of it, so both scale and the ratio holds.
Duration hang_time() {
  return scaled(Duration{3000});
}

class CurlEdgesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto tls = sim::make_tls_material({"127.0.0.1"});
    ASSERT_TRUE(tls);
    dir = ::testing::TempDir() + "/curl-edges-" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    ASSERT_TRUE(sim::write_tls_files(dir, *tls));
    auto s = sim::HttpsServer::create(tls->cert_pem, tls->key_pem);
    ASSERT_TRUE(s);
    server = std::move(*s);
    auto& http = server->http();
    http.Get("/big", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(std::string((size_t{1} << 20) + 1, 'x'), "application/json");
    });
    http.Get("/fits", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(std::string(size_t{1} << 20, 'x'), "application/json");
    });
    http.Get("/endless", [](const httplib::Request&, httplib::Response& res) {
      // Chunked, no length: only the running count can stop it (2 MiB in 64 KiB chunks).
      res.set_chunked_content_provider("text/plain", [](size_t offset, httplib::DataSink& sink) {
        static const std::string block(64 << 10, 'y');
        if (offset >= (size_t{2} << 20)) {
          sink.done();
          return true;
        }
        return sink.write(block.data(), block.size());
      });
    });
    http.Get("/headers", [](const httplib::Request&, httplib::Response& res) {
      for (int i = 0; i < 200; ++i)
        res.set_header("X-Filler-" + std::to_string(i), std::string(1000, 'h'));
      res.set_content("{}", "application/json");
    });
    http.Post("/hang", [](const httplib::Request&, httplib::Response& res) {
      std::this_thread::sleep_for(hang_time());
      res.set_content("{}", "application/json");
    });
    http.Post("/drop", [](const httplib::Request&, httplib::Response& res) {
      res.set_content_provider(64, "application/json",
                               [](size_t, size_t, httplib::DataSink&) { return false; });
    });
    ASSERT_TRUE(server->start());
    options.ca_file = dir + "/ca.pem";
    options.timeouts = {scaled(Duration{2000}), scaled(Duration{3000}), 1, scaled(Duration{1000})};
  }
  void TearDown() override {
    transport.reset();
    if (server) server->stop();
  }
  CurlTransport& curl() {
    if (!transport) transport = std::make_unique<CurlTransport>(options);
    return *transport;
  }
  HttpRequest get(const std::string& path) {
    return {"GET", server->base_url() + path + "?token=s3cr3t", {}, "", "t"};
  }

  std::string dir;
  std::unique_ptr<sim::HttpsServer> server;
  CurlOptions options;
  std::unique_ptr<CurlTransport> transport;
};

TEST_F(CurlEdgesTest, RepliesBeyondTheLimitsAreCutOffWithAClearError) {
  auto fits = curl().perform(get("/fits"));
  ASSERT_TRUE(fits) << fits.error().message;
  EXPECT_EQ(fits->body.size(), size_t{1} << 20);
  for (const char* path : {"/big", "/endless"}) {
    auto e = curl().exchange(get(path));
    ASSERT_FALSE(e.result) << path;
    EXPECT_EQ(e.result.error().code, Errc::Protocol) << path;
    const std::string& m = e.result.error().message;
    EXPECT_NE(m.find(std::string("GET ") + path), std::string::npos) << m;
    EXPECT_NE(m.find("1048576 bytes"), std::string::npos) << m;
    EXPECT_EQ(m.find("s3cr3t"), std::string::npos) << "the query must not reach errors: " << m;
    EXPECT_TRUE(e.sent);
  }
  auto h = curl().perform(get("/headers"));
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, Errc::Protocol);
  EXPECT_NE(h.error().message.find("headers over"), std::string::npos) << h.error().message;
  // The channel still works afterwards.
  EXPECT_TRUE(curl().perform(get("/fits")));
}

TEST_F(CurlEdgesTest, RefusedConnectionIsNotSentButTimeoutsAndDropsMayBe) {
  // A port that was free a moment ago: nothing listens there.
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  ::close(fd);
  auto refused =
      curl().exchange({"POST", "https://127.0.0.1:" + std::to_string(port) + "/x", {}, "{}", "r"});
  ASSERT_FALSE(refused.result);
  EXPECT_FALSE(refused.sent) << refused.result.error().message;

  // The server takes 3 s; 1.5 s leaves the TLS handshake time to finish even under TSan, so the
  // request is surely sent before the timeout (both scaled).
  options.timeouts.total = hang_time() / 2;
  transport.reset();
  auto hang = curl().exchange({"POST", server->base_url() + "/hang", {}, "{}", "t"});
  ASSERT_FALSE(hang.result);
  EXPECT_EQ(hang.result.error().code, Errc::Timeout);
  EXPECT_TRUE(hang.sent);

  auto dropped = curl().exchange({"POST", server->base_url() + "/drop", {}, "{}", "t"});
  ASSERT_FALSE(dropped.result);
  EXPECT_TRUE(dropped.sent) << dropped.result.error().message;
}

}  // namespace
}  // namespace roboclean::neato
