// [speech]: the voice front end, and its microphones as [[speech.microphone]] entries.
#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "daemon/config/config_sections.hpp"

namespace roboclean::config {
namespace {

// "alsa:NAME" -> NAME; nullopt (and an error) for anything else.
std::optional<std::string> alsa_device(Section& s, std::string_view key, const std::string& v) {
  if (v.starts_with("alsa:") && v.size() > 5) return v.substr(5);
  s.error(key, fmt::format("\"{}\" is not \"alsa:NAME\" (e.g. \"alsa:default\")", v));
  return std::nullopt;
}

// Why @p path cannot be a microphone's audio, or nullopt. By stat only: opening a FIFO for
// reading waits for a writer, and --check-config must not hang.
std::optional<std::string> audio_file_problem(const std::string& path) {
  if (path.empty()) return "empty (a file or FIFO of 16 kHz PCM)";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fmt::format("{}: {}", path, std::strerror(errno));
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    return fmt::format("{}: not a regular file or a FIFO", path);
  }
  return std::nullopt;
}

// Why @p path cannot be the speaker adaptation transform, or nullopt; its contents are checked
// against the acoustic model when the recogniser loads it.
std::optional<std::string> transform_file_problem(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fmt::format("{}: {}", path, std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    return fmt::format("{}: not a regular file (tools/speech/adapt.py writes one)", path);
  return std::nullopt;
}

void parse_microphone(Section s, std::set<std::string>& ids, DaemonConfig& c) {
  SpeechMicrophone m;
  m.id = s.string("id").value_or("");
  if (m.id.empty()) s.error("id", "missing (a name for the microphone)");
  if (!m.id.empty() && !ids.insert(m.id).second) s.error("id", "duplicate microphone id");
  if (auto d = s.string("device")) m.device = alsa_device(s, "device", *d).value_or("");
  if (auto f = s.file_path("file")) {
    m.file = *f;
    if (auto problem = audio_file_problem(*f)) s.error("file", *problem);
  }
  if (s.has("device") && s.has("file")) {
    s.error("file", "give device or file, not both");
  } else if (!s.has("device") && !s.has("file")) {
    s.error("device", "missing (\"alsa:NAME\", or file = a file or FIFO of 16 kHz PCM)");
  }
  if (auto r = s.integer("robot", 1, 10'000)) {
    m.robot = RobotId(*r);
    if (c.factory_map && *r > c.factory_map->robot_count) {
      s.error("robot", fmt::format("robot {} is not on the map ({} robots)", *r,
                                   c.factory_map->robot_count));
    }
  }
  if (auto z = s.integer("zone", 0, INT64_MAX)) {
    m.zone = *z;
    if (find_zone(c.zones, std::to_string(*z)) == nullptr)
      s.error("zone", fmt::format("no zone {}", *z));
  }
  s.reject_unknown();
  c.speech.microphones.push_back(std::move(m));
}

}  // namespace

void parse_speech(Section s, DaemonConfig& c) {
  if (!s.present()) return;
  SpeechSettings& sp = c.speech;
  sp.enabled = true;
  if (auto w = s.string("wake_phrase")) {
    if (w->empty() || w->find_first_not_of("abcdefghijklmnopqrstuvwxyz '") != std::string::npos) {
      s.error("wake_phrase", "lower-case words only (the recogniser's dictionary has them)");
    }
    sp.wake_phrase = *w;
  }
  if (auto t = s.number("wake_threshold", 1e-100, 1.0)) sp.wake_threshold = *t;
  if (auto t = s.number("confidence", 0.0, 1.0)) sp.confidence = *t;
  if (auto f = s.file_path("adaptation")) {
    sp.adaptation = *f;
    if (auto problem = transform_file_problem(*f)) s.error("adaptation", *problem);
  }
  if (auto v = s.string("voice")) {
    if (v->empty()) s.error("voice", "empty (an espeak-ng voice such as \"en-us\")");
    sp.voice = *v;
  }
  if (auto r = s.string("reply")) {
    sp.reply_device = *r == "none" ? "" : alsa_device(s, "reply", *r).value_or("");
  }
  if (auto f = s.file_path("reply_file")) sp.reply_file = *f;
  if (auto f = s.file_path("reply_text_file")) sp.reply_text_file = *f;
  if (s.has("reply") && (s.has("reply_file") || s.has("reply_text_file"))) {
    s.error("reply", "give reply (a loudspeaker) or reply_file / reply_text_file, not both");
  }
  std::set<std::string> ids;
  if (const toml::array* list = s.table_array("microphone")) {
    for (size_t i = 0; i < list->size(); ++i) {
      parse_microphone(
          Section((*list)[i].as_table(), fmt::format("speech.microphone[{}]", i), s.errors()), ids,
          c);
    }
  }
  if (sp.microphones.empty() && !s.has("microphone")) {
    s.error("microphone", "no [[speech.microphone]] (remove [speech] to run without a voice)");
  }
  s.reject_unknown();
}

}  // namespace roboclean::config
