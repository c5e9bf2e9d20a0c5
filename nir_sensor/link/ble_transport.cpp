#include "nir_sensor/link/ble_transport.hpp"

#include <fmt/format.h>
#include <sdbus-c++/sdbus-c++.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <thread>
#include <vector>

#include "serial_link/poll_timeout.hpp"

namespace roboclean::nir {
namespace {

constexpr const char* kBluez = "org.bluez";
constexpr const char* kDevice = "org.bluez.Device1";
constexpr const char* kService = "org.bluez.GattService1";
constexpr const char* kChar = "org.bluez.GattCharacteristic1";
constexpr const char* kProps = "org.freedesktop.DBus.Properties";
constexpr const char* kObjMgr = "org.freedesktop.DBus.ObjectManager";

using Props = std::map<std::string, sdbus::Variant>;
using Managed = std::map<sdbus::ObjectPath, std::map<std::string, Props>>;

std::string lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

template <class T>
T prop(const Props& p, const std::string& name, T fallback) {
  auto it = p.find(name);
  if (it == p.end()) return fallback;
  try {
    return it->second.get<T>();
  } catch (const sdbus::Error&) {
    return fallback;
  }
}

std::string describe_error(const sdbus::Error& e) {
  return e.getName() + ": " + e.getMessage();
}

bool retryable_connect_error(const sdbus::Error& e) {
  // Reference 2.7: aborted LE connections and overlapping attempts usually work on retry.
  return e.getName() == "org.bluez.Error.InProgress" ||
         (e.getName() == "org.bluez.Error.Failed" &&
          e.getMessage().find("le-connection-abort-by-local") != std::string::npos);
}

bool no_bluez(const sdbus::Error& e) {
  return e.getName() == "org.freedesktop.DBus.Error.ServiceUnknown" ||
         e.getName() == "org.freedesktop.DBus.Error.NameHasNoOwner";
}

}  // namespace

struct BleUartTransport::Paths {
  std::string device;
  std::string write_char;
  std::string notify_char;
  uint16_t mtu = 23;
  std::vector<sdbus::Slot> matches;
};

BleUartTransport::BleUartTransport(BleConfig config, const Clock& clock)
    : config_(std::move(config)), clock_(clock) {
  config_.service_uuid = lower(config_.service_uuid);
  config_.write_uuid = lower(config_.write_uuid);
  config_.notify_uuid = lower(config_.notify_uuid);
}

BleUartTransport::~BleUartTransport() {
  close();
  if (bus_) bus_->leaveEventLoop();
  paths_.reset();  // drop the match slots before the connection
  bus_.reset();
}

bool BleUartTransport::is_open() const {
  std::lock_guard lock(mutex_);
  return open_ && !lost_;
}

void BleUartTransport::mark_lost(const std::string& why) {
  {
    std::lock_guard lock(mutex_);
    if (!open_ || lost_) return;
    lost_ = true;
    lost_reason_ = why;
  }
  cv_.notify_all();
}

Result<void> BleUartTransport::lost_error() {
  std::string why;
  {
    std::lock_guard lock(mutex_);
    why = lost_reason_.empty() ? "not open" : lost_reason_;
  }
  close();
  return fail(Errc::Transport, describe() + ": connection lost: " + why);
}

Result<void> BleUartTransport::ensure_bus() {
  if (bus_) return {};
  try {
    bus_ = config_.bus_address.empty()
               ? sdbus::createSystemBusConnection()
               : sdbus::createSessionBusConnectionWithAddress(config_.bus_address);
    paths_ = std::make_unique<Paths>();
    auto handler = [this](sdbus::Message& m) { on_signal(m); };
    // No sender filter in the rules (the owner of org.bluez changes when bluetoothd restarts);
    // on_signal() checks the sender against the current owner instead.
    paths_->matches.push_back(bus_->addMatch(
        "type='signal',interface='org.freedesktop.DBus.Properties',member='PropertiesChanged',"
        "path_namespace='/org/bluez'",
        handler));
    paths_->matches.push_back(
        bus_->addMatch("type='signal',interface='org.freedesktop.DBus.ObjectManager'", handler));
    paths_->matches.push_back(bus_->addMatch(
        "type='signal',sender='org.freedesktop.DBus',member='NameOwnerChanged',arg0='org.bluez'",
        handler));
    bus_->enterEventLoopAsync();
  } catch (const sdbus::Error& e) {
    bus_.reset();
    paths_.reset();
    return fail(Errc::Transport, describe() + ": D-Bus: " + describe_error(e));
  }
  return {};
}

void BleUartTransport::on_signal(sdbus::Message& msg) {
  try {
    std::string member = msg.getMemberName();
    if (member == "NameOwnerChanged") {
      std::string name, old_owner, new_owner;
      msg >> name >> old_owner >> new_owner;
      if (name == kBluez && new_owner.empty()) mark_lost("bluetoothd left the bus");
      if (name == kBluez && !new_owner.empty() && !old_owner.empty()) {
        mark_lost("bluetoothd was replaced");
      }
      return;
    }
    std::string owner, device, notify;
    {
      std::lock_guard lock(mutex_);
      owner = bluez_owner_;
      device = device_path_;
      notify = notify_path_;
    }
    if (owner.empty() || msg.getSender() != owner) return;
    std::string path = msg.getPath();
    if (member == "PropertiesChanged") {
      std::string iface;
      Props changed;
      msg >> iface >> changed;
      if (iface == kChar && path == notify) {
        auto it = changed.find("Value");
        if (it == changed.end()) return;
        auto bytes = it->second.get<std::vector<uint8_t>>();
        {
          std::lock_guard lock(mutex_);
          rx_.insert(rx_.end(), bytes.begin(), bytes.end());
        }
        cv_.notify_all();
      } else if (iface == kDevice && path == device) {
        bool lost_link = false;
        {
          std::lock_guard lock(mutex_);
          if (changed.contains("Connected")) {
            connected_ = changed["Connected"].get<bool>();
            lost_link = !connected_;
          }
          if (changed.contains("ServicesResolved")) {
            resolved_ = changed["ServicesResolved"].get<bool>();
          }
        }
        cv_.notify_all();
        if (lost_link) mark_lost("Device1.Connected became false");
      }
    } else if (member == "InterfacesRemoved") {
      sdbus::ObjectPath removed;
      msg >> removed;
      std::string r = removed;
      // The device, its adapter or its notify characteristic gone: every proxy is stale.
      if (!device.empty() &&
          (device.starts_with(r) || notify.starts_with(r + "/") || notify == r)) {
        mark_lost("object " + r + " was removed");
      }
      {
        std::lock_guard lock(mutex_);
        ++object_events_;
      }
      cv_.notify_all();
    } else if (member == "InterfacesAdded") {
      {
        std::lock_guard lock(mutex_);
        ++object_events_;
      }
      cv_.notify_all();
    }
  } catch (const sdbus::Error&) {
    // A malformed signal is ignored; it cannot be ours.
  }
}

Result<bool> BleUartTransport::find_objects(Paths& out, bool& connected, bool& resolved) {
  Managed objects;
  auto root = sdbus::createProxy(*bus_, kBluez, "/");
  root->callMethod("GetManagedObjects")
      .onInterface(kObjMgr)
      .withTimeout(config_.call_timeout)
      .storeResultsTo(objects);
  std::string prefix = "/org/bluez/" + config_.adapter + "/";
  out.device.clear();
  for (const auto& [path, ifaces] : objects) {
    auto dev = ifaces.find(kDevice);
    if (dev == ifaces.end() || !std::string(path).starts_with(prefix)) continue;
    if (lower(prop<std::string>(dev->second, "Address", "")) == lower(config_.device_address)) {
      out.device = path;
      connected = prop<bool>(dev->second, "Connected", false);
      resolved = prop<bool>(dev->second, "ServicesResolved", false);
    }
  }
  if (out.device.empty()) return false;
  std::string service;
  for (const auto& [path, ifaces] : objects) {
    auto s = ifaces.find(kService);
    if (s != ifaces.end() && std::string(path).starts_with(out.device + "/") &&
        lower(prop<std::string>(s->second, "UUID", "")) == config_.service_uuid) {
      service = path;
    }
  }
  out.write_char.clear();
  out.notify_char.clear();
  if (service.empty()) return true;
  for (const auto& [path, ifaces] : objects) {
    auto c = ifaces.find(kChar);
    if (c == ifaces.end() || !std::string(path).starts_with(service + "/")) continue;
    std::string uuid = lower(prop<std::string>(c->second, "UUID", ""));
    if (uuid == config_.write_uuid) {
      out.write_char = path;
      out.mtu = prop<uint16_t>(c->second, "MTU", 23);
    }
    if (uuid == config_.notify_uuid) out.notify_char = path;
  }
  return true;
}

Result<void> BleUartTransport::open() {
  if (is_open()) return {};
  close();
  if (auto b = ensure_bus(); !b) return b;
  try {
    return open_once();
  } catch (const sdbus::Error& e) {
    close();
    if (no_bluez(e)) return fail(Errc::Offline, describe() + ": bluetoothd is not running");
    return fail(Errc::Offline, describe() + ": " + describe_error(e));
  }
}

Result<void> BleUartTransport::open_once() {
  std::string owner;
  auto dbus = sdbus::createProxy(*bus_, "org.freedesktop.DBus", "/org/freedesktop/DBus");
  dbus->callMethod("GetNameOwner")
      .onInterface("org.freedesktop.DBus")
      .withTimeout(config_.call_timeout)
      .withArguments(std::string(kBluez))
      .storeResultsTo(owner);
  Paths found;
  bool connected = false, resolved = false;
  auto present = find_objects(found, connected, resolved);
  if (!*present) {
    return fail(Errc::NotFound, fmt::format("{}: no such device under /org/bluez/{} (not paired "
                                            "or removed by bluetoothd)",
                                            describe(), config_.adapter));
  }
  {
    std::lock_guard lock(mutex_);
    bluez_owner_ = owner;
    device_path_ = found.device;
    connected_ = connected;
    resolved_ = resolved;
  }
  auto deadline = clock_.steady_now() + config_.connect_timeout;
  auto device = sdbus::createProxy(*bus_, kBluez, found.device);
  for (int attempt = 1; !connected; ++attempt) {
    try {
      device->callMethod("Connect").onInterface(kDevice).withTimeout(config_.connect_timeout);
      connected = true;
    } catch (const sdbus::Error& e) {
      if (e.getName() == "org.bluez.Error.AlreadyConnected") break;
      if (!retryable_connect_error(e) || attempt >= config_.connect_attempts) {
        return fail(Errc::Offline, fmt::format("{}: Connect: {} (attempt {})", describe(),
                                               describe_error(e), attempt));
      }
      // Let the aborted link settle before the next try, as bleak does.
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(50 * attempt));
    }
  }
  // ServicesResolved can turn true before the GATT objects exist (bluez#1489): wait for both.
  for (;;) {
    uint64_t events;
    bool ok;
    {
      std::lock_guard lock(mutex_);
      events = object_events_;
      ok = resolved_;
    }
    if (ok) {
      bool c2 = false, r2 = false;
      if (!*find_objects(found, c2, r2)) {
        return fail(Errc::NotFound, describe() + ": the device vanished while connecting");
      }
      if (!found.write_char.empty() && !found.notify_char.empty()) break;
    }
    if (clock_.steady_now() >= deadline) {
      return fail(Errc::Timeout,
                  fmt::format("{}: {} within {} ms", describe(),
                              ok ? "UART service " + config_.service_uuid + " not found"
                                 : std::string("ServicesResolved not reached"),
                              config_.connect_timeout.count()));
    }
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, std::chrono::milliseconds(std::min(100, poll_timeout_ms(clock_, deadline))),
                 [&] { return object_events_ != events || resolved_ != ok; });
  }
  {
    std::lock_guard lock(mutex_);
    notify_path_ = found.notify_char;
    rx_.clear();
    lost_ = false;
    lost_reason_.clear();
    open_ = true;
  }
  // StartNotify after every (re)connect: BlueZ does not restore sessions (bluez#270).
  auto notify = sdbus::createProxy(*bus_, kBluez, found.notify_char);
  notify->callMethod("StartNotify").onInterface(kChar).withTimeout(config_.call_timeout);
  chunk_ = std::max<size_t>(20, found.mtu > 3 ? found.mtu - 3u : 20u);
  paths_->device = found.device;
  paths_->write_char = found.write_char;
  paths_->notify_char = found.notify_char;
  ++session_;
  if (!is_open()) return lost_error();  // lost between Connect and now
  return {};
}

