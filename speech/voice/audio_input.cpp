#include "speech/voice/audio_input.hpp"

#include <alsa/asoundlib.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace roboclean::speech {
namespace {

class AlsaInput final : public AudioInput {
 public:
  AlsaInput(snd_pcm_t* pcm, std::string device) : pcm_(pcm), device_(std::move(device)) {}
  ~AlsaInput() override { snd_pcm_close(pcm_); }

  Result<size_t> read(std::span<int16_t> out) override {
    // At most 100 ms at a time, so the loop can notice a stop.
    size_t frames = std::min<size_t>(out.size(), kSampleRate / 10);
    snd_pcm_sframes_t n = snd_pcm_readi(pcm_, out.data(), frames);
    if (n < 0) {
      // An overrun (the daemon was slow to read): what was lost is lost; read on. Not 0 samples:
      // that means silence to the caller, which would cut the utterance in two.
      if (int r = snd_pcm_recover(pcm_, int(n), 1); r < 0)
        n = r;
      else
        n = snd_pcm_readi(pcm_, out.data(), frames);
    }
    if (n < 0) return fail(Errc::Io, fmt::format("alsa:{}: {}", device_, snd_strerror(int(n))));
    return size_t(n);
  }
  std::string describe() const override { return "alsa:" + device_; }

 private:
  snd_pcm_t* pcm_;
  std::string device_;
};

class FileInput final : public AudioInput {
 public:
  FileInput(int fd, std::string path, bool fifo) : fd_(fd), path_(std::move(path)), fifo_(fifo) {}
  ~FileInput() override { ::close(fd_); }

  Result<size_t> read(std::span<int16_t> out) override {
    pollfd p{fd_, POLLIN, 0};
    int ready = ::poll(&p, 1, 100);
    if (ready < 0 && errno != EINTR) return fail(Errc::Io, path_ + ": " + std::strerror(errno));
    if (ready <= 0) return size_t(0);
    // Bytes, with an odd byte kept for the next read.
    auto* bytes = reinterpret_cast<char*>(out.data());
    size_t have = carry_ ? 1 : 0;
    if (carry_) bytes[0] = carry_byte_;
    ssize_t n = ::read(fd_, bytes + have, out.size() * 2 - have);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) return size_t(0);
      return fail(Errc::Io, path_ + ": " + std::strerror(errno));
    }
    if (n == 0 && !fifo_) return fail(Errc::NotFound, path_ + ": end of file");
    have += size_t(n);
    carry_ = have % 2 == 1;
    if (carry_) carry_byte_ = bytes[have - 1];
    return have / 2;
  }
  std::string describe() const override { return "file:" + path_; }

 private:
  int fd_;
  std::string path_;
  bool fifo_;
  bool carry_ = false;
  char carry_byte_ = 0;
};

}  // namespace

Result<std::unique_ptr<AudioInput>> open_alsa_input(const std::string& device) {
  snd_pcm_t* pcm = nullptr;
  int rc = snd_pcm_open(&pcm, device.c_str(), SND_PCM_STREAM_CAPTURE, 0);
  if (rc < 0) return fail(Errc::Io, fmt::format("alsa:{}: {}", device, snd_strerror(rc)));
  // A 2 s buffer: the same thread decodes each utterance (up to about 0.6 s) before it reads
  // again, and what is said meanwhile must wait in the buffer, not be overrun.
  rc = snd_pcm_set_params(pcm, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 1, kSampleRate,
                          1, 2'000'000);
  if (rc < 0) {
    snd_pcm_close(pcm);
    return fail(Errc::Io,
                fmt::format("alsa:{}: 16 kHz mono capture: {}", device, snd_strerror(rc)));
  }
  return std::unique_ptr<AudioInput>(new AlsaInput(pcm, device));
}

Result<std::unique_ptr<AudioInput>> open_file_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fail(Errc::Io, path + ": " + std::strerror(errno));
  bool fifo = S_ISFIFO(st.st_mode);
  // A FIFO is opened read-write: the open does not wait for a writer, and a writer that closes
  // is not an end (the next one goes on).
  int fd = ::open(path.c_str(), (fifo ? O_RDWR : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return fail(Errc::Io, path + ": " + std::strerror(errno));
  return std::unique_ptr<AudioInput>(new FileInput(fd, path, fifo));
}

}  // namespace roboclean::speech
