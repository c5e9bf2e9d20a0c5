#include "speech/voice/endpointer.hpp"

#include <algorithm>
#include <cmath>

namespace roboclean::speech {
namespace {

double rms(std::span<const int16_t> f) {
  double sum = 0;
  for (int16_t v : f)
    sum += double(v) * double(v);
  return std::sqrt(sum / double(std::max<size_t>(1, f.size())));
}

}  // namespace

std::vector<std::vector<int16_t>> Endpointer::push(std::span<const int16_t> samples) {
  std::vector<std::vector<int16_t>> done;
  size_t i = 0;
  if (!partial_.empty()) {
    size_t take = std::min(samples.size(), size_t(kFrame) - partial_.size());
    partial_.insert(partial_.end(), samples.begin(), samples.begin() + long(take));
    i = take;
    if (partial_.size() < size_t(kFrame)) return done;
    std::vector<int16_t> f = std::move(partial_);
    partial_.clear();
    frame(f, done);
  }
  for (; i + kFrame <= samples.size(); i += kFrame)
    frame(samples.subspan(i, kFrame), done);
  partial_.assign(samples.begin() + long(i), samples.end());
  return done;
}

void Endpointer::frame(std::span<const int16_t> f, std::vector<std::vector<int16_t>>& done) {
  double level = rms(f);
  double threshold = std::max(s_.min_level, floor_ * s_.start_factor);
  bool loud = level > threshold;
  if (!in_speech_) {
    // The floor follows quiet frames quickly down and slowly up, so speech does not raise it.
    if (!loud) {
      floor_ = floor_ == 0.0
                   ? level
                   : (level < floor_ ? 0.7 * floor_ + 0.3 * level : 0.99 * floor_ + 0.01 * level);
    }
    recent_.emplace_back(f.begin(), f.end());
    loud_run_ = loud ? loud_run_ + 1 : 0;
    if (loud_run_ >= s_.start_frames) {
      in_speech_ = true;
      quiet_run_ = 0;
      frames_ = s_.start_frames;  // the pre-roll does not count as speech
      utterance_.clear();
      for (const auto& r : recent_)
        utterance_.insert(utterance_.end(), r.begin(), r.end());
      recent_.clear();
      loud_run_ = 0;
    } else {
      while (int(recent_.size()) > s_.pre_roll_frames + s_.start_frames)
        recent_.pop_front();
    }
    return;
  }
  utterance_.insert(utterance_.end(), f.begin(), f.end());
  ++frames_;
  // Quiet against the floor at the start: a level between the floor and the threshold is a pause.
  quiet_run_ = level > std::max(s_.min_level * 0.5, floor_ * 2.0) ? 0 : quiet_run_ + 1;
  if (quiet_run_ >= s_.end_frames || frames_ >= s_.max_frames) {
    auto u = finish();
    if (!u.empty()) done.push_back(std::move(u));
  }
}

std::vector<int16_t> Endpointer::finish() {
  in_speech_ = false;
  loud_run_ = 0;
  std::vector<int16_t> u = std::move(utterance_);
  utterance_.clear();
  int speech_frames = frames_ - quiet_run_;
  quiet_run_ = 0;
  frames_ = 0;
  if (speech_frames < s_.min_frames) return {};
  return u;
}

std::vector<int16_t> Endpointer::flush() {
  partial_.clear();
  recent_.clear();
  if (!in_speech_) return {};
  return finish();
}

}  // namespace roboclean::speech
