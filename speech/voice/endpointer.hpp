// Energy-based end-pointing: cuts a stream of 16 kHz samples into utterances. Speech starts when
// the level of a few 10 ms frames stands well above the tracked noise floor and ends after a
// stretch of quiet; a little audio before the start is kept so the first sound is not clipped.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

namespace roboclean::speech {

struct EndpointSettings {
  double start_factor = 4.0;  ///< speech: frame RMS above the noise floor times this
  double min_level = 200.0;   ///< and above this RMS (of 32767), whatever the floor
  int start_frames = 3;       ///< loud frames in a row that start an utterance
  int end_frames = 60;        ///< quiet frames in a row that end it (600 ms)
  int pre_roll_frames = 30;   ///< kept from before the start (300 ms)
  int min_frames = 20;        ///< shorter bursts (a clank) are dropped (200 ms)
  int max_frames = 1500;      ///< an utterance is cut at 15 s
};

class Endpointer {
 public:
  static constexpr int kFrame = 160;  ///< 10 ms at 16 kHz

  explicit Endpointer(EndpointSettings settings = {}) : s_(settings) {}

  /// Feeds samples; returns the utterances that ended in them.
  std::vector<std::vector<int16_t>> push(std::span<const int16_t> samples);
  /// The input has ended or gone quiet: the utterance under way, if long enough, else empty.
  std::vector<int16_t> flush();
  bool in_speech() const { return in_speech_; }
  double noise_floor() const { return floor_; }

 private:
  void frame(std::span<const int16_t> f, std::vector<std::vector<int16_t>>& done);
  std::vector<int16_t> finish();

  EndpointSettings s_;
  std::vector<int16_t> partial_;             // samples short of a frame
  std::deque<std::vector<int16_t>> recent_;  // pre-roll and the loud run before a start
  std::vector<int16_t> utterance_;
  bool in_speech_ = false;
  int loud_run_ = 0;
  int quiet_run_ = 0;
  int frames_ = 0;
  double floor_ = 0.0;  // 0: not measured yet
};

}  // namespace roboclean::speech
