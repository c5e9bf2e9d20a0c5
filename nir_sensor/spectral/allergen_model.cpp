#include "nir_sensor/spectral/allergen_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace roboclean::nir {

namespace {

// numpy.quantile's default (linear) interpolation.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  double h = (static_cast<double>(v.size()) - 1) * q;
  auto lo = static_cast<size_t>(std::floor(h));
  size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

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

Eigen::MatrixXd select_rows(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (size_t i = 0; i < rows.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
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
Result<PreprocessParams> preprocess_for_grid(const TrainOptions& options,
                                             const std::vector<double>& grid) {
  PreprocessParams pp = options.preprocess;
  if (pp.use_savgol && options.delta_from_grid) {
    auto step = uniform_step(grid);
    if (!step) {
      return fail(Errc::Invalid,
                  step.error().message + " (Savitzky-Golay needs a uniform grid: resample first)");
    }
    pp.savgol.delta = *step;
  }
  return pp;
}

// The classes of the training rows, numbered in sorted label order so that the model file does
// not depend on row order.
struct ClassIndex {
  std::map<std::string, int> of_label;
  std::vector<ClassInfo> classes;
  std::vector<int> y;                              ///< class of each row
  std::vector<std::vector<Eigen::Index>> members;  ///< rows of each class

  int count() const { return static_cast<int>(classes.size()); }
};

Result<ClassIndex> index_classes(const std::vector<std::string>& labels, Eigen::Index rows) {
  ClassIndex ci;
  for (const auto& l : labels)
    ci.of_label.emplace(l, 0);
  for (auto& [label, i] : ci.of_label) {
    i = static_cast<int>(ci.classes.size());
    ci.classes.push_back(ClassInfo{label, 0, 0, 0});
  }
  if (ci.count() < 2) return fail(Errc::Invalid, "training needs at least 2 classes");
  ci.members.resize(static_cast<size_t>(ci.count()));
  for (Eigen::Index i = 0; i < rows; ++i) {
    int c = ci.of_label[labels[static_cast<size_t>(i)]];
    ci.y.push_back(c);
    ci.members[static_cast<size_t>(c)].push_back(i);
    ++ci.classes[static_cast<size_t>(c)].training_rows;
  }
  for (const auto& c : ci.classes) {
    if (c.training_rows < 2) {
      return fail(Errc::Invalid, fmt::format("class '{}' has {} training spectrum; need at "
                                             "least 2",
                                             c.label, c.training_rows));
    }
  }
  return ci;
}

// Folds: contiguous blocks within each class, so that replicate scans of one sample (stored
// next to each other) mostly stay in one fold instead of leaking into the training part.
std::vector<int> assign_folds(const ClassIndex& ci, Eigen::Index rows, int folds) {
  std::vector<int> fold(static_cast<size_t>(rows));
  for (const auto& members : ci.members) {
    for (size_t j = 0; j < members.size(); ++j) {
      fold[static_cast<size_t>(members[j])] = static_cast<int>(j * folds / members.size());
    }
  }
  return fold;
}

// The most components cross-validation may try: each fold's training part must keep more rows
// than classes + components, and no more components than columns - 1.
Result<int> max_components(const TrainOptions& options, const Eigen::MatrixXd& x, int classes) {
  const Eigen::Index n = x.rows();
  int max_k = std::min<int>(
      options.max_components,
      static_cast<int>(std::min<Eigen::Index>(n - n / options.folds - classes - 1, x.cols() - 1)));
  if (options.components > 0) max_k = std::min(max_k, options.components);
  if (max_k < 1) return fail(Errc::Invalid, "too few training spectra for cross-validation");
  return max_k;
}

// Held-out results for each component count k (index k - 1) and row.
struct HeldOut {
  std::vector<std::vector<double>> d2_own;  ///< squared distance to the row's own class
  std::vector<std::vector<double>> q_own;   ///< Q residual
  std::vector<int> correct;                 ///< rows classified right
};

Result<HeldOut> cross_validate(const Eigen::MatrixXd& x, const ClassIndex& ci,
                               const std::vector<int>& fold, int folds, int max_k) {
  const Eigen::Index n = x.rows();
  HeldOut h;
  h.d2_own.assign(static_cast<size_t>(max_k), std::vector<double>(static_cast<size_t>(n)));
  h.q_own = h.d2_own;
  h.correct.assign(static_cast<size_t>(max_k), 0);
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::Index> train_rows, test_rows;
    std::vector<int> train_y;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (fold[static_cast<size_t>(i)] == f) {
        test_rows.push_back(i);
      } else {
        train_rows.push_back(i);
        train_y.push_back(ci.y[static_cast<size_t>(i)]);
      }
    }
    if (test_rows.empty()) continue;
    Eigen::MatrixXd xt = select_rows(x, train_rows);
    PcaBasis basis = fit_pca(xt, max_k);
    for (int k = 1; k <= std::min<int>(max_k, static_cast<int>(basis.loadings.cols())); ++k) {
      auto lda = fit_lda(basis, xt, train_y, ci.count(), k);
      if (!lda) return std::unexpected(lda.error());
      for (Eigen::Index i : test_rows) {
        auto e = lda->evaluate(x.row(i).transpose());
        int truth = ci.y[static_cast<size_t>(i)];
        h.correct[static_cast<size_t>(k - 1)] += e.best == truth;
        h.d2_own[static_cast<size_t>(k - 1)][static_cast<size_t>(i)] = e.d2(truth);
        h.q_own[static_cast<size_t>(k - 1)][static_cast<size_t>(i)] = e.q;
      }
    }
  }
  return h;
}

// The fewest components reaching the best held-out accuracy (more would fit noise), but no
// fewer than the classes - 1 directions LDA can use: with fewer, the class differences left
// out of the subspace would all land in Q. A fixed component count wins.
int choose_components(const std::vector<double>& cv_accuracy, const TrainOptions& options,
                      int classes, int max_k) {
  int k = options.components > 0 ? max_k : std::min(classes - 1, max_k);
  if (options.components <= 0) {
    for (int j = k; j <= max_k; ++j) {
      if (cv_accuracy[static_cast<size_t>(j - 1)] > cv_accuracy[static_cast<size_t>(k - 1)]) k = j;
    }
  }
  return k;
}

// Distances and Q residuals by class, from which the rejection limits are taken.
struct LimitSamples {
  std::vector<std::vector<double>> distance;
  std::vector<std::vector<double>> q;

