// The allergen classifier: the committed synthetic model, any grid, the model file, the CLI.
#include "nir_sensor/spectral/allergen_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "nir_sensor/spectral/chi_square.hpp"
#include "tests/support/process.hpp"

namespace {

using namespace roboclean::nir;
using roboclean::testing::run_command;
using roboclean::testing::source_path;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kModel = source_path("config/nir/allergen-model.json");
const std::string kMaterials = source_path("config/nir/materials.csv");

SpectraTable materials() {
  auto t = read_spectra_csv(kMaterials);
  EXPECT_TRUE(t) << t.error().message;
  return *t;
}

AllergenModel model() {
  auto m = AllergenModel::load(kModel);
  EXPECT_TRUE(m) << m.error().message;
  return *m;
}

TEST(AllergenModel, CommittedModelKnowsTheLibraryAndRejectsCocoa) {
  AllergenModel m = model();
  SpectraTable lib = materials();
  EXPECT_EQ(m.classes().size(), 5u);
  for (Eigen::Index i = 0; i < lib.rows(); ++i) {
    auto c = m.classify(lib.spectrum(i));
    ASSERT_TRUE(c) << c.error().message;
    const std::string& truth = lib.labels[static_cast<size_t>(i)];
    if (truth == "cocoa_powder") {
      EXPECT_TRUE(c->unknown) << "cocoa classified as " << c->label;
    } else {
      EXPECT_EQ(c->label, truth);
      EXPECT_FALSE(c->unknown) << truth << " distance " << c->distance;
      EXPECT_GT(c->score, 0.99) << truth;
    }
  }
}

TEST(AllergenModel, AnyCoveringGridWorksAndReflectanceIsAccepted) {
  AllergenModel m = model();
  SpectraTable lib = materials();
  Spectrum peanut = lib.spectrum(1);
  ASSERT_EQ(lib.labels[1], "peanut_flour");
  auto base = m.classify(peanut);
  ASSERT_TRUE(base);
  // 1 nm grid, wider than the model's: linear interpolation back to 2 nm is exact here.
  auto fine = resample(peanut, uniform_grid(1550, 1950, 1));
  ASSERT_TRUE(fine);
  auto c = m.classify(*fine);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->label, "peanut_flour");
  EXPECT_NEAR(c->distance, base->distance, 1e-9);
  // An irregular grid (every third point of a 1.3 nm grid) still works, approximately.
  Spectrum irregular;
  for (double w = 1549; w <= 1951; w += 1.3)
    irregular.wavelengths_nm.push_back(w);
  irregular.wavelengths_nm.push_back(1951.5);
  Spectrum wide = *resample(peanut, uniform_grid(1550, 1950, 2));
  for (double w : irregular.wavelengths_nm) {
    irregular.values.push_back(resample(wide, {std::clamp(w, 1550.0, 1950.0)})->values[0]);
  }
  auto ci = m.classify(irregular);
  ASSERT_TRUE(ci) << ci.error().message;
  EXPECT_EQ(ci->label, "peanut_flour");
  auto narrow = m.classify(crop(peanut, 1600, 1900));
  ASSERT_FALSE(narrow);
  EXPECT_THAT(narrow.error().message,
              HasSubstr("covers 1600-1900 nm but the model needs 1550-1950"));

  Spectrum r = peanut;
  for (double& v : r.values)
    v = std::pow(10.0, -v);
  auto cr = m.classify(r, InputKind::Reflectance);
  ASSERT_TRUE(cr);
  EXPECT_EQ(cr->label, "peanut_flour");
  EXPECT_NEAR(cr->distance, base->distance, 1e-9);
}

