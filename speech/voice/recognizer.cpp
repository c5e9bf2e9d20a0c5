#include "speech/voice/recognizer.hpp"

#include <fmt/format.h>
#include <pocketsphinx.h>
#include <sphinxbase/jsgf.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>

#include "speech/voice/mllr_file.hpp"

namespace roboclean::speech {

namespace {

// The CMU phone set of PocketSphinx's en-us model: one word per phone makes the free phone loop
// that the confidence measures a path against.
constexpr const char* kPhones[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH",
                                   "EH", "ER", "EY", "F",  "G",  "HH", "IH", "IY", "JH", "K",
                                   "L",  "M",  "N",  "NG", "OW", "OY", "P",  "R",  "S",  "SH",
                                   "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH"};
// Acoustic scores are log base 1.0001, shifted right by 10 bits (PocketSphinx's SENSCR_SHIFT):
// one unit is 1024 * ln(1.0001) nats.
constexpr double kNatsPerScoreUnit = 1024 * 9.9995e-5;
// mllr_solve's transform of the en-us model is about 6 KB.
constexpr size_t kMaxMllrBytes = 1 << 20;

struct Decode {
  std::string text;
  long acoustic = 0;  // the best path's acoustic score
  int frames = 0;
};

// jsgf_get_rule() of this version finds no name; the iterator does.
jsgf_rule_t* find_rule(jsgf_t* doc, const std::string& full_name) {
  jsgf_rule_t* found = nullptr;
  for (jsgf_rule_iter_t* it = jsgf_rule_iter(doc); it; it = jsgf_rule_iter_next(it)) {
    if (!found && full_name == jsgf_rule_name(jsgf_rule_iter_rule(it)))
      found = jsgf_rule_iter_rule(it);
  }
  return found;
}

}  // namespace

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
  // One pass of the search @p name over @p pcm.
  Decode decode(const char* name, std::span<const int16_t> pcm) {
    Decode d;
    if (ps_set_search(ps, name) < 0 || ps_start_utt(ps) < 0) return d;
    ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE);
    ps_end_utt(ps);
    int32 score = 0;
    const char* hyp = ps_get_hyp(ps, &score);
    d.text = hyp ? hyp : "";
    d.frames = ps_get_n_frames(ps);
    for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
      int32 acoustic = 0, language = 0, back = 0;
      ps_seg_prob(seg, &acoustic, &language, &back);
      d.acoustic += acoustic;
    }
    return d;
  }
  // Applies the MLLR transform at @p path, checked first against the model's feature streams.
  Result<void> adapt(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return fail(Errc::Io, fmt::format("{}: {}", path, std::strerror(errno)));
    std::string text(kMaxMllrBytes + 1, '\0');
    in.read(text.data(), std::streamsize(text.size()));
    text.resize(size_t(in.gcount()));
    if (text.size() > kMaxMllrBytes)
      return fail(Errc::Invalid,
                  fmt::format("{}: larger than an MLLR transform ({} bytes)", path, kMaxMllrBytes));
    const char* svspec = cmd_ln_str_r(config, "-svspec");
    const char* feat = cmd_ln_str_r(config, "-feat");
    // 1s_c_d_dd: cepstra, deltas and double deltas in one vector; what the en-us model uses.
    if (!svspec && (!feat || std::strcmp(feat, "1s_c_d_dd") != 0))
      return fail(Errc::Invalid, fmt::format("{}: the model's features ({}) are not ones this "
                                             "adaptation supports",
                                             path, feat ? feat : "unknown"));
    auto sizes = stream_sizes_of(svspec ? svspec : "", 3 * int(cmd_ln_int32_r(config, "-ceplen")));
    if (!sizes) return fail(Errc::Invalid, path + ": " + sizes.error().message);
    if (auto ok = check_mllr(text, path, *sizes); !ok) return ok;
    ps_mllr_t* mllr = ps_mllr_read(path.c_str());
    if (!mllr || !ps_update_mllr(ps, mllr)) {
      if (mllr) ps_mllr_free(mllr);
      return fail(Errc::Invalid, fmt::format("{}: PocketSphinx refused the transform", path));
    }
    return {};
  }
  // The free phone loop: any sequence of phones.
  bool add_phone_loop() {
    std::string jsgf = "#JSGF V1.0;\ngrammar phones;\npublic <phones> = (";
    for (const char* phone : kPhones) {
      std::string word = std::string("phone_") + phone;
      if (ps_add_word(ps, word.c_str(), phone, FALSE) < 0) return false;
      jsgf += (phone == kPhones[0] ? "" : " | ") + word;
    }
    jsgf += ")*;\n";
    return set_searches(jsgf, {"phones"});
  }
  // One search per public rule of @p jsgf, named as the rule. (ps_set_jsgf_string() of this
  // version leaks the grammar it builds: LeakSanitizer finds it.)
  bool set_searches(const std::string& jsgf, std::initializer_list<const char*> rule_names) {
    jsgf_t* doc = jsgf_parse_string(jsgf.c_str(), nullptr);
    if (!doc) return false;
    float32 language_weight = float32(cmd_ln_float_r(config, "-lw"));
    bool ok = true;
    for (const char* rule_name : rule_names) {
      jsgf_rule_t* rule = find_rule(doc, fmt::format("<{}.{}>", jsgf_grammar_name(doc), rule_name));
      fsg_model_t* fsg =
          rule ? jsgf_build_fsg(doc, rule, ps_get_logmath(ps), language_weight) : nullptr;
      ok = ok && fsg && ps_set_fsg(ps, rule_name, fsg) >= 0;
      if (fsg) fsg_model_free(fsg);
    }
    jsgf_grammar_free(doc);
    return ok;
  }
  // How well @p heard fits the audio against the best phone sequence: the per-frame likelihood
  // ratio, 0..1 (1: the grammar explains the audio as well as any phones do).
  double confidence(const Decode& heard, std::span<const int16_t> pcm) {
    if (heard.frames <= 0) return 0.0;
    Decode any_phones = decode("phones", pcm);
    double gap = double(heard.acoustic - any_phones.acoustic) / heard.frames;
    return std::clamp(std::exp(gap * kNatsPerScoreUnit), 0.0, 1.0);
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
  if (!s.mllr.empty())
    if (auto ok = impl->adapt(s.mllr); !ok)  // Unsupported: restarting will not mend the file
      return fail(Errc::Unsupported, "speech adaptation: " + ok.error().message);
  if (ps_set_keyphrase(impl->ps, "wake", s.wake.c_str()) < 0)
    return fail(Errc::Invalid,
                fmt::format("pocketsphinx: wake phrase \"{}\" has unknown words", s.wake));
  impl->wake_searches.push_back("wake");
  if (!impl->add_phone_loop())
    return fail(Errc::Invalid, fmt::format("pocketsphinx: the model {} lacks the CMU phones the "
                                           "confidence is measured with",
                                           s.hmm));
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
  if (!impl_->set_searches(jsgf, {"listening", "woken"}))
    return fail(Errc::Invalid,
                "pocketsphinx: the command grammar (rules <listening> and <woken>) "
                "was refused");
  impl_->has_grammar = true;
  return {};
}

