#include "daemon/service/voice.hpp"

#include <future>

namespace roboclean::service {

speech::VoiceSettings voice_settings(const config::SpeechSettings& s) {
  speech::VoiceSettings v;
  // The forms "robo clean" is heard as belong to that phrase only.
  if (s.wake_phrase != v.recognizer.wake) v.recognizer.wake_heard_as.clear();
  v.recognizer.wake = s.wake_phrase;
  v.recognizer.wake_threshold = s.wake_threshold;
  v.recognizer.mllr = s.adaptation;
  v.confidence_threshold = s.confidence;
  v.voice = s.voice;
  v.reply_device = s.reply_device;
  v.reply_file = s.reply_file;
  v.reply_text_file = s.reply_text_file;
  for (const auto& m : s.microphones) {
    v.microphones.push_back({m.id, m.device, m.file, m.zone, m.robot});
  }
  return v;
}

Voice::Voice(Executor& executor, FleetControl& fleet, api::Controller& controller)
    : executor_(executor), fleet_(fleet), controller_(controller) {}

Voice::~Voice() {
  stop();
}

Result<std::unique_ptr<Voice>> Voice::make(Executor& executor, FleetControl& fleet,
                                           api::Controller& controller,
                                           const config::SpeechSettings& settings) {
  std::unique_ptr<Voice> v(new Voice(executor, fleet, controller));
  auto front = speech::VoiceFrontEnd::make(
      voice_settings(settings),
      [raw = v.get()](const std::string& text, const speech::MicrophoneSettings& mic) {
        return raw->say(text, mic);
      });
  if (!front) return std::unexpected(front.error());
  v->front_ = std::move(*front);
  return v;
}

void Voice::start() {
  on_zones_changed();
  fleet_.add_observer(this);
  front_->start();
}

void Voice::stop() {
  stopping_ = true;
  if (front_) front_->stop();
}

void Voice::on_zones_changed() {
  std::vector<RobotId> robots;
  for (const auto& r : fleet_.robots())
    robots.push_back(r.id);
  front_->set_vocabulary(fleet_.zones(), std::move(robots));
}

api::VoiceCounts Voice::counts() const {
  speech::VoiceFrontEnd::Counts c = front_->counts();
  return {c.utterances, c.woken, c.asked_again, c.carried_out, c.failures};
}

std::optional<std::string> Voice::say(const std::string& text,
                                      const speech::MicrophoneSettings& mic) {
  api::SpeechSource source;
  source.session = "mic:" + mic.id;
  source.actor = "microphone " + mic.id;
  source.zone = mic.zone;
  source.robot = mic.robot;
  // Carried out on the executor like every API call; this thread waits for the reply.
  auto reply = std::make_shared<std::promise<std::string>>();
  std::future<std::string> done = reply->get_future();
  executor_.post([this, reply, text, source] {
    if (stopping_) return;
    reply->set_value(controller_.say(text, source).reply);
  });
  while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
    if (stopping_) return std::nullopt;
  }
  try {
    return done.get();
  } catch (const std::future_error&) {  // dropped unrun: the executor has stopped
    return std::nullopt;
  }
}

}  // namespace roboclean::service