// A training set made here: library spectra with scatter, offset and noise.
SpectraTable noisy_library(int per_class, unsigned seed, bool with_cocoa) {
  SpectraTable lib = materials(), out;
  out.wavelengths_nm = lib.wavelengths_nm;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::vector<Eigen::RowVectorXd> rows;
  for (Eigen::Index i = 0; i < lib.rows(); ++i) {
    if (!with_cocoa && lib.labels[static_cast<size_t>(i)] == "cocoa_powder") continue;
    for (int k = 0; k < per_class; ++k) {
      Eigen::RowVectorXd r = lib.values.row(i) * (1 + 0.05 * n(rng));
      r.array() += 0.03 * n(rng);
      for (Eigen::Index j = 0; j < r.size(); ++j)
        r(j) += 0.002 * n(rng);
      rows.push_back(r);
      out.labels.push_back(lib.labels[static_cast<size_t>(i)]);
      out.lines.push_back(static_cast<int>(rows.size()) + 1);
    }
  }
  out.values.resize(static_cast<Eigen::Index>(rows.size()), lib.values.cols());
  for (size_t i = 0; i < rows.size(); ++i)
    out.values.row(static_cast<Eigen::Index>(i)) = rows[i];
  return out;
}

TEST(AllergenModel, TrainsSavesAndReloadsToTheSameAnswers) {
  TrainReport rep;
  auto m = AllergenModel::train(noisy_library(25, 11, false), TrainOptions{}, nullptr, &rep);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_GE(rep.components, 4);  // at least classes - 1
  EXPECT_DOUBLE_EQ(rep.chosen_cv_accuracy, 1.0);
  EXPECT_EQ(rep.limits_from, "5-fold cross-validation");
  auto again = AllergenModel::from_json(m->to_json(), "mem.json");
  ASSERT_TRUE(again) << again.error().message;
  SpectraTable test = noisy_library(10, 12, true);
  int correct = 0, cocoa_unknown = 0;
  for (Eigen::Index i = 0; i < test.rows(); ++i) {
    auto a = m->classify(test.spectrum(i)), b = again->classify(test.spectrum(i));
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->label, b->label);
    EXPECT_DOUBLE_EQ(a->distance, b->distance);
    EXPECT_DOUBLE_EQ(a->q_residual, b->q_residual);
    if (test.labels[static_cast<size_t>(i)] == "cocoa_powder") {
      cocoa_unknown += a->unknown;
    } else {
      correct += a->label == test.labels[static_cast<size_t>(i)];
    }
  }
  EXPECT_EQ(correct, 50);
  EXPECT_EQ(cocoa_unknown, 10);
}

TEST(AllergenModel, TrainingRejectsUnusableData) {
  SpectraTable t = noisy_library(3, 1, false);
  t.labels[0] = "";
  EXPECT_THAT(AllergenModel::train(t, {}).error().message, HasSubstr("line 2 has no label"));
  t = noisy_library(3, 1, false);
  t.labels[0] = "singleton";
  EXPECT_THAT(AllergenModel::train(t, {}).error().message,
              HasSubstr("class 'singleton' has 1 training spectrum"));
  t = noisy_library(3, 1, false);
  for (auto& l : t.labels)
    l = "same";
  EXPECT_THAT(AllergenModel::train(t, {}).error().message, HasSubstr("at least 2 classes"));
  t = noisy_library(3, 1, false);
  t.wavelengths_nm[7] += 0.5;
  EXPECT_THAT(AllergenModel::train(t, {}).error().message, HasSubstr("not uniform"));
}

