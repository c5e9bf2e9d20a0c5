// The voice front end: one thread per microphone cuts its audio into utterances, recognises
// each (wake phrase, then the command grammar) and hands the sentence to the daemon; the reply
// is spoken. Below the confidence threshold it asks again instead of acting.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "agents/task.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "speech/voice/audio_input.hpp"
#include "speech/voice/endpointer.hpp"
#include "speech/voice/recognizer.hpp"
#include "speech/voice/speech_output.hpp"

namespace roboclean::speech {

struct MicrophoneSettings {
  std::string id;                ///< names the speaker's session ("mic:ID")
  std::string device;            ///< ALSA capture device, or
  std::string file;              ///< a file or FIFO of 16 kHz 16-bit mono PCM
  std::optional<ZoneId> zone;    ///< "clean here"
  std::optional<RobotId> robot;  ///< "stop", "where are you"
  friend bool operator==(const MicrophoneSettings&, const MicrophoneSettings&) = default;
};

struct VoiceSettings {
  RecognizerSettings recognizer;
  double confidence_threshold = 0.0;  ///< 0..1; below it: "Sorry, say that again."
  std::string voice = "en-us";        ///< espeak-ng voice of the replies
  std::string reply_device;           ///< ALSA playback device ("default"), or files:
  std::string reply_file;             ///< each reply as a WAV file (replaced)
  std::string reply_text_file;        ///< each reply's text appended as a line
  EndpointSettings endpoint;
  std::vector<MicrophoneSettings> microphones;
};

inline constexpr const char* kSayAgain = "Sorry, say that again.";

class VoiceFrontEnd {
 public:
  /// Carries out a heard sentence and returns the reply; nullopt when it could not (stopping).
  /// Called on a microphone's thread.
  using Say = std::function<std::optional<std::string>(const std::string& text,
                                                       const MicrophoneSettings& mic)>;

  /// Opens the microphones and the reply output and loads a recogniser per microphone.
  static Result<std::unique_ptr<VoiceFrontEnd>> make(const VoiceSettings& settings, Say say);
  /// With given ports (tests): @p inputs in the order of settings.microphones.
  static Result<std::unique_ptr<VoiceFrontEnd>> make(
      const VoiceSettings& settings, std::vector<std::unique_ptr<AudioInput>> inputs,
      std::unique_ptr<SpeechOutput> output, Say say);
  ~VoiceFrontEnd();
  VoiceFrontEnd(const VoiceFrontEnd&) = delete;
  VoiceFrontEnd& operator=(const VoiceFrontEnd&) = delete;

  /// What the grammar can name; the threads pick the new grammar up before their next utterance.
  void set_vocabulary(std::vector<Zone> zones, std::vector<RobotId> robots);
  void start();
  /// Stops and joins the threads (the destructor does too).
  void stop();

  struct Counts {
    uint64_t utterances = 0;  ///< cut by the end-pointer
    uint64_t woken = 0;       ///< with the wake phrase
    uint64_t asked_again = 0;
    uint64_t carried_out = 0;
    uint64_t failures = 0;  ///< a microphone's loop threw: logged, and the microphone restarted
  };
  Counts counts() const;

 private:
  struct Microphone;
  VoiceFrontEnd(VoiceSettings settings, std::unique_ptr<SpeechOutput> output, Say say);
  // The microphone's thread: run() behind an exception barrier, restarted after a failure.
  void guarded_run(Microphone& mic);
  void run(Microphone& mic);
  void handle(Microphone& mic, std::span<const int16_t> utterance);
  void speak(const std::string& text);

  VoiceSettings settings_;
  std::unique_ptr<SpeechOutput> output_;
  Say say_;
  std::vector<std::unique_ptr<Microphone>> mics_;
  std::atomic<bool> stopping_{false};
  mutable std::mutex mutex_;  // the vocabulary and the counts
  std::vector<Zone> zones_;
  std::vector<RobotId> robots_;
  uint64_t generation_ = 0;
  Counts counts_;
};

}  // namespace roboclean::speech
