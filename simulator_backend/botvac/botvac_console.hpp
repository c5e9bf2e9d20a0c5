// The text console of an emulated Botvac D7: command lines in, reply frames out (the echo, CRLF
// rows, one 0x1A), over a BotvacBody. Commands and flags match by unique case-insensitive
// prefix, as the firmware's do. A command that does what it was asked answers with no rows, or
// with its readings; one it refuses answers with a line that says why.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "base/time.hpp"
#include "simulator_backend/botvac/botvac_body.hpp"

namespace roboclean::sim {

struct BotvacIdentity {
  std::string model = "BotVacD7Connected";
  std::string serial_mac = "40bd32000001";
  std::string software = "4,5,3,189,0";
  bool set_event = true;  // firmware 4.x; older answers Unknown Cmd
  std::string skey;       // what SetEvent must carry (from the serial MAC)
};

class BotvacConsole {
 public:
  // The firmware's own cleans take this long (emulated time); the robot leaves its base for
  // them and comes back at the end.
  struct CleanTimes {
    Duration house{20 * 60 * 1000};
    Duration spot{2 * 60 * 1000};
    double dock_reach_mm = 2000.0;  // SEND_TO_BASE finds the base from this near
    Duration dock_search{20 * 1000};
  };

  BotvacConsole(BotvacBody& body, BotvacIdentity identity, CleanTimes times);
  BotvacConsole(BotvacBody& body, BotvacIdentity identity)
      : BotvacConsole(body, std::move(identity), CleanTimes{}) {}

  std::string answer(std::string_view line);
  void advance(Duration dt);

  bool test_mode() const { return test_mode_; }
  // The firmware's UI state, as GetState prints it.
  std::string ui_state() const;
  int32_t last_sound() const { return last_sound_; }  // -1: none since the start

 private:
  enum class FirmwareClean { None, House, Spot, Dock };

  std::vector<std::string> run(const std::string& verb, const std::vector<std::string>& args);
  std::vector<std::string> set_motor(const std::vector<std::string>& args);
  std::vector<std::string> clean(const std::vector<std::string>& args);
  std::vector<std::string> set_event(const std::vector<std::string>& args);
  Pose base_pose() const;
  std::vector<std::string> charger() const;
  std::vector<std::string> errors() const;
  std::vector<std::string> motors() const;
  std::vector<std::string> digital_sensors() const;
  std::vector<std::string> analog_sensors() const;
  std::vector<std::string> lds_scan();
  void end_clean();

  BotvacBody& body_;
  BotvacIdentity identity_;
  CleanTimes times_;
  bool test_mode_ = false;
  FirmwareClean clean_ = FirmwareClean::None;
  bool paused_ = false;
  Duration clean_left_{0};
  Pose clean_from_;  // where the firmware's clean started (the base): it returns there
  int32_t last_sound_ = -1;
  bool dock_failed_ = false;
};

}  // namespace roboclean::sim