std::string model_text() {
  std::ifstream in(kModel);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string load_error(const nlohmann::json& j) {
  auto m = AllergenModel::from_json(j.dump(), "m.json");
  return m ? "loaded" : m.error().message;
}

TEST(ModelFile, MalformedOrWrongVersionFilesAreRefusedClearly) {
  auto j = nlohmann::json::parse(model_text());
  EXPECT_EQ(load_error(j), "loaded");
  auto v3 = j;
  v3["version"] = 3;
  EXPECT_THAT(load_error(v3), HasSubstr("m.json: model version 3 is not supported (this build "
                                        "reads versions 1 to 2)"));
  auto other = j;
  other["format"] = "something-else";
  EXPECT_THAT(load_error(other), HasSubstr("not a RoboClean NIR model"));
  auto short_row = j;
  short_row["pca_loadings"][0].erase(0);
  EXPECT_EQ(load_error(short_row), "m.json: pca_loadings[0]: expected 191 numbers, found 190");
  auto no_classes = j;
  no_classes.erase("classes");
  EXPECT_EQ(load_error(no_classes), "m.json: classes: missing");
  auto bad_limit = j;
  bad_limit["classes"][2]["q_scale"] = "big";
  EXPECT_EQ(load_error(bad_limit), "m.json: classes[2].q_scale: expected a finite number");
  auto zero_limit = j;
  zero_limit["classes"][1]["limit"] = 0;
  EXPECT_EQ(load_error(zero_limit), "m.json: classes[1].limit: must be positive");
  auto no_limit = j;
  no_limit["classes"][0].erase("q_dof");
  EXPECT_EQ(load_error(no_limit), "m.json: classes[0].q_dof: missing");
  auto bad_sg = j;
  bad_sg["preprocessing"]["savgol"]["window"] = 4;
  EXPECT_THAT(load_error(bad_sg), HasSubstr("m.json: preprocessing: savgol: window 4 must be odd"));
  auto broken =
      AllergenModel::from_json("{\n  \"format\": \"roboclean-nir-model\",\n  oops\n}", "m.json");
  EXPECT_EQ(broken.error().message, "m.json:3:3: not valid JSON");
  EXPECT_EQ(AllergenModel::load("/nonexistent.json").error().message,
            "/nonexistent.json: cannot open");
}

// Version 1 files (quantile limits) still load and classify as they did.
TEST(ModelFile, Version1FilesStillWork) {
  const std::string v1_path = source_path("tests/nir_sensor/data/allergen-model-v1.json");
  auto m = AllergenModel::load(v1_path);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->rejection(), Rejection::Quantile);
  SpectraTable lib = materials();
  for (Eigen::Index i = 0; i < lib.rows(); ++i) {
    auto c = m->classify(lib.spectrum(i));
    ASSERT_TRUE(c);
    const bool cocoa = lib.labels[static_cast<size_t>(i)] == "cocoa_powder";
    EXPECT_EQ(c->unknown, cocoa) << lib.labels[static_cast<size_t>(i)];
    if (!cocoa) {
      EXPECT_EQ(c->label, lib.labels[static_cast<size_t>(i)]);
    }
    // Version 1 semantics: unknown exactly when distance or Q exceeds its limit.
    const ClassInfo* info = nullptr;
    for (const auto& ci : m->classes())
      if (ci.label == c->label) info = &ci;
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(c->unknown, c->distance > info->distance_limit || c->q_residual > info->q_limit);
  }
  auto again = AllergenModel::from_json(m->to_json(), "v1.json");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(nlohmann::json::parse(m->to_json())["version"], 1);
  EXPECT_EQ(again->rejection(), Rejection::Quantile);
}

TEST(ModelFile, RoundTripKeepsTheChosenParameters) {
  TrainOptions opt;
  opt.max_components = 6;
  TrainReport rep;
  auto m = AllergenModel::train(noisy_library(12, 5, false), opt, nullptr, &rep);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->rejection(), Rejection::Combined);
  EXPECT_FALSE(rep.scores.empty());
  auto again = AllergenModel::from_json(m->to_json(), "mem.json");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->preprocess_params(), m->preprocess_params());
  EXPECT_EQ(again->preprocess_params(), rep.chosen.candidate.preprocess);
  EXPECT_EQ(again->components(), rep.chosen.candidate.components);
  EXPECT_EQ(again->alpha(), rep.chosen.candidate.alpha);
  EXPECT_EQ(again->training_report().chosen.known_accepted, rep.chosen.known_accepted);
  EXPECT_EQ(again->training_report().chosen.open_set_refused, rep.chosen.open_set_refused);
  EXPECT_EQ(again->training_report().folds, 5);
  ASSERT_EQ(again->classes().size(), m->classes().size());
  for (size_t c = 0; c < m->classes().size(); ++c) {
    EXPECT_EQ(again->classes()[c].distance_scale, m->classes()[c].distance_scale);
    EXPECT_EQ(again->classes()[c].q_dof, m->classes()[c].q_dof);
    EXPECT_EQ(again->classes()[c].limit, m->classes()[c].limit);
    EXPECT_GT(m->classes()[c].limit, 0);
  }
  // A fixed candidate is used as given.
  TrainOptions fixed = opt;
  PreprocessParams p;
  p.savgol = {7, 2, 2, 1.0};
  p.trim = 3;
  fixed.preprocessing = {p};
  fixed.components = 5;
  fixed.alphas = {0.005};
  auto f = AllergenModel::train(noisy_library(12, 5, false), fixed, nullptr, &rep);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->components(), 5);
  EXPECT_EQ(f->alpha(), 0.005);
  EXPECT_EQ(f->preprocess_params().savgol.window, 7);
  EXPECT_EQ(rep.scores.size(), 1u);
  EXPECT_EQ(describe(rep.chosen.candidate),
            "SG(window 7, polyorder 2, deriv 2) + SNV, trim 3, 5 components, alpha 0.005");
}

