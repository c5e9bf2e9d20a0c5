// The spectral pipeline and the classifier on real spectra (R package pls), against scipy.
// Needs the ctest fixtures nir_pls_data (export_pls_data.R) and nir_scipy (scipy_reference.py).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "nir_sensor/spectral/preprocess.hpp"
#include "nir_sensor/spectral/savgol.hpp"
#include "nir_sensor/spectral/spectra_csv.hpp"
#include "tests/support/process.hpp"

namespace {

using namespace roboclean::nir;

const std::string kData = std::string(ROBOCLEAN_BINARY_DIR) + "/nir-data";

SpectraTable load(const std::string& path) {
  auto t = read_spectra_csv(path);
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().message)
                             << " (run the whole test set: the nir_pls_data fixture makes it)";
  return t ? *t : SpectraTable{};
}

// Largest |a - b| relative to max(1, |b|): absolute near zero, relative for large values.
double worst_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return ((a - b).array().abs() / b.array().abs().max(1.0)).maxCoeff();
}

TEST(SpectralAgainstScipy, SavitzkyGolayAndSnvMatchTo1e9) {
  std::ifstream cases(kData + "/scipy/cases.txt");
  ASSERT_TRUE(cases) << "missing " << kData << "/scipy/cases.txt (fixture nir_scipy)";
  int savgol_cases = 0, snv_cases = 0;
  std::string line;
  while (std::getline(cases, line)) {
    std::istringstream in(line);
    std::string name, input;
    SavgolParams p;
    in >> name >> input >> p.window >> p.polyorder >> p.deriv >> p.delta;
    ASSERT_TRUE(in) << line;
    SpectraTable x = load(kData + "/" + input);
    SpectraTable expected = load(kData + "/scipy/" + name + ".csv");
    ASSERT_EQ(x.values.rows(), expected.values.rows()) << name;
    ASSERT_GT(x.values.rows(), 10) << name;
    Eigen::MatrixXd got(x.values.rows(), x.values.cols());
    for (Eigen::Index i = 0; i < x.values.rows(); ++i) {
      Eigen::VectorXd row = x.values.row(i).transpose();
      auto y = p.window == 0 ? snv(row) : savgol_filter(row, p);
      ASSERT_TRUE(y) << name << ": " << y.error().message;
      got.row(i) = y->transpose();
    }
    double err = worst_error(got, expected.values);
    std::cout << name << " on " << input << ": worst error " << err << "\n";
    EXPECT_LT(err, 1e-9) << name << " (" << input << ")";
    // The edges are where 'interp' differs from every other mode; check them on their own.
    if (p.window > 0) {
      Eigen::Index h = p.window / 2;
      EXPECT_LT(worst_error(got.leftCols(h), expected.values.leftCols(h)), 1e-9) << name;
      EXPECT_LT(worst_error(got.rightCols(h), expected.values.rightCols(h)), 1e-9) << name;
      ++savgol_cases;
    } else {
      ++snv_cases;
    }
  }
  EXPECT_GE(savgol_cases, 9);
  EXPECT_GE(snv_cases, 2);
}

roboclean::testing::CommandResult run(const std::string& args) {
  return roboclean::testing::run_command(roboclean::testing::roboclean_binary() + " " + args);
}

// Mayonnaise (Indahl et al. 1999; pls's train/test split), cropped to the S2.0 band 1552-1948 nm:
// 120 training spectra, 42 test spectra of 5 oil types (type 5 has no test spectra). The model
// is chosen by cross-validation on the training spectra alone (model_selection.hpp); the test
// split is only classified. Training is deterministic (no random folds), so the figures move only
// if the pipeline changes. At the time of writing: 42/42 accepted and correct, 159/162 of the
// left-out classes' spectra refused (41/42 of the test split's). The floors leave one or two
// spectra of slack for floating-point differences between platforms.
TEST(MayonnaiseValidation, TestSplitAcceptedAndLeftOutClassesRefused) {
  std::string model = kData + "/mayonnaise-model.json";
  auto t = run("nir train --csv " + kData + "/mayonnaise-train.csv -o " + model);
  ASSERT_EQ(t.exit_code, 0) << t.output;
  auto c = run("nir classify --json --model " + model + " --csv " + kData + "/mayonnaise-test.csv");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  auto doc = nlohmann::json::parse(c.output);
  ASSERT_EQ(doc["labelled"], 42);
  int nearest_correct = 0;
  for (const auto& r : doc["rows"])
    nearest_correct += r["predicted"] == r["label"];
  std::cout << t.output << "mayonnaise test split: " << doc["correct"] << "/42 accepted and "
            << "correct, nearest class correct " << nearest_correct << "/42\n";
  EXPECT_GE(nearest_correct, 41) << c.output;
  EXPECT_GE(doc["correct"].get<int>(), 41) << c.output;  // >= 97 %

  auto e = run("nir evaluate --json --csv " + kData + "/mayonnaise-train.csv --test " + kData +
               "/mayonnaise-test.csv");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  auto ev = nlohmann::json::parse(e.output);
  std::cout << "nir evaluate: " << ev["chosen"][0] << ", accepted and correct "
            << ev["accepted_correct"] << "/" << ev["known"] << ", wrongly named "
            << ev["wrongly_named"] << ", left-out-class spectra refused "
            << ev["open_set"]["refused"] << "/" << ev["open_set"]["spectra"] << " (test split "
            << ev["open_set"]["test_refused"] << "/" << ev["open_set"]["test_spectra"] << ")\n";
  EXPECT_EQ(ev["accepted_correct"], doc["correct"]);  // evaluate trains the same model
  EXPECT_EQ(ev["wrongly_named"], 0);
  EXPECT_EQ(ev["open_set"]["spectra"], 162);
  EXPECT_GE(ev["open_set"]["refused"].get<int>(), 157);      // >= 96.9 %
  EXPECT_GE(ev["open_set"]["test_refused"].get<int>(), 40);  // of 42
}

// Gasoline (Kalivas 1997): 60 spectra, 900-1700 nm, labelled by octane band (below 86, 86-88,
// 88 and up). Bands of one continuous property: the middle band lies between the others, so the
// open-set check cannot refuse much; what matters is that few spectra are named wrongly. At the
// time of writing (5-fold CV of the whole procedure): 49/60 accepted and correct, 2 wrongly
// named, 9 refused; 24/60 of left-out bands refused.
TEST(GasolineValidation, OctaneBandsByCrossValidation) {
  auto e = run("nir evaluate --json --cv 5 --csv " + kData + "/gasoline-grades.csv");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  auto ev = nlohmann::json::parse(e.output);
  std::cout << "gasoline octane bands: accepted and correct " << ev["accepted_correct"] << "/"
            << ev["known"] << ", wrongly named " << ev["wrongly_named"] << ", refused "
            << ev["refused"] << "; left-out bands refused " << ev["open_set"]["refused"] << "/"
            << ev["open_set"]["spectra"] << "\n";
  EXPECT_EQ(ev["known"], 60);
  EXPECT_GE(ev["accepted_correct"].get<int>(), 47);
  EXPECT_LE(ev["wrongly_named"].get<int>(), 4);
  EXPECT_GE(ev["open_set"]["refused"].get<int>(), 20);
}

}  // namespace
