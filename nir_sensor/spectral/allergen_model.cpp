#include "nir_sensor/spectral/allergen_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "nir_sensor/spectral/model_selection.hpp"

namespace roboclean::nir {

namespace {

// Every row of @p table, on @p grid, as preprocessed vectors.
Result<Eigen::MatrixXd> prepare_rows(const SpectraTable& table, const std::vector<double>& grid,
                                     InputKind kind, const Preprocessor& pre,
                                     const std::string& what) {
  Eigen::MatrixXd out(table.rows(), pre.output_size());
  for (Eigen::Index i = 0; i < table.rows(); ++i) {
    Spectrum s = table.spectrum(i);
    if (kind == InputKind::Reflectance) s = absorbance_from_reflectance(s);
    if (s.wavelengths_nm != grid) {
      auto r = resample(s, grid);
      if (!r)
        return fail(r.error().code,
                    fmt::format("{}:{}: {}", what, table.lines[i], r.error().message));
      s = std::move(*r);
    }
    auto x = pre.apply(
        Eigen::Map<const Eigen::VectorXd>(s.values.data(), static_cast<Eigen::Index>(s.size())));
    if (!x)
      return fail(x.error().code,
                  fmt::format("{}:{}: {}", what, table.lines[i], x.error().message));
    out.row(i) = x->transpose();
  }
  return out;
}

Result<void> require_labels(const SpectraTable& training) {
  if (training.all_labelled()) return {};
  for (size_t i = 0; i < training.labels.size(); ++i) {
    if (training.labels[i].empty()) {
      return fail(Errc::Invalid,
                  fmt::format("training row at line {} has no label", training.lines[i]));
    }
  }
  return {};
}

// The preprocessing options, with the Savitzky-Golay step set from @p grid when asked.
Result<PreprocessParams> preprocess_for_grid(PreprocessParams pp, bool delta_from_grid,
                                             const std::vector<double>& grid) {
  if (pp.use_savgol && delta_from_grid) {
    auto step = uniform_step(grid);
    if (!step) {
      return fail(Errc::Invalid,
                  step.error().message + " (Savitzky-Golay needs a uniform grid: resample first)");
    }
    pp.savgol.delta = *step;
  }
  return pp;
}

// Per-class d^2 and Q of the validation spectra under the fitted model.
Result<std::vector<selection::ClassScale>> validation_scales(const SpectraTable& validation,
                                                             const Eigen::MatrixXd& xv,
                                                             const selection::ClassIndex& ci,
                                                             const PcaLda& core) {
  std::vector<std::vector<double>> d2(static_cast<size_t>(ci.count())), q = d2;
  for (Eigen::Index i = 0; i < xv.rows(); ++i) {
    auto it = ci.of_label.find(validation.labels[static_cast<size_t>(i)]);
    if (it == ci.of_label.end()) {
      return fail(Errc::Invalid, fmt::format("validation:{}: label '{}' is not a training class",
                                             validation.lines[static_cast<size_t>(i)],
                                             validation.labels[static_cast<size_t>(i)]));
    }
    auto e = core.evaluate(xv.row(i).transpose());
    d2[static_cast<size_t>(it->second)].push_back(e.d2(it->second));
    q[static_cast<size_t>(it->second)].push_back(e.q);
  }
  std::vector<selection::ClassScale> out;
  for (size_t c = 0; c < d2.size(); ++c) {
    if (d2[c].size() < 2) {
      return fail(Errc::Invalid,
                  fmt::format("fewer than 2 validation spectra for class '{}'", ci.labels[c]));
    }
    out.push_back(selection::fit_scale(d2[c], q[c]));
  }
  return out;
}

}  // namespace

std::string describe(const Candidate& c) {
  const PreprocessParams& p = c.preprocess;
  std::string out = p.use_savgol ? fmt::format("SG(window {}, polyorder {}, deriv {})",
                                               p.savgol.window, p.savgol.polyorder, p.savgol.deriv)
                                 : "no SG";
  out += p.use_snv ? " + SNV" : ", no SNV";
  out += fmt::format(", trim {}, {} components, alpha {}", p.trim, c.components, c.alpha);
  return out;
}

std::vector<PreprocessParams> default_preprocessing_grid() {
  std::vector<PreprocessParams> out;
  for (int window : {5, 7, 11}) {
    for (int deriv : {1, 2}) {
      out.push_back(PreprocessParams{true, SavgolParams{window, 2, deriv, 1.0}, true, window / 2});
    }
  }
  out.push_back(PreprocessParams{false, SavgolParams{}, true, 0});
  return out;
}

Result<AllergenModel> AllergenModel::train(const SpectraTable& training,
                                           const TrainOptions& options,
                                           const SpectraTable* validation, TrainReport* report) {
  if (auto ok = require_labels(training); !ok) return std::unexpected(ok.error());
  AllergenModel m;
  m.grid_ = training.wavelengths_nm;
  auto ci = selection::index_classes(training.labels);
  if (!ci) return std::unexpected(ci.error());

  std::vector<PreprocessParams> candidates =
      options.preprocessing.empty() ? default_preprocessing_grid() : options.preprocessing;
  std::vector<Preprocessor> pres;
  std::vector<Eigen::MatrixXd> rows;
  for (const PreprocessParams& c : candidates) {
    auto pp = preprocess_for_grid(c, options.delta_from_grid, m.grid_);
    if (!pp) return std::unexpected(pp.error());
    auto pre = Preprocessor::make(*pp, static_cast<Eigen::Index>(m.grid_.size()));
    if (!pre) return std::unexpected(pre.error());
    auto x = prepare_rows(training, m.grid_, options.input, *pre, "training");
    if (!x) return std::unexpected(x.error());
    pres.push_back(std::move(*pre));
    rows.push_back(std::move(*x));
  }
  auto found = selection::search(rows, candidates, *ci, options);
  if (!found) return std::unexpected(found.error());
  const Eigen::MatrixXd& x = rows[found->preprocessing];
  const int k = found->best.candidate.components;
  const double alpha = found->best.candidate.alpha;
  m.pre_ = pres[found->preprocessing];

  auto core = fit_lda(fit_pca(x, k), x, ci->y, ci->count(), k);
  if (!core) return std::unexpected(core.error());
  m.core_ = std::move(*core);

  TrainReport rep;
  rep.components = k;
  rep.cv_accuracy = found->cv_accuracy;
  rep.chosen_cv_accuracy = found->best.nearest_correct;
  rep.folds = options.folds;
  rep.alpha = alpha;
  rep.chosen = found->best;
  rep.chosen.candidate.preprocess = m.pre_->params();
  rep.scores = std::move(found->scores);

  std::vector<selection::ClassScale> scales;
  if (validation != nullptr) {
    auto xv = prepare_rows(*validation, m.grid_, options.input, *m.pre_, "validation");
    if (!xv) return std::unexpected(xv.error());
    auto v = validation_scales(*validation, *xv, *ci, m.core_);
    if (!v) return std::unexpected(v.error());
    scales = std::move(*v);
    rep.limits_from = "validation spectra";
  } else {
    auto h = selection::held_out_rows(x, *ci, options.folds, k);
    if (!h) return std::unexpected(h.error());
    for (const auto& members : ci->members) {
      std::vector<double> d2, q;
      for (Eigen::Index i : members)
        d2.push_back(h->d2[static_cast<size_t>(i)]), q.push_back(h->q[static_cast<size_t>(i)]);
      scales.push_back(selection::fit_scale(d2, q));
    }
    rep.limits_from = fmt::format("{}-fold cross-validation", options.folds);
  }
  for (int c = 0; c < ci->count(); ++c) {
    const auto& s = scales[static_cast<size_t>(c)];
    ClassInfo info;
    info.label = ci->labels[static_cast<size_t>(c)];
    info.training_rows = static_cast<int>(ci->members[static_cast<size_t>(c)].size());
    info.distance_scale = s.d0;
    info.q_scale = s.q0;
    info.q_dof = s.nq;
    info.limit = selection::limit(k, s, alpha);
    m.classes_.push_back(std::move(info));
  }
  m.rejection_ = Rejection::Combined;
  m.report_ = rep;
  m.report_.scores.clear();
  if (report != nullptr) *report = std::move(rep);
  return m;
}

Result<Classification> AllergenModel::classify(const Spectrum& s, InputKind kind) const {
  if (auto ok = validate(s); !ok) return std::unexpected(ok.error());
  Spectrum a = kind == InputKind::Reflectance ? absorbance_from_reflectance(s) : s;
  if (a.wavelengths_nm != grid_) {
    auto r = resample(a, grid_);
    if (!r) return std::unexpected(r.error());
    a = std::move(*r);
  }
  return classify_on_grid(
      Eigen::Map<const Eigen::VectorXd>(a.values.data(), static_cast<Eigen::Index>(a.size())));
}

Result<Classification> AllergenModel::classify_on_grid(const Eigen::VectorXd& absorbance) const {
  auto x = pre_->apply(absorbance);
  if (!x) return std::unexpected(x.error());
  auto e = core_.evaluate(*x);
  const ClassInfo& c = classes_[static_cast<size_t>(e.best)];
  Classification out;
  out.label = c.label;
  out.score = e.posterior;
  out.distance = std::sqrt(e.d2(e.best));
  out.q_residual = e.q;
  if (rejection_ == Rejection::Quantile) {
    // Version 1: both ratios must stay within 1.
    out.statistic = std::max(out.distance / c.distance_limit, out.q_residual / c.q_limit);
    out.limit = 1;
  } else {
    out.statistic = selection::statistic(core_.components(), e.d2(e.best), e.q,
                                         {c.distance_scale, c.q_scale, c.q_dof});
    out.limit = c.limit;
  }
  out.unknown = !(out.statistic <= out.limit);
  return out;
}

}  // namespace roboclean::nir