// Oracle: scipy.stats.chi2.ppf(p, dof).
TEST(ChiSquare, QuantileMatchesScipy) {
  struct Case {
    double p, dof, expected;
  };
  for (auto [p, dof, expected] :
       {Case{0.99, 1, 6.6348966010212145}, Case{0.999, 16, 39.252354790768464},
        Case{0.9999, 3, 21.107513466160444}, Case{0.95, 40, 55.75847927888702},
        Case{0.5, 2.5, 1.8738477677808791}, Case{0.999, 120, 173.6174364561601}}) {
    EXPECT_NEAR(chi_square_quantile(p, dof), expected, 1e-9 * expected) << p << " " << dof;
  }
  EXPECT_TRUE(std::isnan(chi_square_quantile(1.0, 3)));
}

roboclean::testing::CommandResult cli(const std::string& args) {
  return run_command(roboclean::testing::roboclean_binary() + " nir " + args);
}

TEST(NirCli, TrainAndClassifyFreshSyntheticSamples) {
  std::string dir = ::testing::TempDir();
  std::string gen = "/usr/bin/python3 " + source_path("tools/nir/make_synthetic_library.py");
  ASSERT_EQ(run_command(gen + " samples " + dir + "/train.csv --seed 21 --count 20").exit_code, 0);
  ASSERT_EQ(
      run_command(gen + " samples " + dir + "/test.csv --seed 22 --count 20 --unknown").exit_code,
      0);
  auto t = cli("train --csv " + dir + "/train.csv -o " + dir + "/m.json --window 15 --trim 7");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_THAT(t.output, HasSubstr("100 spectra, 5 classes, 201 points 1550-1950 nm"));
  EXPECT_THAT(t.output, HasSubstr("5-fold cross-validated accuracy 100.0%"));
  for (const std::string& model : {dir + "/m.json", kModel}) {
    auto c = cli("classify --json --model " + model + " --csv " + dir + "/test.csv");
    ASSERT_EQ(c.exit_code, 0) << c.output;
    auto doc = nlohmann::json::parse(c.output);
    int known_right = 0, cocoa_unknown = 0;
    for (const auto& r : doc["rows"]) {
      if (r["label"] == "cocoa_powder")
        cocoa_unknown += r["unknown"].get<bool>();
      else
        known_right += r["predicted"] == r["label"];
    }
    EXPECT_EQ(known_right, 100) << model;
    EXPECT_EQ(cocoa_unknown, 20) << model;
    EXPECT_EQ(doc["labelled"], 120);
  }
  auto text = cli("classify --model " + kModel + " --csv " + kMaterials);
  EXPECT_EQ(text.exit_code, 0) << text.output;
  EXPECT_THAT(text.output, HasSubstr("accuracy: 5/6 = 83.3% (1 flagged unknown)"));
}

