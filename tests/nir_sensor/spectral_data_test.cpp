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
// 120 training spectra, 42 test spectra of 5 oil types (type 5 has no test spectra).
TEST(MayonnaiseValidation, TestSplitAccuracyAboveFloor) {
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
  double accuracy = doc["accuracy"].get<double>();
  double nearest = nearest_correct / 42.0;
  std::cout << "mayonnaise test split: accuracy " << accuracy << " (" << doc["correct"] << "/42, "
            << doc["unknown"] << " flagged unknown), nearest class correct " << nearest_correct
            << "/42\n";
  // Floors. Chance is 1/6. The split is deterministic and so is training (no random folds), so
  // the figures only move if the pipeline changes: at the time of writing 42/42 nearest-class and
  // 37/42 accepted-and-correct (5 new mixtures fall beyond the 0.99 limits set by 5-fold CV on
  // only 12-30 spectra per class). The floors leave two spectra (~5 %) of slack for floating-
  // point differences between platforms; losing more means the pipeline or the model broke.
  EXPECT_GE(nearest, 40.0 / 42) << c.output;
  EXPECT_GE(accuracy, 35.0 / 42) << c.output;
}

}  // namespace