void BleUartTransport::close() {
  bool was_open;
  {
    std::lock_guard lock(mutex_);
    was_open = open_;
    open_ = false;
    lost_ = false;
    rx_.clear();
    notify_path_.clear();
  }
  if (!was_open || !bus_ || !paths_ || paths_->device.empty()) return;
  // Best effort: after a bluetoothd restart these objects no longer exist.
  try {
    auto n = sdbus::createProxy(*bus_, kBluez, paths_->notify_char);
    n->callMethod("StopNotify").onInterface(kChar).withTimeout(config_.call_timeout);
  } catch (const sdbus::Error&) {
  }
  try {
    auto d = sdbus::createProxy(*bus_, kBluez, paths_->device);
    d->callMethod("Disconnect").onInterface(kDevice).withTimeout(config_.call_timeout);
  } catch (const sdbus::Error&) {
  }
  paths_->device.clear();
}

Result<void> BleUartTransport::write(std::span<const uint8_t> bytes) {
  if (!is_open()) return lost_error();
  try {
    auto ch = sdbus::createProxy(*bus_, kBluez, paths_->write_char);
    Props options{{"type", sdbus::Variant(config_.write_type)}};
    for (size_t off = 0; off < bytes.size(); off += chunk_) {
      size_t n = std::min(chunk_, bytes.size() - off);
      std::vector<uint8_t> part(bytes.begin() + static_cast<ptrdiff_t>(off),
                                bytes.begin() + static_cast<ptrdiff_t>(off + n));
      ch->callMethod("WriteValue")
          .onInterface(kChar)
          .withTimeout(config_.call_timeout)
          .withArguments(part, options);
    }
  } catch (const sdbus::Error& e) {
    mark_lost("WriteValue: " + describe_error(e));
    return lost_error();
  }
  return {};
}

Result<size_t> BleUartTransport::read(std::span<uint8_t> out, SteadyTime deadline) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (!open_) {
      lock.unlock();
      return std::unexpected(lost_error().error());
    }
    if (!rx_.empty()) {
      size_t n = std::min(out.size(), rx_.size());
      std::copy_n(rx_.begin(), n, out.begin());
      rx_.erase(rx_.begin(), rx_.begin() + static_cast<ptrdiff_t>(n));
      return n;
    }
    if (lost_) {
      lock.unlock();
      return std::unexpected(lost_error().error());
    }
    int ms = poll_timeout_ms(clock_, deadline);
    if (ms <= 0) return fail(Errc::Timeout, describe() + ": no notification before the deadline");
    // A full wait without a wake-up ends the read even if an injected clock stands still.
    if (cv_.wait_for(lock, std::chrono::milliseconds(ms)) == std::cv_status::timeout &&
        rx_.empty() && !lost_) {
      return fail(Errc::Timeout, describe() + ": no notification before the deadline");
    }
  }
}

}  // namespace roboclean::nir
