#include "tests/nir_link/fake_bluez.hpp"

#include <sdbus-c++/sdbus-c++.h>

#include <atomic>
#include <map>

namespace roboclean::testing {
namespace {

constexpr const char* kProps = "org.freedesktop.DBus.Properties";
constexpr const char* kObjMgr = "org.freedesktop.DBus.ObjectManager";
constexpr const char* kAdapter = "org.bluez.Adapter1";
constexpr const char* kDevice = "org.bluez.Device1";
constexpr const char* kService = "org.bluez.GattService1";
constexpr const char* kChar = "org.bluez.GattCharacteristic1";

using Props = std::map<std::string, sdbus::Variant>;
using Ifaces = std::map<std::string, Props>;
// Shared, so that a worker emitting on an object keeps it alive while remove_device() takes it
// away; a worker copies the pointer under the mutex and never reads the member outside it.
using ObjectPtr = std::shared_ptr<sdbus::IObject>;

}  // namespace

struct FakeBluez::Impl {
  FakeBluezOptions opt;
  nir::NironeEmulator& emulator;
  std::unique_ptr<sdbus::IConnection> bus;
  std::unique_ptr<sdbus::IObject> root, adapter;
  ObjectPtr device, service, rx, tx;  // guarded by m
  std::string dev_path, svc_path, rx_path, tx_path;
  mutable std::recursive_mutex m;
  bool connected = false, resolved = false, notifying = false, session_dead = false;
  int connects = 0, start_notifies = 0, write_count = 0;
  size_t largest = 0;
  std::vector<std::pair<std::string, std::string>> connect_failures;
  std::vector<std::thread> workers;  // guarded by m; joined by join_workers()
  std::atomic<bool> stopping{false};

  Impl(const std::string& address, nir::NironeEmulator& emu, FakeBluezOptions o)
      : opt(std::move(o)), emulator(emu) {
    std::string mac = opt.address;
    for (char& c : mac)
      c = c == ':' ? '_' : c;
    dev_path = "/org/bluez/hci0/dev_" + mac;
    svc_path = dev_path + "/service000a";
    rx_path = svc_path + "/char000b";
    tx_path = svc_path + "/char000d";
    bus = sdbus::createSessionBusConnectionWithAddress(address);
    // sd-bus serves GetManagedObjects and the Properties interface from the registered vtables.
    root = sdbus::createObject(*bus, "/");
    root->addObjectManager();
    adapter = sdbus::createObject(*bus, "/org/bluez/hci0");
    adapter->registerProperty("Address").onInterface(kAdapter).withGetter(
        [] { return std::string("00:00:5E:00:53:00"); });
    adapter->registerProperty("Powered").onInterface(kAdapter).withGetter([] { return true; });
    adapter->finishRegistration();
    make_device();
    device->emitInterfacesAddedSignal();
    bus->requestName("org.bluez");
    bus->enterEventLoopAsync();
  }

  ~Impl() {
    stopping = true;
    bus->leaveEventLoop();  // joins the D-Bus thread: no handler runs, so no worker starts
    join_workers();
    tx.reset();
    rx.reset();
    service.reset();
    device.reset();
    adapter.reset();
    root.reset();
    bus.reset();
  }

  // Never called with `m` held from a thread other than the D-Bus thread (see connect()).
  void join_workers() {
    std::vector<std::thread> done;
    {
      std::lock_guard l(m);
      done.swap(workers);
    }
    for (auto& w : done)
      w.join();
  }

