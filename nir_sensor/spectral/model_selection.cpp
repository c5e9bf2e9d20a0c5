#include "nir_sensor/spectral/model_selection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "nir_sensor/spectral/chi_square.hpp"
#include "nir_sensor/spectral/pca_lda.hpp"

namespace roboclean::nir::selection {

namespace {

Eigen::MatrixXd pick_rows(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (size_t i = 0; i < rows.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
  return out;
}

// Held-out results for k = 1..max_k (index k - 1) and every row.
struct HeldOut {
  std::vector<std::vector<double>> d2;   ///< squared distance to the row's own class
  std::vector<std::vector<double>> q;    ///< Q residual
  std::vector<std::vector<char>> right;  ///< nearest class is the row's own
};

Result<HeldOut> cross_validate(const Eigen::MatrixXd& x, const ClassIndex& ci,
                               const std::vector<int>& fold, int folds, int max_k) {
  const auto n = static_cast<size_t>(x.rows());
  const auto kk = static_cast<size_t>(max_k);
  HeldOut h{std::vector(kk, std::vector<double>(n)), std::vector(kk, std::vector<double>(n)),
            std::vector(kk, std::vector<char>(n))};
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::Index> train_rows, test_rows;
    std::vector<int> train_y;
    for (size_t i = 0; i < n; ++i) {
      if (fold[i] == f) {
        test_rows.push_back(static_cast<Eigen::Index>(i));
      } else {
        train_rows.push_back(static_cast<Eigen::Index>(i));
        train_y.push_back(ci.y[i]);
      }
    }
    if (test_rows.empty()) continue;
    Eigen::MatrixXd xt = pick_rows(x, train_rows);
    PcaBasis basis = fit_pca(xt, max_k);
    if (basis.loadings.cols() < max_k) {
      return fail(Errc::Invalid, fmt::format("the training spectra span only {} dimensions; "
                                             "cannot try {} components",
                                             basis.loadings.cols(), max_k));
    }
    const Eigen::MatrixXd scores = pca_scores(basis, xt);
    for (int k = 1; k <= max_k; ++k) {
      auto lda = fit_lda(basis, xt, train_y, ci.count(), k, &scores);
      if (!lda) return std::unexpected(lda.error());
      const auto kj = static_cast<size_t>(k - 1);
      for (Eigen::Index i : test_rows) {
        auto e = lda->evaluate(x.row(i).transpose());
        const auto r = static_cast<size_t>(i);
        h.d2[kj][r] = e.d2(ci.y[r]);
        h.q[kj][r] = e.q;
        h.right[kj][r] = e.best == ci.y[r];
      }
    }
  }
  return h;
}

// Per-class scales from the held-out values of the rows where @p use is set.
std::vector<ClassScale> class_scales(const ClassIndex& ci, const std::vector<double>& d2,
                                     const std::vector<double>& q, const std::vector<char>& use) {
  std::vector<ClassScale> out;
  for (const auto& members : ci.members) {
    std::vector<double> d, r;
    for (Eigen::Index i : members) {
      if (use[static_cast<size_t>(i)]) {
        d.push_back(d2[static_cast<size_t>(i)]);
        r.push_back(q[static_cast<size_t>(i)]);
      }
    }
    if (d.size() < 2) {  // a fold held most of a tiny class: use all of it
      d.clear(), r.clear();
      for (Eigen::Index i : members)
        d.push_back(d2[static_cast<size_t>(i)]), r.push_back(q[static_cast<size_t>(i)]);
    }
    out.push_back(fit_scale(d, r));
  }
  return out;
}

// Caches chi-square quantiles: the search asks for the same few thousand times over.
class Limits {
 public:
  double operator()(int k, const ClassScale& s, double alpha) {
    auto key = std::make_pair(k + s.nq, alpha);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    return cache_[key] = limit(k, s, alpha);
  }

