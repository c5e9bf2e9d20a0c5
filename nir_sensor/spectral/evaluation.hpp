// Measuring the allergen classifier on labelled spectra: `roboclean nir evaluate`.
//
// Three outcomes per spectrum of a known material: accepted and correct, wrongly named (accepted
// as another class: the dangerous one), refused (called unknown). Spectra whose label the model
// has no class for should all be refused. The open-set check leaves each class out of training
// in turn and counts how many of its spectra are refused: by default with the preprocessing,
// components and alpha the procedure chose on the whole training set (the model and its limits
// are refitted without the class), or, stricter, re-running the whole choice without it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/spectra_csv.hpp"

namespace roboclean::nir {

struct Confusion {
  std::vector<std::string> classes;  ///< the model's classes: the predicted columns
  std::vector<std::string> truths;   ///< row labels: the classes, then labels the model lacks
  /// counts[truth][predicted]; the last column (index classes.size()) is "unknown".
  std::vector<std::vector<int>> counts;
  int known = 0;  ///< spectra of a class the model has
  int accepted_correct = 0;
  int wrongly_named = 0;
  int refused = 0;
  int foreign = 0;          ///< spectra of a material the model has no class for
  int foreign_refused = 0;  ///< ... refused, as they should be

  explicit Confusion(std::vector<std::string> model_classes = {});
  /// Counts one classified spectrum with true label @p truth.
  void add(const std::string& truth, const Classification& c);
  /// Adds the counts of a confusion over the same classes; false if the classes differ.
  bool merge(const Confusion& other);
};

enum class OpenSetMode {
  Chosen,  ///< parameters as chosen on the whole training set; model and limits refitted
  Nested,  ///< the whole procedure, model choice included, re-run without the class
};

struct OpenSetClass {
  std::string label;
  int spectra = 0;
  int refused = 0;
  int test_spectra = 0;  ///< of those, from the test table (never seen by the model choice)
  int test_refused = 0;
  std::string most_named;  ///< the class most of its accepted spectra were named as
};

struct OpenSet {
  OpenSetMode mode = OpenSetMode::Chosen;
  std::string parameters;  ///< Chosen: describe() of the parameters used
  std::vector<OpenSetClass> classes;
  int spectra = 0;
  int refused = 0;
  int test_spectra = 0;
  int test_refused = 0;
  double share() const { return spectra > 0 ? static_cast<double>(refused) / spectra : 0; }
};

struct EvaluationReport {
  std::string mode;  ///< "test split" or "5-fold cross-validation"
  Confusion confusion;
  std::vector<std::string> chosen;  ///< describe() of each model trained (one per fold)
  std::optional<OpenSet> open_set;
};

/// Classifies every labelled row of @p table with @p model.
Result<Confusion> confusion_on(const AllergenModel& model, const SpectraTable& table,
                               InputKind kind);

/// Trains on @p training with the full procedure and measures it on @p test; with @p open_set,
/// also leave-one-class-out over the training classes (left-out spectra from both tables).
Result<EvaluationReport> evaluate_split(const SpectraTable& training, const SpectraTable& test,
                                        const TrainOptions& options,
                                        std::optional<OpenSetMode> open_set);

/// K-fold cross-validation of the whole procedure (folds as in training: contiguous blocks
/// within each class), plus leave-one-class-out on @p training if asked.
Result<EvaluationReport> evaluate_cv(const SpectraTable& training, int folds,
                                     const TrainOptions& options,
                                     std::optional<OpenSetMode> open_set);

/// Leave-one-class-out: for each training class, trains without it (with @p options as given:
/// fix them to a chosen candidate for OpenSetMode::Chosen) and classifies its spectra in
/// @p training and (if given) @p test.
Result<OpenSet> leave_one_class_out(const SpectraTable& training, const SpectraTable* test,
                                    const TrainOptions& options);

/// @p options with the preprocessing, components and alpha fixed to @p c.
TrainOptions fixed_to(const TrainOptions& options, const Candidate& c);

/// The rows of @p table at @p rows (in that order).
SpectraTable select_rows(const SpectraTable& table, const std::vector<Eigen::Index>& rows);

}  // namespace roboclean::nir