  void changed(sdbus::IObject& obj, const std::string& iface, Props props) {
    auto sig = obj.createSignal(kProps, "PropertiesChanged");
    sig << iface << props << std::vector<std::string>{};
    obj.emitSignal(sig);
  }
  void make_device() {
    device = sdbus::createObject(*bus, dev_path);
    device->registerProperty("Address").onInterface(kDevice).withGetter(
        [this] { return opt.address; });
    device->registerProperty("Name").onInterface(kDevice).withGetter(
        [] { return std::string("NIRONE-bridge"); });
    device->registerProperty("Adapter").onInterface(kDevice).withGetter(
        [] { return sdbus::ObjectPath("/org/bluez/hci0"); });
    device->registerProperty("Paired").onInterface(kDevice).withGetter([] { return true; });
    device->registerProperty("Trusted").onInterface(kDevice).withGetter([] { return true; });
    device->registerProperty("Connected").onInterface(kDevice).withGetter([this] {
      std::lock_guard l(m);
      return connected;
    });
    device->registerProperty("ServicesResolved").onInterface(kDevice).withGetter([this] {
      std::lock_guard l(m);
      return resolved;
    });
    device->registerMethod("Connect").onInterface(kDevice).implementedAs([this] { connect(); });
    device->registerMethod("Disconnect").onInterface(kDevice).implementedAs([this] {
      set_link(false);
    });
    device->finishRegistration();
  }

  void characteristic(sdbus::IObject& o, const std::string& uuid, std::vector<std::string> flags) {
    o.registerProperty("UUID").onInterface(kChar).withGetter([uuid] { return uuid; });
    o.registerProperty("Service").onInterface(kChar).withGetter(
        [this] { return sdbus::ObjectPath(svc_path); });
    o.registerProperty("Flags").onInterface(kChar).withGetter([flags] { return flags; });
    o.registerProperty("MTU").onInterface(kChar).withGetter([this] { return opt.mtu; });
  }

  // Runs on the fake's D-Bus thread. Other threads never hold `m` while calling into sd-bus
  // (the D-Bus thread holds sd-bus's lock while it runs handlers that take `m`).
  void connect() {
    std::lock_guard l(m);
    ++connects;
    if (!connect_failures.empty()) {
      auto [name, message] = connect_failures.front();
      connect_failures.erase(connect_failures.begin());
      throw sdbus::Error(name, message);
    }
    if (connected) throw sdbus::Error("org.bluez.Error.AlreadyConnected", "Already Connected");
    connected = true;
    changed(*device, kDevice, {{"Connected", sdbus::Variant(true)}});
    // Service discovery finishes after Connect returns, as with a real LE link.
    workers.emplace_back([this] {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (stopping) return;
      ObjectPtr dev;
      {
        std::lock_guard g(m);
        if (!connected || !device) return;
        resolved = true;
        dev = device;
      }
      changed(*dev, kDevice, {{"ServicesResolved", sdbus::Variant(true)}});
      if (opt.gatt_delay.count() == 0) publish_gatt();
    });
    if (opt.gatt_delay.count() > 0) {
      workers.emplace_back([this] {
        std::this_thread::sleep_for(std::chrono::milliseconds(5) + opt.gatt_delay);
        if (!stopping) publish_gatt();
      });
    }
  }

  void publish_gatt() {  // from a worker thread
    {
      std::lock_guard l(m);
      if (service || !device) return;  // cached across reconnects, as Cache=always does
    }
    ObjectPtr svc = sdbus::createObject(*bus, svc_path);
    svc->registerProperty("UUID").onInterface(kService).withGetter(
        [this] { return opt.service_uuid; });
    svc->registerProperty("Primary").onInterface(kService).withGetter([] { return true; });
    svc->registerProperty("Device").onInterface(kService).withGetter(
        [this] { return sdbus::ObjectPath(dev_path); });
    svc->finishRegistration();
    ObjectPtr rxo = sdbus::createObject(*bus, rx_path);
    characteristic(*rxo, opt.rx_uuid, {"write", "write-without-response"});
    rxo->registerMethod("WriteValue")
        .onInterface(kChar)
        .implementedAs([this](const std::vector<uint8_t>& value, const Props&) { write(value); });
    rxo->finishRegistration();
    ObjectPtr txo = sdbus::createObject(*bus, tx_path);
    characteristic(*txo, opt.tx_uuid, {"notify"});
    txo->registerProperty("Value").onInterface(kChar).withGetter(
        [] { return std::vector<uint8_t>{}; });
    txo->registerProperty("Notifying").onInterface(kChar).withGetter([this] {
      std::lock_guard l(m);
      return notifying;
    });
    txo->registerMethod("StartNotify").onInterface(kChar).implementedAs([this] {
      std::lock_guard l(m);
      if (!connected) throw sdbus::Error("org.bluez.Error.NotConnected", "Not Connected");
      ++start_notifies;
      notifying = true;
      session_dead = false;
    });
    txo->registerMethod("StopNotify").onInterface(kChar).implementedAs([this] {
      std::lock_guard l(m);
      notifying = false;
    });
    txo->finishRegistration();
    {
      std::lock_guard l(m);
      if (!device) return;  // removed meanwhile: the new objects go with the locals
      service = svc;
      rx = rxo;
      tx = txo;
    }
    svc->emitInterfacesAddedSignal();
    rxo->emitInterfacesAddedSignal();
    txo->emitInterfacesAddedSignal();
  }