  explicit LimitSamples(int classes)
      : distance(static_cast<size_t>(classes)), q(static_cast<size_t>(classes)) {}
};

LimitSamples held_out_samples(const HeldOut& h, const ClassIndex& ci, int k) {
  LimitSamples out(ci.count());
  for (size_t i = 0; i < ci.y.size(); ++i) {
    auto c = static_cast<size_t>(ci.y[i]);
    out.distance[c].push_back(std::sqrt(h.d2_own[static_cast<size_t>(k - 1)][i]));
    out.q[c].push_back(h.q_own[static_cast<size_t>(k - 1)][i]);
  }
  return out;
}

Result<LimitSamples> validation_samples(const SpectraTable& validation, const Eigen::MatrixXd& xv,
                                        const ClassIndex& ci, const PcaLda& core) {
  LimitSamples out(ci.count());
  for (Eigen::Index i = 0; i < xv.rows(); ++i) {
    auto it = ci.of_label.find(validation.labels[static_cast<size_t>(i)]);
    if (it == ci.of_label.end()) {
      return fail(Errc::Invalid, fmt::format("validation:{}: label '{}' is not a training class",
                                             validation.lines[static_cast<size_t>(i)],
                                             validation.labels[static_cast<size_t>(i)]));
    }
    auto e = core.evaluate(xv.row(i).transpose());
    out.distance[static_cast<size_t>(it->second)].push_back(std::sqrt(e.d2(it->second)));
    out.q[static_cast<size_t>(it->second)].push_back(e.q);
  }
  return out;
}

Result<void> set_limits(std::vector<ClassInfo>& classes, const LimitSamples& samples,
                        double reject_quantile) {
  for (size_t c = 0; c < classes.size(); ++c) {
    if (samples.distance[c].empty()) {
      return fail(Errc::Invalid,
                  fmt::format("no validation spectra for class '{}'", classes[c].label));
    }
    classes[c].distance_limit = quantile(samples.distance[c], reject_quantile);
    classes[c].q_limit = quantile(samples.q[c], reject_quantile);
  }
  return {};
}

}  // namespace

Result<AllergenModel> AllergenModel::train(const SpectraTable& training,
                                           const TrainOptions& options,
                                           const SpectraTable* validation, TrainReport* report) {
  if (auto ok = require_labels(training); !ok) return std::unexpected(ok.error());
  AllergenModel m;
  m.grid_ = training.wavelengths_nm;
  auto pp = preprocess_for_grid(options, m.grid_);
  if (!pp) return std::unexpected(pp.error());
  auto pre = Preprocessor::make(*pp, static_cast<Eigen::Index>(m.grid_.size()));
  if (!pre) return std::unexpected(pre.error());
  m.pre_ = std::move(*pre);
  auto x = prepare_rows(training, m.grid_, options.input, *m.pre_, "training");
  if (!x) return std::unexpected(x.error());

  auto ci = index_classes(training.labels, x->rows());
  if (!ci) return std::unexpected(ci.error());
  if (options.folds < 2) return fail(Errc::Invalid, "--folds must be at least 2");
  auto max_k = max_components(options, *x, ci->count());
  if (!max_k) return std::unexpected(max_k.error());
  auto held_out =
      cross_validate(*x, *ci, assign_folds(*ci, x->rows(), options.folds), options.folds, *max_k);
  if (!held_out) return std::unexpected(held_out.error());

  TrainReport rep;
  for (int correct : held_out->correct) {
    rep.cv_accuracy.push_back(static_cast<double>(correct) / static_cast<double>(x->rows()));
  }
  const int k = choose_components(rep.cv_accuracy, options, ci->count(), *max_k);
  rep.components = k;
  rep.chosen_cv_accuracy = rep.cv_accuracy[static_cast<size_t>(k - 1)];

  auto core = fit_lda(fit_pca(*x, k), *x, ci->y, ci->count(), k);
  if (!core) return std::unexpected(core.error());
  m.core_ = std::move(*core);

  LimitSamples samples(ci->count());
  if (validation != nullptr) {
    auto xv = prepare_rows(*validation, m.grid_, options.input, *m.pre_, "validation");
    if (!xv) return std::unexpected(xv.error());
    auto v = validation_samples(*validation, *xv, *ci, m.core_);
    if (!v) return std::unexpected(v.error());
    samples = std::move(*v);
    rep.limits_from = "validation spectra";
  } else {
    samples = held_out_samples(*held_out, *ci, k);
    rep.limits_from = fmt::format("{}-fold cross-validation", options.folds);
  }
  m.classes_ = std::move(ci->classes);
  if (auto ok = set_limits(m.classes_, samples, options.reject_quantile); !ok)
    return std::unexpected(ok.error());
  m.report_ = rep;
  if (report != nullptr) *report = rep;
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
  out.unknown = out.distance > c.distance_limit || out.q_residual > c.q_limit;
  return out;
}

}  // namespace roboclean::nir
