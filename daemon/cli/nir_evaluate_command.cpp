// roboclean nir evaluate: how well the allergen classifier names what it knows and refuses what
// it does not, on labelled spectra.
//   --csv TRAIN --test FILE   train with the full procedure on TRAIN, measure on FILE
//   --csv TRAIN --cv K        K-fold cross-validation of the whole procedure on TRAIN
//   --model MODEL --test FILE measure a trained model (no open-set check: it needs training data)
// Leave-one-class-out (the open-set check) runs with --csv unless --no-open-set: with the
// parameters chosen on the whole training set, or with --open-set nested re-running the choice.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/nir_options.hpp"
#include "nir_sensor/spectral/evaluation.hpp"

namespace roboclean::cli {
namespace {

using namespace roboclean::nir;

constexpr const char* kUsage =
    "usage: roboclean nir evaluate --csv TRAIN (--test FILE | --cv K) [--json]\n"
    "           [--no-open-set | --open-set chosen|nested]\n"
    "           [--range LO HI] [--grid LO HI STEP] [training options of `nir train`]\n"
    "       roboclean nir evaluate --model MODEL --test FILE [--json] [--input KIND]";

std::string percent(int n, int of) {
  return fmt::format("{}/{} = {:.1f}%", n, of, of > 0 ? 100.0 * n / of : 0.0);
}

nlohmann::json share(int n, int of) {
  return of > 0 ? nlohmann::json(static_cast<double>(n) / of) : nlohmann::json(nullptr);
}

nlohmann::json to_json(const EvaluationReport& r) {
  const Confusion& c = r.confusion;
  std::vector<std::string> columns = c.classes;
  columns.push_back("unknown");
  nlohmann::json doc = {
      {"mode", r.mode},
      {"chosen", r.chosen},
      {"confusion", {{"truths", c.truths}, {"columns", columns}, {"counts", c.counts}}},
      {"known", c.known},
      {"accepted_correct", c.accepted_correct},
      {"wrongly_named", c.wrongly_named},
      {"refused", c.refused},
      {"accepted_correct_share", share(c.accepted_correct, c.known)},
      {"wrongly_named_share", share(c.wrongly_named, c.known)},
      {"refused_share", share(c.refused, c.known)},
      {"foreign", c.foreign},
      {"foreign_refused", c.foreign_refused}};
  if (r.open_set) {
    nlohmann::json classes = nlohmann::json::array();
    for (const auto& oc : r.open_set->classes) {
      classes.push_back({{"label", oc.label},
                         {"spectra", oc.spectra},
                         {"refused", oc.refused},
                         {"test_spectra", oc.test_spectra},
                         {"test_refused", oc.test_refused},
                         {"most_named", oc.most_named}});
    }
    doc["open_set"] = {{"mode", r.open_set->mode == OpenSetMode::Chosen ? "chosen" : "nested"},
                       {"spectra", r.open_set->spectra},
                       {"refused", r.open_set->refused},
                       {"refused_share", share(r.open_set->refused, r.open_set->spectra)},
                       {"test_spectra", r.open_set->test_spectra},
                       {"test_refused", r.open_set->test_refused},
                       {"classes", classes}};
  }
  return doc;
}

void print(const EvaluationReport& r) {
  const Confusion& c = r.confusion;
  for (size_t i = 0; i < r.chosen.size(); ++i) {
    std::cout << (r.chosen.size() == 1 ? std::string("model: ") : fmt::format("fold {}: ", i + 1))
              << r.chosen[i] << "\n";
  }
  std::cout << fmt::format("{}: confusion matrix (rows: true label, columns: named as)\n", r.mode);
  size_t width = 8;
  for (const auto& t : c.truths)
    width = std::max(width, t.size() + 1);
  std::cout << fmt::format("{:<{}}", "", width);
  for (const auto& name : c.classes)
    std::cout << fmt::format(" {:>{}}", name, std::max<size_t>(name.size(), 4));
  std::cout << "  unknown\n";
  for (size_t t = 0; t < c.truths.size(); ++t) {
    std::cout << fmt::format("{:<{}}", c.truths[t], width);
    for (size_t k = 0; k < c.classes.size(); ++k)
      std::cout << fmt::format(" {:>{}}", c.counts[t][k], std::max<size_t>(c.classes[k].size(), 4));
    std::cout << fmt::format("  {:>7}\n", c.counts[t].back());
  }
  std::cout << "accepted and correct: " << percent(c.accepted_correct, c.known) << "\n";
  std::cout << "wrongly named:        " << percent(c.wrongly_named, c.known) << "\n";
  std::cout << "refused as unknown:   " << percent(c.refused, c.known) << "\n";
  if (c.foreign > 0) {
    std::cout << "materials the model has no class for, refused: "
              << percent(c.foreign_refused, c.foreign) << "\n";
  }
  if (r.open_set) {
    std::cout << (r.open_set->mode == OpenSetMode::Chosen
                      ? "open set (each class left out in turn; parameters as chosen on the "
                        "whole training set: " +
                            r.open_set->parameters + "):\n"
                      : std::string("open set (each class left out in turn; model choice re-run "
                                    "without it):\n"));
    for (const auto& oc : r.open_set->classes) {
      std::cout << fmt::format("  {:<16} {}", oc.label, percent(oc.refused, oc.spectra));
      if (oc.refused < oc.spectra) std::cout << " refused, others named " << oc.most_named;
      std::cout << "\n";
    }
    std::cout << "left-out-class spectra refused: "
              << percent(r.open_set->refused, r.open_set->spectra);
    if (r.open_set->test_spectra > 0) {
      std::cout << " (of the test file's: "
                << percent(r.open_set->test_refused, r.open_set->test_spectra) << ")";
    }
    std::cout << "\n";
  }
}

}  // namespace

int nir_evaluate(Args& args) {
  bool json = args.flag("--json");
  std::optional<OpenSetMode> open_set = OpenSetMode::Chosen;
  if (args.flag("--no-open-set")) open_set.reset();
  if (auto w = args.value("--open-set")) {
    if (*w == "nested")
      open_set = OpenSetMode::Nested;
    else if (*w != "chosen")
      args.error("--open-set: '" + *w + "' is neither 'chosen' nor 'nested'");
  }
  auto csv = args.value("--csv");
  auto model_path = args.value("--model");
  auto test = args.value("--test");
  std::optional<long long> cv;
  if (auto w = args.value("--cv")) cv = to_integer(args, "--cv", *w);
  auto shape = NirTableShape::parse(args);
  TrainOptions opt;
  nir_training_options(args, opt);
  if (csv && model_path) args.error("--csv and --model exclude each other");
  if (!csv && !model_path) args.error("missing --csv TRAIN or --model MODEL");
  if (model_path && !test) args.error("--model needs --test FILE");
  if (csv && !test && !cv) args.error("--csv needs --test FILE or --cv K");
  if (test && cv) args.error("--test and --cv exclude each other");
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);

  EvaluationReport rep;
  if (model_path) {
    auto model = AllergenModel::load(*model_path);
    if (!model) return nir_report(model.error());
    auto table = shape.read(*test);
    if (!table) return nir_report(table.error());
    auto conf = confusion_on(*model, *table, opt.input);
    if (!conf) return nir_report(Error{conf.error().code, *test + ":" + conf.error().message});
    rep.mode = "test file";
    rep.confusion = std::move(*conf);
  } else {
    auto training = shape.read(*csv);
    if (!training) return nir_report(training.error());
    Result<EvaluationReport> r;
    if (test) {
      auto t = shape.read(*test);
      if (!t) return nir_report(t.error());
      r = evaluate_split(*training, *t, opt, open_set);
    } else {
      r = evaluate_cv(*training, static_cast<int>(*cv), opt, open_set);
    }
    if (!r) return nir_report(r.error());
    rep = std::move(*r);
  }
  if (json)
    std::cout << to_json(rep).dump(1) << "\n";
  else
    print(rep);
  return kExitOk;
}

}  // namespace roboclean::cli