 private:
  std::map<std::pair<double, double>, double> cache_;
};

// The classes without class @p out, renumbered, and the rows they keep.
struct Subset {
  ClassIndex ci;
  std::vector<Eigen::Index> rows;
};

Subset without_class(const ClassIndex& ci, int out) {
  Subset s;
  for (int c = 0; c < ci.count(); ++c) {
    if (c == out) continue;
    int nc = s.ci.count();
    s.ci.of_label[ci.labels[static_cast<size_t>(c)]] = nc;
    s.ci.labels.push_back(ci.labels[static_cast<size_t>(c)]);
    s.ci.members.emplace_back();
  }
  for (size_t i = 0; i < ci.y.size(); ++i) {
    if (ci.y[i] == out) continue;
    int c = s.ci.of_label[ci.labels[static_cast<size_t>(ci.y[i])]];
    s.ci.members[static_cast<size_t>(c)].push_back(static_cast<Eigen::Index>(s.rows.size()));
    s.ci.y.push_back(c);
    s.rows.push_back(static_cast<Eigen::Index>(i));
  }
  return s;
}

// The most components every fit of the procedure can take: each fold's training part needs
// more rows than classes + components, and no more components than columns - 1.
int feasible_components(const ClassIndex& ci, Eigen::Index cols, int folds, bool open_set) {
  auto room = [&](Eigen::Index n, int classes) {
    return static_cast<int>(
        std::min<Eigen::Index>(n - (n + folds - 1) / folds - classes - 1, cols - 1));
  };
  int k = room(static_cast<Eigen::Index>(ci.y.size()), ci.count());
  if (open_set) {
    for (const auto& m : ci.members) {
      k = std::min(k, room(static_cast<Eigen::Index>(ci.y.size() - m.size()), ci.count() - 1));
    }
  }
  return k;
}

// Refusals of the left-out classes, by [k - k_min][alpha], summed over classes.
struct Refusals {
  std::vector<std::vector<int>> total;
};

Result<Refusals> open_set_refusals(const Eigen::MatrixXd& x, const ClassIndex& ci,
                                   const TrainOptions& options, int k_min, int k_max,
                                   Limits& limits) {
  const auto ks = static_cast<size_t>(k_max - k_min + 1);
  Refusals result{std::vector(ks, std::vector<int>(options.alphas.size(), 0))};
  for (int out = 0; out < ci.count(); ++out) {
    std::vector refused(ks, std::vector<int>(options.alphas.size(), 0));
    Subset s = without_class(ci, out);
    Eigen::MatrixXd xs = pick_rows(x, s.rows);
    auto h = cross_validate(xs, s.ci, assign_folds(s.ci, options.folds), options.folds, k_max);
    if (!h) return std::unexpected(h.error());
    PcaBasis basis = fit_pca(xs, k_max);
    const Eigen::MatrixXd scores = pca_scores(basis, xs);
    const std::vector<char> all(s.rows.size(), 1);
    for (int k = k_min; k <= k_max; ++k) {
      auto lda = fit_lda(basis, xs, s.ci.y, s.ci.count(), k, &scores);
      if (!lda) return std::unexpected(lda.error());
      const auto kj = static_cast<size_t>(k - 1);
      auto scales = class_scales(s.ci, h->d2[kj], h->q[kj], all);
      for (Eigen::Index i : ci.members[static_cast<size_t>(out)]) {
        auto e = lda->evaluate(x.row(i).transpose());
        const ClassScale& sc = scales[static_cast<size_t>(e.best)];
        double st = statistic(k, e.d2(e.best), e.q, sc);
        for (size_t a = 0; a < options.alphas.size(); ++a) {
          refused[static_cast<size_t>(k - k_min)][a] += st > limits(k, sc, options.alphas[a]);
        }
      }
    }
    for (size_t kj = 0; kj < ks; ++kj) {
      for (size_t a = 0; a < options.alphas.size(); ++a)
        result.total[kj][a] += refused[kj][a];
    }
  }
  return result;
}

}  // namespace

Result<ClassIndex> index_classes(const std::vector<std::string>& labels) {
  ClassIndex ci;
  for (const auto& l : labels)
    ci.of_label.emplace(l, 0);
  for (auto& [label, i] : ci.of_label) {
    i = ci.count();
    ci.labels.push_back(label);
  }
  if (ci.count() < 2) return fail(Errc::Invalid, "training needs at least 2 classes");
  ci.members.resize(static_cast<size_t>(ci.count()));
  for (size_t i = 0; i < labels.size(); ++i) {
    int c = ci.of_label[labels[i]];
    ci.y.push_back(c);
    ci.members[static_cast<size_t>(c)].push_back(static_cast<Eigen::Index>(i));
  }
  for (int c = 0; c < ci.count(); ++c) {
    size_t n = ci.members[static_cast<size_t>(c)].size();
    if (n < 2) {
      return fail(Errc::Invalid, fmt::format("class '{}' has {} training spectrum; need at least 2",
                                             ci.labels[static_cast<size_t>(c)], n));
    }
  }
  return ci;
}

std::vector<int> assign_folds(const ClassIndex& ci, int folds) {
  std::vector<int> fold(ci.y.size());
  for (const auto& members : ci.members) {
    for (size_t j = 0; j < members.size(); ++j) {
      fold[static_cast<size_t>(members[j])] = static_cast<int>(j * folds / members.size());
    }
  }
  return fold;
}

ClassScale fit_scale(const std::vector<double>& d2, const std::vector<double>& q) {
  ClassScale s;
  const double n = static_cast<double>(d2.size());
  for (size_t i = 0; i < d2.size(); ++i)
    s.d0 += d2[i] / n, s.q0 += q[i] / n;
  double var = 0;
  for (double v : q)
    var += (v - s.q0) * (v - s.q0) / std::max(1.0, n - 1);
  // Guards for degenerate (noise-free) data: a zero scale would refuse everything.
  s.d0 = std::max(s.d0, 1e-12);
  s.q0 = std::max(s.q0, 1e-300);
  s.nq = var > 0 ? std::clamp(std::round(2 * s.q0 * s.q0 / var), 1.0, 250.0) : 250.0;
  return s;
}

double statistic(int k, double d2, double q, const ClassScale& s) {
  return k * d2 / s.d0 + s.nq * q / s.q0;
}

double limit(int k, const ClassScale& s, double alpha) {
  return chi_square_quantile(1 - alpha, k + s.nq);
}

Result<HeldOutRows> held_out_rows(const Eigen::MatrixXd& x, const ClassIndex& ci, int folds,
                                  int k) {
  auto h = cross_validate(x, ci, assign_folds(ci, folds), folds, k);
  if (!h) return std::unexpected(h.error());
  return HeldOutRows{std::move(h->d2.back()), std::move(h->q.back())};
}

Result<SearchResult> search(const std::vector<Eigen::MatrixXd>& rows,
                            const std::vector<PreprocessParams>& preprocessing,
                            const ClassIndex& ci, const TrainOptions& options) {
  if (options.folds < 2) return fail(Errc::Invalid, "--folds must be at least 2");
  if (options.alphas.empty()) return fail(Errc::Invalid, "no alpha to try");
  const bool open_set = ci.count() >= 3;
  const int k_min = options.components > 0 ? options.components : std::max(1, ci.count() - 1);
  SearchResult out;
  Limits limits;
  bool have = false;
  const auto n = static_cast<double>(ci.y.size());
  for (size_t p = 0; p < rows.size(); ++p) {
    const Eigen::MatrixXd& x = rows[p];
    int k_max = std::min(options.max_components,
                         feasible_components(ci, x.cols(), options.folds, open_set));
    if (options.components > 0) {
      if (options.components > k_max) {
        return fail(Errc::Invalid, fmt::format("{} components: the training set allows at most {}",
                                               options.components, k_max));
      }
      k_max = options.components;
    }
    if (k_max < k_min) return fail(Errc::Invalid, "too few training spectra for cross-validation");
    const std::vector<int> fold = assign_folds(ci, options.folds);
    auto h = cross_validate(x, ci, fold, options.folds, k_max);
    if (!h) return std::unexpected(h.error());
    Refusals refused;
    if (open_set) {
      auto r = open_set_refusals(x, ci, options, k_min, k_max, limits);
      if (!r) return std::unexpected(r.error());
      refused = std::move(*r);
    }
    std::vector<double> cv_accuracy;
    for (int k = 1; k <= k_max; ++k) {
      const auto kj = static_cast<size_t>(k - 1);
      int right = 0;
      for (char c : h->right[kj])
        right += c;
      cv_accuracy.push_back(right / n);
      if (k < k_min) continue;
      std::vector<int> accepted(options.alphas.size(), 0);
      for (int f = 0; f < options.folds; ++f) {
        std::vector<char> others(fold.size());
        for (size_t i = 0; i < fold.size(); ++i)
          others[i] = fold[i] != f;
        auto scales = class_scales(ci, h->d2[kj], h->q[kj], others);
        for (size_t i = 0; i < fold.size(); ++i) {
          if (others[i] || !h->right[kj][i]) continue;
          const ClassScale& sc = scales[static_cast<size_t>(ci.y[i])];
          double st = statistic(k, h->d2[kj][i], h->q[kj][i], sc);
          for (size_t a = 0; a < options.alphas.size(); ++a)
            accepted[a] += st <= limits(k, sc, options.alphas[a]);
        }
      }
      for (size_t a = 0; a < options.alphas.size(); ++a) {
        CandidateScore s;
        s.candidate = Candidate{preprocessing[p], k, options.alphas[a]};
        s.nearest_correct = cv_accuracy.back();
        s.known_accepted = accepted[a] / n;
        s.open_set_refused =
            open_set ? refused.total[static_cast<size_t>(k - k_min)][a] / n : -1;  // each row once
        s.criterion = open_set ? std::min(s.known_accepted, s.open_set_refused) : s.known_accepted;
        if (!have || s.criterion > out.best.criterion + 1e-12) {
          out.best = s;
          out.preprocessing = p;
          out.cv_accuracy.clear();
          have = true;
        }
        out.scores.push_back(s);
      }
    }
    if (out.preprocessing == p && out.cv_accuracy.empty()) out.cv_accuracy = cv_accuracy;
  }
  // Of the winner's alphas that tie with it, the middle one: the limit furthest from both
  // edges of the plateau where the training set cannot tell them apart.
  std::vector<const CandidateScore*> tied;
  for (const CandidateScore& s : out.scores) {
    if (s.candidate.components == out.best.candidate.components &&
        s.candidate.preprocess == out.best.candidate.preprocess &&
        s.criterion >= out.best.criterion - 1e-12) {
      tied.push_back(&s);
    }
  }
  if (!tied.empty()) out.best = *tied[(tied.size() - 1) / 2];
  return out;
}

}  // namespace roboclean::nir::selection
