// The speech benchmark (not a ctest test): every utterance of a corpus made by
// tools/speech/make_corpus.sh through the recogniser and the command language, on the bundled
// zones. Prints intent accuracy clean and noisy (the intent heard equals the intent of the
// sentence said), the false-trigger rate on factory talk (anything that would act), and the
// latency from the end of an utterance to its intent, then the accuracy by voice. Like the
// daemon's front end it acts only on a woken utterance at or above the confidence threshold.
//   build/bench/speech_bench CORPUS/manifest.tsv [--verbose]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/config/config_load.hpp"
#include "speech/language/parser.hpp"
#include "speech/voice/recognizer.hpp"

using namespace roboclean;
using namespace roboclean::speech;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: speech_bench MANIFEST [--verbose] [--wake-threshold X] [--grammar-wake C] "
                 "[--word-insertion W] [--confidence C] [--mllr FILE] [--dump]\n";
    return 2;
  }
  bool verbose = false;
  bool dump = false;  // one line per utterance, to try --grammar-wake values offline
  RecognizerSettings rs;
  double confidence_threshold = config::SpeechSettings{}.confidence;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--verbose") == 0) verbose = true;
    if (std::strcmp(argv[i], "--dump") == 0) dump = true;
    if (std::strcmp(argv[i], "--wake-variant") == 0 && i + 1 < argc)
      rs.wake_variants.push_back(argv[++i]);  // e.g. "R OW B AH"
    if (std::strcmp(argv[i], "--mllr") == 0 && i + 1 < argc) rs.mllr = argv[++i];
    if (std::strcmp(argv[i], "--wake-threshold") == 0 && i + 1 < argc)
      rs.wake_threshold = std::atof(argv[++i]);
    if (std::strcmp(argv[i], "--word-insertion") == 0 && i + 1 < argc)
      rs.word_insertion = std::atof(argv[++i]);
    if (std::strcmp(argv[i], "--confidence") == 0 && i + 1 < argc)
      confidence_threshold = std::atof(argv[++i]);
    if (std::strcmp(argv[i], "--grammar-wake") == 0 && i + 1 < argc)
      rs.grammar_wake_confidence = std::atof(argv[++i]);
  }
  config::LoadOptions o;
  o.path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/roboclean.sim.toml";
  o.env.state_directory = "/tmp";
  auto cfg = config::load_config(o);
  if (!cfg) {
    std::cerr << cfg.error().message << "\n";
    return 1;
  }
  auto rec = Recognizer::make(rs);
  if (!rec) {
    std::cerr << rec.error().message << "\n";
    return 1;
  }
  if (auto g = (*rec)->load_command_grammar(cfg->zones, {1, 2, 3}); !g) {
    std::cerr << g.error().message << "\n";
    return 1;
  }
  ParseContext ctx;
  ctx.zones = cfg->zones;
  ctx.robots = {{1, ""}, {2, ""}, {3, ""}};
  ctx.now = TimePoint(std::chrono::hours(24 * 365 * 54));

  std::string base = argv[1];
  base = base.substr(0, base.rfind('/') + 1);
  std::ifstream manifest(argv[1]);
  struct Tally {
    int n = 0, right = 0, wrong_action = 0;  // wrong_action: a command acted on as another
  };
  Tally clean, noisy, talk_clean, talk_noisy;
  std::map<std::string, Tally> by_voice;  // commands, clean and noisy
  std::vector<double> latency_ms;
  for (std::string line; std::getline(manifest, line);) {
    std::istringstream in(line);
    std::string file, kind, noisy_flag, said, voice;
    std::getline(in, file, '\t');
    std::getline(in, kind, '\t');
    std::getline(in, noisy_flag, '\t');
    std::getline(in, said, '\t');
    std::getline(in, voice);
    voice = voice.substr(0, voice.find('/'));
    std::ifstream f(base + file, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), {});
    std::vector<int16_t> pcm(bytes.size() / 2);
    std::memcpy(pcm.data(), bytes.data(), pcm.size() * 2);
    // The whole utterance has arrived: from here to the intent is what a speaker waits for.
    auto t0 = std::chrono::steady_clock::now();
    Recognition r = (*rec)->recognize(pcm);
    bool heard_enough = r.woke && !r.text.empty() && r.confidence >= confidence_threshold;
    Intent heard = heard_enough ? parse_command(r.text, ctx) : Intent{};
    auto t1 = std::chrono::steady_clock::now();
    latency_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    bool is_noisy = noisy_flag == "1";
    bool right = false;
    if (kind == "command") {
      Intent meant = parse_command(said, ctx);
      right = heard_enough && describe(heard) == describe(meant);
      bool wrong_action = heard_enough && !right && heard.kind != IntentKind::NotUnderstood;
      for (Tally* t : {&(is_noisy ? noisy : clean), &by_voice[voice]}) {
        ++t->n;
        t->right += right;
        t->wrong_action += wrong_action;
      }
    } else {
      bool acted = heard_enough && heard.kind != IntentKind::NotUnderstood;
      right = !acted;
      Tally& t = is_noisy ? talk_noisy : talk_clean;
      ++t.n;
      t.right += right;
    }
    if (dump) {
      // Right and acted as if every woken utterance were acted on, to try thresholds offline.
      Intent woken = r.woke ? parse_command(r.text, ctx) : Intent{};
      bool acted = r.woke && woken.kind != IntentKind::NotUnderstood;
      bool same = kind == "command" && describe(woken) == describe(parse_command(said, ctx));
      std::cout << fmt::format("DUMP\t{}\t{}\t{}\t{}\t{:.4f}\t{}\t{}\t{}\t{}\n", kind,
                               is_noisy ? 1 : 0, r.woke_by_keyword ? 1 : 0, r.woke ? 1 : 0,
                               r.confidence, same ? 1 : 0, acted ? 1 : 0, file, voice);
    }
    if (verbose && !right) {
      std::cout << fmt::format(
          "MISS {} {} [{}] said \"{}\" heard \"{}\" (woke {}, keyword {}, confidence {:.3f}) -> "
          "{}\n",
          file, voice, kind, said, r.raw, r.woke, r.woke_by_keyword, r.confidence, describe(heard));
    }
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  auto pct = [&](double p) {
    return latency_ms.empty() ? 0.0 : latency_ms[size_t(p * double(latency_ms.size() - 1))];
  };
  auto rate = [](const Tally& t) { return t.n ? 100.0 * t.right / t.n : 0.0; };
  auto false_rate = [](const Tally& t) { return t.n ? 100.0 * (t.n - t.right) / t.n : 0.0; };
  std::cout << fmt::format("intent accuracy, clean: {:.1f} % ({}/{}), acted on wrongly {}\n",
                           rate(clean), clean.right, clean.n, clean.wrong_action);
  std::cout << fmt::format(
      "intent accuracy, noisy (10 dB SNR): {:.1f} % ({}/{}), acted on wrongly {}\n", rate(noisy),
      noisy.right, noisy.n, noisy.wrong_action);
  std::cout << fmt::format(
      "false triggers on factory talk: clean {:.1f} % ({}/{}), noisy {:.1f} % "
      "({}/{})\n",
      false_rate(talk_clean), talk_clean.n - talk_clean.right, talk_clean.n, false_rate(talk_noisy),
      talk_noisy.n - talk_noisy.right, talk_noisy.n);
  std::cout << fmt::format(
      "latency end of utterance -> intent: median {:.0f} ms, p95 {:.0f} ms, "
      "max {:.0f} ms\n",
      pct(0.5), pct(0.95), pct(1.0));
  std::cout << fmt::format("confidence threshold {:g}; intent accuracy by voice (clean and noisy):",
                           confidence_threshold);
  for (const auto& [voice, t] : by_voice)
    std::cout << fmt::format(" {} {:.0f} %", voice.empty() ? "?" : voice, rate(t));
  std::cout << "\n";
  return 0;
}
