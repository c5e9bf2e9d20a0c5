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

}  // namespace

Result<AllergenModel> AllergenModel::train(const SpectraTable& training,
                                           const TrainOptions& options,
                                           const SpectraTable* validation, TrainReport* report) {
  if (!training.all_labelled()) {
    for (size_t i = 0; i < training.labels.size(); ++i) {
      if (training.labels[i].empty()) {
        return fail(Errc::Invalid,
                    fmt::format("training row at line {} has no label", training.lines[i]));
      }
    }
  }
  AllergenModel m;
  m.grid_ = training.wavelengths_nm;
  PreprocessParams pp = options.preprocess;
  if (pp.use_savgol && options.delta_from_grid) {
    auto step = uniform_step(m.grid_);
    if (!step) {
      return fail(Errc::Invalid,
                  step.error().message + " (Savitzky-Golay needs a uniform grid: resample first)");
    }
    pp.savgol.delta = *step;
  }
  auto pre = Preprocessor::make(pp, static_cast<Eigen::Index>(m.grid_.size()));
  if (!pre) return std::unexpected(pre.error());
  m.pre_ = std::move(*pre);
  auto x = prepare_rows(training, m.grid_, options.input, *m.pre_, "training");
  if (!x) return std::unexpected(x.error());

  // Classes in sorted order, so the model file does not depend on row order.
  std::map<std::string, int> index;
  for (const auto& l : training.labels)
    index.emplace(l, 0);
  for (auto& [label, i] : index) {
    i = static_cast<int>(m.classes_.size());
    m.classes_.push_back(ClassInfo{label, 0, 0, 0});
  }
  const int classes = static_cast<int>(m.classes_.size());
  if (classes < 2) return fail(Errc::Invalid, "training needs at least 2 classes");
  std::vector<int> y;
  std::vector<std::vector<Eigen::Index>> members(static_cast<size_t>(classes));
  for (Eigen::Index i = 0; i < x->rows(); ++i) {
    int c = index[training.labels[i]];
    y.push_back(c);
    members[static_cast<size_t>(c)].push_back(i);
    ++m.classes_[static_cast<size_t>(c)].training_rows;
  }
  for (const auto& c : m.classes_) {
    if (c.training_rows < 2) {
      return fail(Errc::Invalid, fmt::format("class '{}' has {} training spectrum; need at "
                                             "least 2",
                                             c.label, c.training_rows));
    }
  }
  const int folds = options.folds;
  if (folds < 2) return fail(Errc::Invalid, "--folds must be at least 2");

  // Folds: contiguous blocks within each class, so that replicate scans of one sample (stored
  // next to each other) mostly stay in one fold instead of leaking into the training part.
  std::vector<int> fold(static_cast<size_t>(x->rows()));
  for (const auto& rows : members) {
    for (size_t j = 0; j < rows.size(); ++j) {
      fold[static_cast<size_t>(rows[j])] = static_cast<int>(j * folds / rows.size());
    }
  }
  const Eigen::Index n = x->rows();
  int max_k = std::min<int>(
      options.max_components,
      static_cast<int>(std::min<Eigen::Index>(n - n / folds - classes - 1, x->cols() - 1)));
  if (options.components > 0) max_k = std::min(max_k, options.components);
  if (max_k < 1) return fail(Errc::Invalid, "too few training spectra for cross-validation");
  // Held-out distance to the own class and Q, for each k and row.
  std::vector<std::vector<double>> d2_own(static_cast<size_t>(max_k),
                                          std::vector<double>(static_cast<size_t>(n)));
  auto q_own = d2_own;
  std::vector<int> correct(static_cast<size_t>(max_k), 0);
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::Index> train_rows, test_rows;
    std::vector<int> train_y;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (fold[static_cast<size_t>(i)] == f) {
        test_rows.push_back(i);
      } else {
        train_rows.push_back(i);
        train_y.push_back(y[static_cast<size_t>(i)]);
      }
    }
    if (test_rows.empty()) continue;
    Eigen::MatrixXd xt = select_rows(*x, train_rows);
    PcaBasis basis = fit_pca(xt, max_k);
    for (int k = 1; k <= std::min<int>(max_k, static_cast<int>(basis.loadings.cols())); ++k) {
      auto lda = fit_lda(basis, xt, train_y, classes, k);
      if (!lda) return std::unexpected(lda.error());
      for (Eigen::Index i : test_rows) {
        auto e = lda->evaluate(x->row(i).transpose());
        int truth = y[static_cast<size_t>(i)];
        correct[static_cast<size_t>(k - 1)] += e.best == truth;
        d2_own[static_cast<size_t>(k - 1)][static_cast<size_t>(i)] = e.d2(truth);
        q_own[static_cast<size_t>(k - 1)][static_cast<size_t>(i)] = e.q;
      }
    }
  }
  TrainReport rep;
  for (int k = 1; k <= max_k; ++k) {
    rep.cv_accuracy.push_back(static_cast<double>(correct[static_cast<size_t>(k - 1)]) /
                              static_cast<double>(n));
  }
  // The fewest components reaching the best held-out accuracy (more would fit noise), but no
  // fewer than the classes - 1 directions LDA can use: with fewer, the class differences left
  // out of the subspace would all land in Q.
  int k = options.components > 0 ? max_k : std::min(classes - 1, max_k);
  if (options.components <= 0) {
    for (int j = k; j <= max_k; ++j) {
      if (rep.cv_accuracy[static_cast<size_t>(j - 1)] > rep.cv_accuracy[static_cast<size_t>(k - 1)])
        k = j;
    }
  }
  rep.components = k;
  rep.chosen_cv_accuracy = rep.cv_accuracy[static_cast<size_t>(k - 1)];

  auto core = fit_lda(fit_pca(*x, k), *x, y, classes, k);
  if (!core) return std::unexpected(core.error());
  m.core_ = std::move(*core);

  std::vector<std::vector<double>> d_by_class(static_cast<size_t>(classes)),
      q_by_class = d_by_class;
  if (validation != nullptr) {
    auto xv = prepare_rows(*validation, m.grid_, options.input, *m.pre_, "validation");
    if (!xv) return std::unexpected(xv.error());
    for (Eigen::Index i = 0; i < xv->rows(); ++i) {
      auto it = index.find(validation->labels[static_cast<size_t>(i)]);
      if (it == index.end()) {
        return fail(Errc::Invalid, fmt::format("validation:{}: label '{}' is not a training class",
                                               validation->lines[static_cast<size_t>(i)],
                                               validation->labels[static_cast<size_t>(i)]));
      }
      auto e = m.core_.evaluate(xv->row(i).transpose());
      d_by_class[static_cast<size_t>(it->second)].push_back(std::sqrt(e.d2(it->second)));
      q_by_class[static_cast<size_t>(it->second)].push_back(e.q);
    }
    rep.limits_from = "validation spectra";
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      auto c = static_cast<size_t>(y[static_cast<size_t>(i)]);
      d_by_class[c].push_back(
          std::sqrt(d2_own[static_cast<size_t>(k - 1)][static_cast<size_t>(i)]));
      q_by_class[c].push_back(q_own[static_cast<size_t>(k - 1)][static_cast<size_t>(i)]);
    }
    rep.limits_from = fmt::format("{}-fold cross-validation", folds);
  }
  for (size_t c = 0; c < m.classes_.size(); ++c) {
    if (d_by_class[c].empty()) {
      return fail(Errc::Invalid,
                  fmt::format("no validation spectra for class '{}'", m.classes_[c].label));
    }
    m.classes_[c].distance_limit = quantile(d_by_class[c], options.reject_quantile);
    m.classes_[c].q_limit = quantile(q_by_class[c], options.reject_quantile);
  }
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