// nir evaluate on a small synthetic fixture: every mode, text and JSON.
TEST(NirCli, EvaluateReportsConfusionRefusalsAndOpenSet) {
  std::string dir = ::testing::TempDir();
  std::string gen = "/usr/bin/python3 " + source_path("tools/nir/make_synthetic_library.py");
  ASSERT_EQ(run_command(gen + " samples " + dir + "/etrain.csv --seed 31 --count 10").exit_code, 0);
  ASSERT_EQ(
      run_command(gen + " samples " + dir + "/etest.csv --seed 32 --count 6 --unknown").exit_code,
      0);
  const std::string fixed = " --window 11 --trim 5 --max-components 6";
  auto split =
      cli("evaluate --json --csv " + dir + "/etrain.csv --test " + dir + "/etest.csv" + fixed);
  ASSERT_EQ(split.exit_code, 0) << split.output;
  auto doc = nlohmann::json::parse(split.output);
  EXPECT_EQ(doc["mode"], "test split");
  EXPECT_EQ(doc["known"], 30);
  EXPECT_EQ(doc["accepted_correct"], 30);
  EXPECT_EQ(doc["foreign"], 6);
  EXPECT_EQ(doc["foreign_refused"], 6);
  auto columns = doc["confusion"]["columns"];
  EXPECT_EQ(columns.size(), 6u);
  EXPECT_EQ(columns.back(), "unknown");
  EXPECT_EQ(doc["confusion"]["truths"].back(), "cocoa_powder");
  EXPECT_EQ(doc["confusion"]["counts"].back().back(), 6);  // cocoa, all in "unknown"
  EXPECT_EQ(doc["open_set"]["mode"], "chosen");
  EXPECT_EQ(doc["open_set"]["spectra"], 50 + 30);  // 10 training + 6 test spectra per class
  EXPECT_EQ(doc["open_set"]["refused"], 80);
  EXPECT_EQ(doc["open_set"]["test_spectra"], 30);

  auto cv = cli("evaluate --csv " + dir + "/etrain.csv --cv 2 --open-set nested" + fixed);
  ASSERT_EQ(cv.exit_code, 0) << cv.output;
  EXPECT_THAT(cv.output, HasSubstr("2-fold cross-validation: confusion matrix"));
  EXPECT_THAT(cv.output, HasSubstr("fold 2: SG(window 11, polyorder 2, deriv 1) + SNV, trim 5"));
  EXPECT_THAT(cv.output, HasSubstr("accepted and correct: 50/50 = 100.0%"));
  EXPECT_THAT(cv.output, HasSubstr("model choice re-run without it"));
  EXPECT_THAT(cv.output, HasSubstr("left-out-class spectra refused: 50/50 = 100.0%"));

  auto given = cli("evaluate --model " + kModel + " --test " + dir + "/etest.csv");
  ASSERT_EQ(given.exit_code, 0) << given.output;
  EXPECT_THAT(given.output, HasSubstr("accepted and correct: 30/30 = 100.0%"));
  EXPECT_THAT(given.output, HasSubstr("materials the model has no class for, refused: 6/6"));
  EXPECT_THAT(given.output, Not(HasSubstr("open set")));

  EXPECT_THAT(cli("evaluate --csv x.csv").output, HasSubstr("--csv needs --test FILE or --cv K"));
  EXPECT_THAT(cli("evaluate --model m.json").output, HasSubstr("--model needs --test FILE"));
  EXPECT_THAT(cli("evaluate --csv x --cv 2 --open-set maybe").output,
              HasSubstr("'maybe' is neither 'chosen' nor 'nested'"));
}

TEST(NirCli, BadInputGetsClearErrors) {
  auto usage = cli("train --csv x.csv");
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_THAT(usage.output, HasSubstr("missing -o MODEL"));
  EXPECT_EQ(cli("frobnicate").exit_code, 2);
  EXPECT_THAT(cli("classify --model m --csv c --input counts").output,
              HasSubstr("'counts' is neither 'absorbance' nor 'reflectance'"));
  auto missing = cli("classify --model /nonexistent.json --csv " + kMaterials);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("/nonexistent.json: cannot open"));
  std::string bad = ::testing::TempDir() + "/bad.csv";
  std::ofstream(bad) << "label,1550,1552\nx,0.1,0.2\ny,0.3,0.x\n";
  auto c = cli("classify --model " + kModel + " --csv " + bad);
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_THAT(c.output, HasSubstr(bad + ":3:7: '0.x' is not a number (1552 nm)"));
  std::string off = ::testing::TempDir() + "/off.csv";
  std::ofstream(off) << "label,1600,1602\nx,0.1,0.2\n";
  auto o = cli("classify --model " + kModel + " --csv " + off);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr(off + ":2: spectrum covers 1600-1602 nm but the model needs "
                                        "1550-1950 nm"));
}

}  // namespace
