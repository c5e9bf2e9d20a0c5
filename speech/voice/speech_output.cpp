#include "speech/voice/speech_output.hpp"

#include <alsa/asoundlib.h>
#include <espeak-ng/speak_lib.h>
#include <fmt/format.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>

namespace roboclean::speech {
namespace {

std::mutex espeak_mutex;  // espeak-ng keeps one global synthesiser
int espeak_rate = 0;      // its sample rate once initialised

int collect(short* wav, int n, espeak_EVENT* events) {
  if (wav != nullptr && n > 0 && events != nullptr && events->user_data != nullptr) {
    auto* out = static_cast<std::vector<int16_t>*>(events->user_data);
    out->insert(out->end(), wav, wav + n);
  }
  return 0;
}

void put_le(std::string& s, uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i)
    s.push_back(char((v >> (8 * i)) & 0xff));
}

// Written beside and renamed, so a reader never sees half a reply.
Result<void> replace_file(const std::string& path, const std::string& bytes) {
  std::string tmp = path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    if (!out.flush()) return fail(Errc::Io, tmp + ": cannot write the reply");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return fail(Errc::Io, path + ": " + std::strerror(errno));
  return {};
}

std::string wav_bytes(const SynthesizedSpeech& speech) {
  uint32_t data = uint32_t(speech.samples.size() * 2);
  std::string s = "RIFF";
  put_le(s, 36 + data, 4);
  s += "WAVEfmt ";
  put_le(s, 16, 4);
  put_le(s, 1, 2);  // PCM
  put_le(s, 1, 2);  // mono
  put_le(s, uint32_t(speech.sample_rate), 4);
  put_le(s, uint32_t(speech.sample_rate * 2), 4);
  put_le(s, 2, 2);
  put_le(s, 16, 2);
  s += "data";
  put_le(s, data, 4);
  s.append(reinterpret_cast<const char*>(speech.samples.data()), data);
  return s;
}

class AlsaOutput final : public SpeechOutput {
 public:
  AlsaOutput(std::string device, std::string voice)
      : device_(std::move(device)), voice_(std::move(voice)) {}

  Result<void> speak(const std::string& text) override {
    auto speech = synthesize(text, voice_);
    if (!speech) return std::unexpected(speech.error());
    std::lock_guard lock(mutex_);  // one reply at a time on the loudspeaker
    snd_pcm_t* pcm = nullptr;
    int rc = snd_pcm_open(&pcm, device_.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
    if (rc < 0) return fail(Errc::Io, fmt::format("alsa:{}: {}", device_, snd_strerror(rc)));
    rc = snd_pcm_set_params(pcm, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 1,
                            unsigned(speech->sample_rate), 1, 200'000);
    const int16_t* p = speech->samples.data();
    size_t left = speech->samples.size();
    while (rc >= 0 && left > 0) {
      snd_pcm_sframes_t n = snd_pcm_writei(pcm, p, left);
      if (n < 0) n = snd_pcm_recover(pcm, int(n), 1);
      if (n < 0) {
        rc = int(n);
        break;
      }
      p += n;
      left -= size_t(n);
    }
    if (rc >= 0) snd_pcm_drain(pcm);
    snd_pcm_close(pcm);
    if (rc < 0) return fail(Errc::Io, fmt::format("alsa:{}: {}", device_, snd_strerror(rc)));
    return {};
  }

 private:
  std::string device_;
  std::string voice_;
  std::mutex mutex_;
};

class FileOutput final : public SpeechOutput {
 public:
  FileOutput(std::string wav, std::string text, std::string voice)
      : wav_(std::move(wav)), text_(std::move(text)), voice_(std::move(voice)) {}

  Result<void> speak(const std::string& text) override {
    std::lock_guard lock(mutex_);
    if (!wav_.empty()) {
      auto speech = synthesize(text, voice_);
      if (!speech) return std::unexpected(speech.error());
      if (auto ok = replace_file(wav_, wav_bytes(*speech)); !ok) return ok;
    }
    if (!text_.empty()) {
      std::ofstream out(text_, std::ios::app);
      out << text << '\n';
      if (!out.flush()) return fail(Errc::Io, text_ + ": cannot append the reply");
    }
    return {};
  }

 private:
  std::string wav_, text_, voice_;
  std::mutex mutex_;
};

}  // namespace

Result<SynthesizedSpeech> synthesize(const std::string& text, const std::string& voice) {
  std::lock_guard lock(espeak_mutex);
  if (espeak_rate == 0) {
    int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, 0);
    if (rate <= 0) return fail(Errc::Io, "espeak-ng: cannot initialise (espeak-ng-data missing?)");
    espeak_rate = rate;
    espeak_SetSynthCallback(collect);
  }
  if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
    return fail(Errc::Invalid, fmt::format("espeak-ng: no voice \"{}\"", voice));
  SynthesizedSpeech out;
  out.sample_rate = espeak_rate;
  espeak_ERROR rc = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                 espeakCHARS_UTF8, nullptr, &out.samples);
  if (rc != EE_OK) return fail(Errc::Io, "espeak-ng: synthesis failed");
  return out;
}

Result<std::unique_ptr<SpeechOutput>> open_alsa_output(const std::string& device,
                                                       const std::string& voice) {
  // Fail at start, not at the first reply, when the voice or the device is wrong.
  if (auto probe = synthesize("", voice); !probe) return std::unexpected(probe.error());
  snd_pcm_t* pcm = nullptr;
  int rc = snd_pcm_open(&pcm, device.c_str(), SND_PCM_STREAM_PLAYBACK, SND_PCM_NONBLOCK);
  if (rc < 0) return fail(Errc::Io, fmt::format("alsa:{}: {}", device, snd_strerror(rc)));
  snd_pcm_close(pcm);
  return std::unique_ptr<SpeechOutput>(new AlsaOutput(device, voice));
}

std::unique_ptr<SpeechOutput> open_file_output(const std::string& wav_path,
                                               const std::string& text_path,
                                               const std::string& voice) {
  return std::make_unique<FileOutput>(wav_path, text_path, voice);
}

}  // namespace roboclean::speech