Result<GrammarOutput> Recognizer::load_command_grammar(std::vector<Zone> zones,
                                                       std::vector<RobotId> robots) {
  GrammarInput in;
  in.zones = std::move(zones);
  in.robots = std::move(robots);
  in.wake = wake_forms();
  in.known_word = [this](std::string_view w) { return knows(std::string(w)); };
  GrammarOutput g = make_grammar(in);
  if (auto ok = set_grammar(g.jsgf); !ok) return std::unexpected(ok.error());
  return g;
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

size_t Recognizer::wake_prefix(const std::string& text) const {
  size_t size = 0;
  for (const auto& form : wake_forms()) {
    if (text == form || text.starts_with(form + " ")) size = std::max(size, form.size());
  }
  return size;
}

Recognition Recognizer::recognize(std::span<const int16_t> pcm) {
  Recognition r;
  for (const auto& search : impl_->wake_searches) {
    r.woke_by_keyword = !impl_->decode(search.c_str(), pcm).text.empty();
    if (r.woke_by_keyword) break;
  }
  const RecognizerSettings& s = impl_->settings;
  bool grammar_may_wake = s.grammar_wake_confidence <= 1.0;
  if ((!r.woke_by_keyword && !grammar_may_wake) || !impl_->has_grammar) {
    r.woke = r.woke_by_keyword;
    return r;
  }
  Decode heard = impl_->decode("listening", pcm);
  size_t wake_size = wake_prefix(heard.text);
  if (r.woke_by_keyword && wake_size == 0) {
    heard = impl_->decode("woken", pcm);
    wake_size = wake_prefix(heard.text);
  }
  r.raw = heard.text;
  // The grammar alone wakes only for a command after the wake phrase.
  bool grammar_woke = wake_size > 0 && heard.text.size() > wake_size;
  if (r.woke_by_keyword || grammar_woke) r.confidence = impl_->confidence(heard, pcm);
  r.woke = r.woke_by_keyword || (grammar_woke && r.confidence >= s.grammar_wake_confidence);
  if (r.woke)
    r.text = heard.text.substr(wake_size ? std::min(heard.text.size(), wake_size + 1) : 0);
  return r;
}

}  // namespace roboclean::speech
