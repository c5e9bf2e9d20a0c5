// The voice front end in the daemon: microphones from [speech], each heard sentence carried out
// by the Controller on the agents' executor, the grammar following the fleet's zones.
#pragma once

#include <atomic>
#include <memory>

#include "agents/fleet.hpp"
#include "base/executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/config/config.hpp"
#include "speech/voice/voice_front_end.hpp"

namespace roboclean::service {

class Voice final : public FleetObserver {
 public:
  /// Opens the microphones and the reply output of @p settings (enabled); call on the executor.
  static Result<std::unique_ptr<Voice>> make(Executor& executor, FleetControl& fleet,
                                             api::Controller& controller,
                                             const config::SpeechSettings& settings);
  ~Voice() override;

  /// Loads the grammar of the current zones and starts listening.
  void start();
  /// Stops listening and joins the microphone threads; the executor may have stopped already.
  void stop();

  void on_zones_changed() override;
  /// What the microphones heard so far; thread-safe.
  api::VoiceCounts counts() const;

 private:
  Voice(Executor& executor, FleetControl& fleet, api::Controller& controller);
  std::optional<std::string> say(const std::string& text, const speech::MicrophoneSettings& mic);

  Executor& executor_;
  FleetControl& fleet_;
  api::Controller& controller_;
  std::unique_ptr<speech::VoiceFrontEnd> front_;
  std::atomic<bool> stopping_{false};
};

/// The front end's settings from the config's [speech].
speech::VoiceSettings voice_settings(const config::SpeechSettings& settings);

}  // namespace roboclean::service
