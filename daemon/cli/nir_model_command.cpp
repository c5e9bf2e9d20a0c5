// The model side of `roboclean nir`: training and running the allergen classifier.
// roboclean nir train --csv FILE -o MODEL [options]
// roboclean nir classify --model MODEL --csv FILE [--json] [--input absorbance|reflectance]
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <string_view>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/nir_options.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/spectra_csv.hpp"

namespace roboclean::cli {
namespace {

using namespace roboclean::nir;

constexpr const char* kUsage =
    "usage: roboclean nir train --csv FILE -o MODEL [--input absorbance|reflectance]\n"
    "           [--validation FILE] [--range LO HI] [--grid LO HI STEP]\n"
    "           [--window N] [--polyorder N] [--deriv N] [--no-savgol] [--no-snv] [--trim N]\n"
    "           [--components K] [--max-components K] [--folds F] [--alpha A]\n"
    "       roboclean nir classify --model MODEL --csv FILE [--json]\n"
    "           [--input absorbance|reflectance]";

int report(const Error& e) {
  return nir_report(e);
}

int train(Args& args) {
  auto csv = args.value("--csv");
  auto out = args.value("-o");
  if (!out) out = args.value("--output");
  auto validation_path = args.value("--validation");
  TrainOptions opt;
  auto shape = NirTableShape::parse(args);
  nir_training_options(args, opt);
  if (!csv) args.error("missing --csv FILE");
  if (!out) args.error("missing -o MODEL");
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);

  auto table = shape.read(*csv);
  if (!table) return report(table.error());
  std::optional<SpectraTable> validation;
  if (validation_path) {
    auto v = shape.read(*validation_path);
    if (!v) return report(v.error());
    validation = std::move(*v);
  }
  TrainReport rep;
  auto model = AllergenModel::train(*table, opt, validation ? &*validation : nullptr, &rep);
  if (!model) return report(model.error());
  if (auto ok = model->save(*out); !ok) return report(ok.error());
  const auto& g = model->wavelengths();
  std::cout << fmt::format("{}: {} spectra, {} classes, {} points {}-{} nm\n", *csv, table->rows(),
                           model->classes().size(), g.size(), g.front(), g.back());
  std::cout << fmt::format(
      "chosen by {}-fold cross-validation on the training set ({} "
      "candidates): {}\n",
      opt.folds, rep.scores.size(), describe(rep.chosen.candidate));
  std::cout << fmt::format("PCA-LDA: {} components, {}-fold cross-validated accuracy {:.1f}%\n",
                           rep.components, opt.folds, 100 * rep.chosen_cv_accuracy);
  std::cout << fmt::format("training set: {:.1f}% of held-out spectra accepted and right",
                           100 * rep.chosen.known_accepted);
  if (rep.chosen.open_set_refused >= 0) {
    std::cout << fmt::format(", {:.1f}% of left-out-class spectra refused",
                             100 * rep.chosen.open_set_refused);
  }
  std::cout << "\n";
  std::cout << fmt::format("unknown-material limits (alpha {}, scales from {}):\n", rep.alpha,
                           rep.limits_from);
  for (const auto& c : model->classes()) {
    std::cout << fmt::format("  {:<16} {:>4} spectra  d0 {:.3f}  q0 {:.4g}  Nq {}  limit {:.2f}\n",
                             c.label, c.training_rows, c.distance_scale, c.q_scale, c.q_dof,
                             c.limit);
  }
  std::cout << "wrote " << *out << "\n";
  return kExitOk;
}

int classify(Args& args) {
  bool json = args.flag("--json");
  auto model_path = args.value("--model");
  auto csv = args.value("--csv");
  InputKind kind = nir_input_option(args);
  if (!model_path) args.error("missing --model MODEL");
  if (!csv) args.error("missing --csv FILE");
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);
  auto model = AllergenModel::load(*model_path);
  if (!model) return report(model.error());
  auto table = read_spectra_csv(*csv);
  if (!table) return report(table.error());

  nlohmann::json rows = nlohmann::json::array();
  int labelled = 0, correct = 0, unknown = 0;
  if (!json) {
    std::cout << fmt::format("{:>5} {:<16} {:<16} {:>7} {:>9}  {}\n", "line", "label", "predicted",
                             "score", "distance", "status");
  }
  for (Eigen::Index i = 0; i < table->rows(); ++i) {
    const int line = table->lines[static_cast<size_t>(i)];
    const std::string& truth = table->labels[static_cast<size_t>(i)];
    auto c = model->classify(table->spectrum(i), kind);
    if (!c) {
      std::cerr << fmt::format("{}:{}: {}\n", *csv, line, c.error().message);
      return kExitFailure;
    }
    bool ok = !c->unknown && c->label == truth;
    if (!truth.empty()) ++labelled, correct += ok;
    unknown += c->unknown;
    if (json) {
      rows.push_back({{"line", line},
                      {"label", truth.empty() ? nlohmann::json(nullptr) : nlohmann::json(truth)},
                      {"predicted", c->label},
                      {"score", c->score},
                      {"distance", c->distance},
                      {"q_residual", c->q_residual},
                      {"unknown", c->unknown}});
    } else {
      std::string status = c->unknown ? "unknown material" : "";
      if (!truth.empty() && !ok && !c->unknown) status = "wrong";
      std::cout << fmt::format("{:>5} {:<16} {:<16} {:>7.4f} {:>9.3f}  {}\n", line, truth, c->label,
                               c->score, c->distance, status);
    }
  }
  double accuracy = labelled > 0 ? static_cast<double>(correct) / labelled : 0;
  if (json) {
    nlohmann::json doc = {{"model", *model_path}, {"csv", *csv},        {"rows", rows},
                          {"labelled", labelled}, {"correct", correct}, {"unknown", unknown}};
    doc["accuracy"] = labelled > 0 ? nlohmann::json(accuracy) : nlohmann::json(nullptr);
    std::cout << doc.dump(1) << "\n";
  } else if (labelled > 0) {
    std::cout << fmt::format("accuracy: {}/{} = {:.1f}% ({} flagged unknown)\n", correct, labelled,
                             100 * accuracy, unknown);
  } else {
    std::cout << fmt::format("{} spectra, {} flagged unknown\n", table->rows(), unknown);
  }
  return kExitOk;
}

}  // namespace

int nir_train(Args& args) {
  return train(args);
}
int nir_classify(Args& args) {
  return classify(args);
}

}  // namespace roboclean::cli
