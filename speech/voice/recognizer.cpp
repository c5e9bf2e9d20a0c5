#include "speech/voice/recognizer.hpp"

#include <fmt/format.h>
#include <pocketsphinx.h>

#include <cmath>

namespace roboclean::speech {

struct Recognizer::Impl {
  cmd_ln_t* config = nullptr;
  ps_decoder_t* ps = nullptr;
  RecognizerSettings settings;
  bool has_grammar = false;
  std::vector<std::string> wake_searches;  // "wake", then one per variant
  ~Impl() {
    if (ps) ps_free(ps);
    if (config) cmd_ln_free_r(config);
  }
  // One pass of the search @p name over @p pcm; the hypothesis or "".
  std::string decode(const char* name, std::span<const int16_t> pcm, double* confidence,
                     int32* path_score = nullptr) {
    if (ps_set_search(ps, name) < 0) return {};
    if (ps_start_utt(ps) < 0) return {};
    ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE);
    ps_end_utt(ps);
    int32 score = 0;
    const char* hyp = ps_get_hyp(ps, &score);
    if (path_score) *path_score = score;
    if (confidence) *confidence = logmath_exp(ps_get_logmath(ps), ps_get_prob(ps));
    return hyp ? hyp : "";
  }
};

Recognizer::Recognizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Recognizer::~Recognizer() = default;

Result<std::unique_ptr<Recognizer>> Recognizer::make(const RecognizerSettings& s) {
  auto impl = std::make_unique<Impl>();
  impl->settings = s;
  std::string threshold = fmt::format("{:g}", s.wake_threshold);
  std::string beam = fmt::format("{:g}", s.beam);
  std::string word_beam = fmt::format("{:g}", s.word_beam);
  std::string word_insertion = fmt::format("{:g}", s.word_insertion);
  impl->config = cmd_ln_init(
      nullptr, ps_args(), TRUE, "-hmm", s.hmm.c_str(), "-dict", s.dict.c_str(), "-logfn",
      "/dev/null", "-bestpath", "yes", "-kws_threshold", threshold.c_str(), "-beam", beam.c_str(),
      "-pbeam", beam.c_str(), "-wbeam", word_beam.c_str(), "-wip", word_insertion.c_str(), nullptr);
  if (!impl->config) return fail(Errc::Invalid, "pocketsphinx: bad settings");
  impl->ps = ps_init(impl->config);
  if (!impl->ps) {
    return fail(Errc::Io, fmt::format("pocketsphinx: cannot load the model {} or dictionary {}",
                                      s.hmm, s.dict));
  }
  if (ps_set_keyphrase(impl->ps, "wake", s.wake.c_str()) < 0)
    return fail(Errc::Invalid,
                fmt::format("pocketsphinx: wake phrase \"{}\" has unknown words", s.wake));
  impl->wake_searches.push_back("wake");
  std::string rest = s.wake.substr(std::min(s.wake.size(), s.wake.find(' ')));
  for (size_t i = 0; i < s.wake_variants.size(); ++i) {
    std::string word = fmt::format("wakevariant{}", i);
    std::string search = fmt::format("wake{}", i + 1);
    if (ps_add_word(impl->ps, word.c_str(), s.wake_variants[i].c_str(), TRUE) < 0 ||
        ps_set_keyphrase(impl->ps, search.c_str(), (word + rest).c_str()) < 0) {
      return fail(Errc::Invalid,
                  fmt::format("pocketsphinx: wake variant \"{}\" refused", s.wake_variants[i]));
    }
    impl->wake_searches.push_back(search);
  }
  return std::unique_ptr<Recognizer>(new Recognizer(std::move(impl)));
}

Result<void> Recognizer::set_grammar(const std::string& jsgf) {
  if (ps_set_jsgf_string(impl_->ps, "command", jsgf.c_str()) < 0)
    return fail(Errc::Invalid, "pocketsphinx: the command grammar was refused");
  impl_->has_grammar = true;
  return {};
}

std::vector<std::string> Recognizer::wake_forms() const {
  std::vector<std::string> forms{impl_->settings.wake};
  forms.insert(forms.end(), impl_->settings.wake_heard_as.begin(),
               impl_->settings.wake_heard_as.end());
  return forms;
}

bool Recognizer::knows(const std::string& word) const {
  char* phones = ps_lookup_word(impl_->ps, word.c_str());
  bool known = phones != nullptr;
  ckd_free(phones);
  return known;
}

Recognition Recognizer::recognize(std::span<const int16_t> pcm) {
  Recognition r;
  for (const auto& search : impl_->wake_searches) {
    r.woke_by_keyword = !impl_->decode(search.c_str(), pcm, nullptr).empty();
    if (r.woke_by_keyword) break;
  }
  const RecognizerSettings& s = impl_->settings;
  bool grammar_may_wake = s.grammar_wake_confidence <= 1.0;
  if ((!r.woke_by_keyword && !grammar_may_wake) || !impl_->has_grammar) {
    r.woke = r.woke_by_keyword;
    return r;
  }
  int32 score = 0;
  r.text = impl_->decode("command", pcm, &r.confidence, &score);
  r.raw = r.text;
  r.score_per_frame = double(score) / std::max(1.0, double(pcm.size()) / 160.0);
  size_t wake_size = 0;
  for (const auto& form : wake_forms()) {
    if (r.text == form || r.text.starts_with(form + " ")) wake_size = form.size();
  }
  bool said_wake = wake_size > 0;
  // The grammar alone wakes only for a command after the wake phrase.
  r.woke = r.woke_by_keyword ||
           (said_wake && r.text.size() > wake_size && r.confidence >= s.grammar_wake_confidence);
  if (said_wake) r.text = r.text.substr(std::min(r.text.size(), wake_size + 1));
  if (!r.woke) r.text.clear();
  return r;
}

}  // namespace roboclean::speech
