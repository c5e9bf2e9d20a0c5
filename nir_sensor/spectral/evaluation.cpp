#include "nir_sensor/spectral/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "nir_sensor/spectral/model_selection.hpp"

namespace roboclean::nir {

namespace {

size_t index_of(std::vector<std::string>& v, const std::string& s) {
  auto it = std::find(v.begin(), v.end(), s);
  if (it != v.end()) return static_cast<size_t>(it - v.begin());
  v.push_back(s);
  return v.size() - 1;
}

Result<void> require_all_labelled(const SpectraTable& t, const char* what) {
  for (size_t i = 0; i < t.labels.size(); ++i) {
    if (t.labels[i].empty()) {
      return fail(Errc::Invalid, fmt::format("{} row at line {} has no label", what, t.lines[i]));
    }
  }
  return {};
}

std::vector<Eigen::Index> rows_where(const SpectraTable& t, const std::string& label, bool is) {
  std::vector<Eigen::Index> out;
  for (size_t i = 0; i < t.labels.size(); ++i) {
    if ((t.labels[i] == label) == is) out.push_back(static_cast<Eigen::Index>(i));
  }
  return out;
}

}  // namespace

Confusion::Confusion(std::vector<std::string> model_classes)
    : classes(std::move(model_classes)), truths(classes) {
  counts.assign(truths.size(), std::vector<int>(classes.size() + 1, 0));
}

void Confusion::add(const std::string& truth, const Classification& c) {
  const bool is_class = std::find(classes.begin(), classes.end(), truth) != classes.end();
  size_t row = index_of(truths, truth);
  if (row >= counts.size()) counts.emplace_back(classes.size() + 1, 0);
  size_t col = c.unknown ? classes.size()
                         : static_cast<size_t>(std::find(classes.begin(), classes.end(), c.label) -
                                               classes.begin());
  ++counts[row][col];
  if (is_class) {
    ++known;
    if (c.unknown)
      ++refused;
    else if (c.label == truth)
      ++accepted_correct;
    else
      ++wrongly_named;
  } else {
    ++foreign;
    foreign_refused += c.unknown;
  }
}

bool Confusion::merge(const Confusion& other) {
  if (other.classes != classes) return false;
  for (size_t r = 0; r < other.truths.size(); ++r) {
    size_t row = index_of(truths, other.truths[r]);
    if (row >= counts.size()) counts.emplace_back(classes.size() + 1, 0);
    for (size_t c = 0; c < counts[row].size(); ++c)
      counts[row][c] += other.counts[r][c];
  }
  known += other.known, accepted_correct += other.accepted_correct;
  wrongly_named += other.wrongly_named, refused += other.refused;
  foreign += other.foreign, foreign_refused += other.foreign_refused;
  return true;
}

SpectraTable select_rows(const SpectraTable& table, const std::vector<Eigen::Index>& rows) {
  SpectraTable out;
  out.wavelengths_nm = table.wavelengths_nm;
  out.values.resize(static_cast<Eigen::Index>(rows.size()), table.values.cols());
  for (size_t i = 0; i < rows.size(); ++i) {
    out.values.row(static_cast<Eigen::Index>(i)) = table.values.row(rows[i]);
    out.labels.push_back(table.labels[static_cast<size_t>(rows[i])]);
    out.lines.push_back(table.lines[static_cast<size_t>(rows[i])]);
  }
  return out;
}

Result<Confusion> confusion_on(const AllergenModel& model, const SpectraTable& table,
                               InputKind kind) {
  if (auto ok = require_all_labelled(table, "evaluation"); !ok) return std::unexpected(ok.error());
  std::vector<std::string> labels;
  for (const auto& c : model.classes())
    labels.push_back(c.label);
  Confusion out(labels);
  for (Eigen::Index i = 0; i < table.rows(); ++i) {
    auto c = model.classify(table.spectrum(i), kind);
    if (!c) {
      return fail(c.error().code, fmt::format("line {}: {}", table.lines[static_cast<size_t>(i)],
                                              c.error().message));
    }
    out.add(table.labels[static_cast<size_t>(i)], *c);
  }
  return out;
}

Result<OpenSet> leave_one_class_out(const SpectraTable& training, const SpectraTable* test,
                                    const TrainOptions& options) {
  auto ci = selection::index_classes(training.labels);
  if (!ci) return std::unexpected(ci.error());
  if (ci->count() < 3) {
    return fail(Errc::Invalid, "the open-set check needs at least 3 training classes");
  }
  OpenSet out;
  for (const std::string& label : ci->labels) {
    auto rest = select_rows(training, rows_where(training, label, false));
    auto model = AllergenModel::train(rest, options);
    if (!model) {
      return fail(model.error().code,
                  fmt::format("without '{}': {}", label, model.error().message));
    }
    OpenSetClass oc{label, 0, 0, 0, 0, ""};
    std::map<std::string, int> named;
    for (const SpectraTable* t : {&training, test}) {
      if (t == nullptr) continue;
      auto held = select_rows(*t, rows_where(*t, label, true));
      auto conf = confusion_on(*model, held, options.input);
      if (!conf) return std::unexpected(conf.error());
      oc.spectra += conf->foreign;
      oc.refused += conf->foreign_refused;
      if (t == test) oc.test_spectra += conf->foreign, oc.test_refused += conf->foreign_refused;
      for (size_t r = 0; r < conf->truths.size(); ++r) {
        for (size_t c = 0; c < conf->classes.size(); ++c)
          named[conf->classes[c]] += conf->counts[r][c];
      }
    }
    int most = 0;
    for (const auto& [name, n] : named) {
      if (n > most) most = n, oc.most_named = name;
    }
    out.spectra += oc.spectra;
    out.refused += oc.refused;
    out.test_spectra += oc.test_spectra;
    out.test_refused += oc.test_refused;
    out.classes.push_back(std::move(oc));
  }
  return out;
}

TrainOptions fixed_to(const TrainOptions& options, const Candidate& c) {
  TrainOptions out = options;
  out.preprocessing = {c.preprocess};
  out.components = c.components;
  out.alphas = {c.alpha};
  return out;
}

namespace {

// Leave-one-class-out in @p mode, the parameters (for Chosen) from @p whole.
Result<OpenSet> open_set_check(const SpectraTable& training, const SpectraTable* test,
                               const TrainOptions& options, OpenSetMode mode,
                               const AllergenModel& whole) {
  auto os = leave_one_class_out(training, test,
                                mode == OpenSetMode::Chosen
                                    ? fixed_to(options, whole.training_report().chosen.candidate)
                                    : options);
  if (os) {
    os->mode = mode;
    if (mode == OpenSetMode::Chosen)
      os->parameters = describe(whole.training_report().chosen.candidate);
  }
  return os;
}

}  // namespace

Result<EvaluationReport> evaluate_split(const SpectraTable& training, const SpectraTable& test,
                                        const TrainOptions& options,
                                        std::optional<OpenSetMode> open_set) {
  auto model = AllergenModel::train(training, options);
  if (!model) return std::unexpected(model.error());
  auto conf = confusion_on(*model, test, options.input);
  if (!conf) return std::unexpected(conf.error());
  EvaluationReport rep{"test split", std::move(*conf), {}, std::nullopt};
  rep.chosen.push_back(describe(model->training_report().chosen.candidate));
  if (open_set) {
    auto os = open_set_check(training, &test, options, *open_set, *model);
    if (!os) return std::unexpected(os.error());
    rep.open_set = std::move(*os);
  }
  return rep;
}

Result<EvaluationReport> evaluate_cv(const SpectraTable& training, int folds,
                                     const TrainOptions& options,
                                     std::optional<OpenSetMode> open_set) {
  if (folds < 2) return fail(Errc::Invalid, "--cv: needs at least 2 folds");
  if (auto ok = require_all_labelled(training, "training"); !ok) {
    return std::unexpected(ok.error());
  }
  auto ci = selection::index_classes(training.labels);
  if (!ci) return std::unexpected(ci.error());
  const std::vector<int> fold = selection::assign_folds(*ci, folds);
  EvaluationReport rep{
      fmt::format("{}-fold cross-validation", folds), Confusion(ci->labels), {}, std::nullopt};
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::Index> in, out;
    for (size_t i = 0; i < fold.size(); ++i)
      (fold[i] == f ? out : in).push_back(static_cast<Eigen::Index>(i));
    if (out.empty()) continue;
    auto model = AllergenModel::train(select_rows(training, in), options);
    if (!model) {
      return fail(model.error().code, fmt::format("fold {}: {}", f + 1, model.error().message));
    }
    auto conf = confusion_on(*model, select_rows(training, out), options.input);
    if (!conf) return std::unexpected(conf.error());
    if (!rep.confusion.merge(*conf)) {
      return fail(Errc::Invalid, fmt::format("fold {}: trained on other classes", f + 1));
    }
    rep.chosen.push_back(describe(model->training_report().chosen.candidate));
  }
  if (open_set) {
    auto whole = AllergenModel::train(training, options);
    if (!whole) return std::unexpected(whole.error());
    auto os = open_set_check(training, nullptr, options, *open_set, *whole);
    if (!os) return std::unexpected(os.error());
    rep.open_set = std::move(*os);
  }
  return rep;
}

}  // namespace roboclean::nir
