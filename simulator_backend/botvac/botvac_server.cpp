#include "simulator_backend/botvac/botvac_server.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>

namespace roboclean::sim {

Result<std::unique_ptr<BotvacServer>> BotvacServer::open_pty(const FactoryMap& map,
                                                             BotvacServerOptions options) {
  if (options.robot < 1 || size_t(options.robot) > map.grid.bases().size()) {
    return fail(Errc::NotFound, fmt::format("robot {}: the map has {} bases", options.robot,
                                            map.grid.bases().size()));
  }
  auto pty = open_pty_pair();
  if (!pty) return std::unexpected(pty.error());
  auto server = std::unique_ptr<BotvacServer>(new BotvacServer(map, options, *pty));
  server->thread_ = std::thread([s = server.get()] { s->serve(); });
  return server;
}

std::string BotvacServer::serial_mac_of(RobotId robot) {
  return fmt::format("40bd32{:06x}", robot);
}

namespace {
BotvacIdentity identity_of(const BotvacServerOptions& o) {
  BotvacIdentity id = o.identity;
  if (id.serial_mac.empty()) id.serial_mac = BotvacServer::serial_mac_of(o.robot);
  return id;
}
}  // namespace

BotvacServer::BotvacServer(const FactoryMap& map, BotvacServerOptions options, PtyPair pty)
    : map_(map),
      options_(options),
      body_(map_.grid, map_.grid.bases()[size_t(options.robot - 1)], options.body),
      console_(body_, identity_of(options), options.clean_times),
      pty_(pty),
      last_(std::chrono::steady_clock::now()) {}

BotvacServer::~BotvacServer() {
  unplug();
}

void BotvacServer::unplug() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  close_pty_pair(pty_);
}

Result<void> BotvacServer::replug() {
  unplug();
  auto pty = open_pty_pair();
  if (!pty) return std::unexpected(pty.error());
  pty_ = *pty;
  stop_ = false;
  thread_ = std::thread([this] { serve(); });
  return {};
}

void BotvacServer::with_robot(const std::function<void(BotvacBody&, BotvacConsole&)>& f) {
  std::lock_guard lock(mutex_);
  catch_up();
  f(body_, console_);
}

// Runs the physics up to now (the caller holds the mutex).
void BotvacServer::catch_up() {
  auto now = std::chrono::steady_clock::now();
  auto real = std::chrono::duration_cast<std::chrono::microseconds>(now - last_);
  last_ = now;
  console_.advance(Duration(int64_t(double(real.count()) * options_.time_scale / 1000.0)));
}

void BotvacServer::serve() {
  std::string pending;
  while (!stop_) {
    pollfd p{pty_.master, POLLIN, 0};
    int ready = ::poll(&p, 1, 10);
    {
      std::lock_guard lock(mutex_);
      catch_up();
    }
    if (ready <= 0 || (p.revents & POLLIN) == 0) continue;
    char buf[512];
    ssize_t n = ::read(pty_.master, buf, sizeof buf);
    if (n <= 0) continue;  // EIO while no client has the slave open
    pending.append(buf, size_t(n));
    if (pending.size() > 4096) pending.clear();  // no line ends: noise, not commands
    for (size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
      std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      std::string reply;
      {
        std::lock_guard lock(mutex_);
        catch_up();
        reply = console_.answer(line);
      }
      if (line.size() >= 10 && line.compare(0, 10, "GetLDSScan") == 0) {
        std::this_thread::sleep_for(options_.scan_time);  // the scan's transfer time
      }
      (void)write_all(pty_.master, reply);
    }
  }
}

}  // namespace roboclean::sim
