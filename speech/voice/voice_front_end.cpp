#include "speech/voice/voice_front_end.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "base/caught.hpp"
#include "base/logging.hpp"

namespace roboclean::speech {

struct VoiceFrontEnd::Microphone {
  MicrophoneSettings settings;
  std::unique_ptr<AudioInput> input;
  std::unique_ptr<Recognizer> recognizer;
  Endpointer endpointer;
  uint64_t generation = 0;  // of the grammar loaded
  std::thread thread;
};

VoiceFrontEnd::VoiceFrontEnd(VoiceSettings settings, std::unique_ptr<SpeechOutput> output, Say say)
    : settings_(std::move(settings)), output_(std::move(output)), say_(std::move(say)) {}

VoiceFrontEnd::~VoiceFrontEnd() {
  stop();
}

Result<std::unique_ptr<VoiceFrontEnd>> VoiceFrontEnd::make(const VoiceSettings& s, Say say) {
  std::vector<std::unique_ptr<AudioInput>> inputs;
  for (const auto& m : s.microphones) {
    auto in = m.file.empty() ? open_alsa_input(m.device) : open_file_input(m.file);
    if (!in)
      return fail(in.error().code, fmt::format("microphone {}: {}", m.id, in.error().message));
    inputs.push_back(std::move(*in));
  }
  std::unique_ptr<SpeechOutput> output;
  if (!s.reply_file.empty() || !s.reply_text_file.empty()) {
    output = open_file_output(s.reply_file, s.reply_text_file, s.voice);
  } else if (!s.reply_device.empty()) {
    auto out = open_alsa_output(s.reply_device, s.voice);
    if (!out) return std::unexpected(out.error());
    output = std::move(*out);
  }
  return make(s, std::move(inputs), std::move(output), std::move(say));
}

Result<std::unique_ptr<VoiceFrontEnd>> VoiceFrontEnd::make(
    const VoiceSettings& s, std::vector<std::unique_ptr<AudioInput>> inputs,
    std::unique_ptr<SpeechOutput> output, Say say) {
  if (inputs.size() != s.microphones.size())
    return fail(Errc::Invalid, "voice: one audio input per microphone");
  std::unique_ptr<VoiceFrontEnd> v(new VoiceFrontEnd(s, std::move(output), std::move(say)));
  for (size_t i = 0; i < inputs.size(); ++i) {
    // A decoder per thread: PocketSphinx's is not shared safely.
    auto rec = Recognizer::make(s.recognizer);
    if (!rec) return std::unexpected(rec.error());
    auto mic = std::make_unique<Microphone>();
    mic->settings = s.microphones[i];
    mic->input = std::move(inputs[i]);
    mic->recognizer = std::move(*rec);
    mic->endpointer = Endpointer(s.endpoint);
    v->mics_.push_back(std::move(mic));
  }
  return v;
}

void VoiceFrontEnd::set_vocabulary(std::vector<Zone> zones, std::vector<RobotId> robots) {
  std::lock_guard lock(mutex_);
  zones_ = std::move(zones);
  robots_ = std::move(robots);
  ++generation_;
}

void VoiceFrontEnd::start() {
  for (auto& m : mics_)
    m->thread = std::thread([this, mic = m.get()] { guarded_run(*mic); });
}

void VoiceFrontEnd::stop() {
  stopping_ = true;
  for (auto& m : mics_)
    if (m->thread.joinable()) m->thread.join();
}

VoiceFrontEnd::Counts VoiceFrontEnd::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

void VoiceFrontEnd::guarded_run(Microphone& mic) {
  while (!stopping_) {
    std::string what;
    try {
      run(mic);
      return;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
      what = "an exception of unknown type";
    }
    {
      std::lock_guard lock(mutex_);
      ++counts_.failures;
    }
    count_caught("voice");
    logger("speech")->error("microphone {}: failed ({}); restarting it in a second",
                            mic.settings.id, what);
    mic.endpointer = Endpointer(settings_.endpoint);  // half an utterance is not a command
    for (int i = 0; i < 10 && !stopping_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

void VoiceFrontEnd::run(Microphone& mic) {
  auto log = logger("speech");
  log->info("microphone {} listening on {}", mic.settings.id, mic.input->describe());
  std::vector<int16_t> buffer(kSampleRate / 10);
  // A FIFO that has been quiet as long as the end-pointer's stretch of quiet (each quiet read is
  // about 100 ms): the writer has finished. Not after one quiet read: a writer that stalls for a
  // moment mid-sentence (a busy machine) would cut the utterance in two.
  const int quiet_reads_to_end = std::max(1, settings_.endpoint.end_frames / 10);
  int quiet_reads = 0;
  while (!stopping_) {
    auto n = mic.input->read(buffer);
    if (!n) {
      if (n.error().code == Errc::NotFound) {  // the file has ended: what was said so far counts
        if (auto u = mic.endpointer.flush(); !u.empty()) handle(mic, u);
        log->info("microphone {}: {}", mic.settings.id, n.error().message);
        return;
      }
      log->error("microphone {}: {}", mic.settings.id, n.error().message);
      for (int i = 0; i < 10 && !stopping_; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    if (*n == 0) {
      if (++quiet_reads == quiet_reads_to_end)
        if (auto u = mic.endpointer.flush(); !u.empty()) handle(mic, u);
      continue;
    }
    quiet_reads = 0;
    for (auto& u : mic.endpointer.push(std::span<const int16_t>(buffer.data(), *n))) {
      if (stopping_) return;
      handle(mic, u);
    }
  }
}

void VoiceFrontEnd::handle(Microphone& mic, std::span<const int16_t> utterance) {
  auto log = logger("speech");
  std::vector<Zone> zones;  // filled when the vocabulary changed since this microphone's last
  std::vector<RobotId> robots;
  {
    std::lock_guard lock(mutex_);
    ++counts_.utterances;
    if (mic.generation != generation_) {
      zones = zones_;
      robots = robots_;
      mic.generation = generation_;
    }
  }
  if (!zones.empty() || !robots.empty()) {
    auto g = mic.recognizer->load_command_grammar(std::move(zones), std::move(robots));
    if (!g) {
      log->error("microphone {}: {}", mic.settings.id, g.error().message);
    } else if (!g->skipped.empty()) {
      log->info(
          "microphone {}: zone phrases left out of the grammar (words not in the "
          "dictionary): {}",
          mic.settings.id, fmt::join(g->skipped, "; "));
    }
  }
  Recognition heard = mic.recognizer->recognize(utterance);
  log->debug("microphone {}: {:.1f} s, woke {}, \"{}\" (confidence {:.2f})", mic.settings.id,
             double(utterance.size()) / kSampleRate, heard.woke, heard.text, heard.confidence);
  if (!heard.woke) return;  // factory talk
  {
    std::lock_guard lock(mutex_);
    ++counts_.woken;
  }
  if (heard.text.empty() || heard.confidence < settings_.confidence_threshold) {
    log->info("microphone {}: not sure (\"{}\", confidence {:.2f}): asking again", mic.settings.id,
              heard.text, heard.confidence);
    {
      std::lock_guard lock(mutex_);
      ++counts_.asked_again;
    }
    speak(kSayAgain);
    return;
  }
  log->info("microphone {} heard \"{}\" (confidence {:.2f})", mic.settings.id, heard.text,
            heard.confidence);
  auto reply = say_(heard.text, mic.settings);
  if (!reply) return;
  {
    std::lock_guard lock(mutex_);
    ++counts_.carried_out;
  }
  speak(*reply);
}

void VoiceFrontEnd::speak(const std::string& text) {
  if (!output_ || stopping_) return;
  if (auto ok = output_->speak(text); !ok) logger("speech")->error("reply: {}", ok.error().message);
}

}  // namespace roboclean::speech