  void write(const std::vector<uint8_t>& value) {
    std::lock_guard l(m);
    if (!connected) throw sdbus::Error("org.bluez.Error.NotConnected", "Not Connected");
    ++write_count;
    largest = std::max(largest, value.size());
    if (value.size() > static_cast<size_t>(opt.mtu - 3)) {
      throw sdbus::Error("org.bluez.Error.InvalidValueLength", "Invalid Length");
    }
    std::string reply = emulator.feed({reinterpret_cast<const char*>(value.data()), value.size()});
    if (!notifying || session_dead || !tx) return;
    size_t chunk = static_cast<size_t>(opt.mtu - 3);
    for (size_t off = 0; off < reply.size(); off += chunk) {
      std::string part = reply.substr(off, chunk);
      changed(*tx, kChar,
              {{"Value", sdbus::Variant(std::vector<uint8_t>(part.begin(), part.end()))}});
    }
  }

  void set_link(bool up) {  // Disconnect (D-Bus thread) or link_lost (test thread)
    ObjectPtr dev;
    {
      std::lock_guard l(m);
      if (up || !connected || !device) return;
      connected = resolved = notifying = false;
      dev = device;
    }
    changed(*dev, kDevice,
            {{"Connected", sdbus::Variant(false)}, {"ServicesResolved", sdbus::Variant(false)}});
  }
};

FakeBluez::FakeBluez(const std::string& bus_address, nir::NironeEmulator& emulator,
                     FakeBluezOptions options)
    : impl_(std::make_unique<Impl>(bus_address, emulator, std::move(options))) {}

FakeBluez::~FakeBluez() = default;

void FakeBluez::fail_next_connects(int n, std::string name, std::string message) {
  std::lock_guard l(impl_->m);
  for (int i = 0; i < n; ++i)
    impl_->connect_failures.emplace_back(name, message);
}

void FakeBluez::remove_device() {
  {
    std::lock_guard l(impl_->m);
    impl_->connected = impl_->resolved = impl_->notifying = false;
  }
  // A discovery worker still under way finishes (it sees connected == false, or emits before
  // the removal below), so nothing is said about the device after it is gone.
  impl_->join_workers();
  ObjectPtr gone[4];
  {
    std::lock_guard l(impl_->m);
    impl_->connected = impl_->resolved = impl_->notifying = false;  // a Connect in between
    gone[0] = std::move(impl_->tx);
    gone[1] = std::move(impl_->rx);
    gone[2] = std::move(impl_->service);
    gone[3] = std::move(impl_->device);
  }
  for (auto& g : gone) {
    if (!g) continue;
    g->emitInterfacesRemovedSignal();
    g.reset();
  }
}

void FakeBluez::drop_notify_session() {
  std::lock_guard l(impl_->m);
  impl_->session_dead = true;
}

void FakeBluez::link_lost() {
  impl_->set_link(false);
}

int FakeBluez::connect_calls() const {
  std::lock_guard l(impl_->m);
  return impl_->connects;
}
int FakeBluez::start_notify_calls() const {
  std::lock_guard l(impl_->m);
  return impl_->start_notifies;
}
int FakeBluez::writes() const {
  std::lock_guard l(impl_->m);
  return impl_->write_count;
}
size_t FakeBluez::largest_write() const {
  std::lock_guard l(impl_->m);
  return impl_->largest;
}

}  // namespace roboclean::testing
