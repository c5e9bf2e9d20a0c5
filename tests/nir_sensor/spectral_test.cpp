// The spectral pipeline: grids, Savitzky-Golay, SNV, references, quality gates, CSV.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "nir_sensor/spectral/preprocess.hpp"
#include "nir_sensor/spectral/references.hpp"
#include "nir_sensor/spectral/savgol.hpp"
#include "nir_sensor/spectral/spectra_csv.hpp"
#include "nir_sensor/spectral/spectrum.hpp"

namespace {

using namespace roboclean::nir;
using roboclean::TimePoint;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

Spectrum line_spectrum(std::vector<double> grid, double a, double b) {
  Spectrum s{std::move(grid), {}};
  for (double w : s.wavelengths_nm)
    s.values.push_back(a + b * w);
  return s;
}

TEST(Spectrum, ResampleInterpolatesLinearlyAndRefusesWhatItDoesNotCover) {
  Spectrum s = line_spectrum(uniform_grid(1500, 2000, 4), 1.0, 0.01);
  auto r = resample(s, uniform_grid(1550, 1950, 2));
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->size(), 201u);
  for (size_t i = 0; i < r->size(); ++i) {
    EXPECT_NEAR(r->values[i], 1.0 + 0.01 * r->wavelengths_nm[i], 1e-12);
  }
  auto gap = resample(s, uniform_grid(1450, 1950, 2));
  ASSERT_FALSE(gap);
  EXPECT_THAT(gap.error().message, HasSubstr("covers 1500-2000 nm but the model needs 1450-1950"));
  Spectrum bad{{1, 3, 2}, {0, 0, 0}};
  EXPECT_THAT(validate(bad).error().message, HasSubstr("increase strictly"));
  EXPECT_EQ(crop(s, 1550, 1560).size(), 3u);  // 1552, 1556, 1560
  EXPECT_FALSE(uniform_step({1, 2, 4}));
  EXPECT_DOUBLE_EQ(*uniform_step(uniform_grid(1550, 1950, 2)), 2.0);
}

// A polynomial of degree <= polyorder is reproduced exactly, edges included, and its derivatives
// come out per unit of delta: an independent check of the 'interp' edges.
TEST(Savgol, ReproducesPolynomialsAndTheirDerivativesIncludingEdges) {
  const double h = 2.0;
  Eigen::VectorXd x(40), d1(40), d2(40);
  for (int i = 0; i < 40; ++i) {
    double t = 1550 + h * i - 1600;
    x(i) = 0.3 + 0.02 * t - 1e-4 * t * t + 2e-7 * t * t * t;
    d1(i) = 0.02 - 2e-4 * t + 6e-7 * t * t;
    d2(i) = -2e-4 + 12e-7 * t;
  }
  auto s = savgol_filter(x, {11, 3, 0, h});
  auto f = savgol_filter(x, {11, 3, 1, h});
  auto g = savgol_filter(x, {9, 4, 2, h});
  ASSERT_TRUE(s && f && g);
  EXPECT_LT((*s - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((*f - d1).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((*g - d2).cwiseAbs().maxCoeff(), 1e-12);
  // A quadratic fit cannot follow the cubic: the smoothed edge differs from the data.
  auto q = savgol_filter(x, {11, 2, 0, h});
  EXPECT_GT(std::abs((*q)(0) - x(0)), 1e-6);
}

TEST(Savgol, RejectsImpossibleParameters) {
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(20, 0, 1);
  EXPECT_THAT(savgol_filter(x, {10, 2, 0, 1}).error().message, HasSubstr("must be odd"));
  EXPECT_THAT(savgol_filter(x, {5, 5, 0, 1}).error().message, HasSubstr("polyorder 5"));
  EXPECT_THAT(savgol_filter(x, {5, 2, 3, 1}).error().message, HasSubstr("deriv 3"));
  EXPECT_THAT(savgol_filter(x, {21, 2, 0, 1}).error().message, HasSubstr("longer than"));
  EXPECT_THAT(savgol_filter(x, {5, 2, 0, 0}).error().message, HasSubstr("delta"));
}

TEST(Snv, CentresAndScalesWithSampleStandardDeviation) {
  Eigen::VectorXd x(4);
  x << 1, 2, 3, 6;
  auto s = snv(x);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->mean(), 0, 1e-15);
  EXPECT_NEAR(s->squaredNorm() / 3, 1, 1e-14);  // n - 1
  EXPECT_NEAR((*s)(3), (6 - 3) / std::sqrt(14.0 / 3), 1e-14);
  EXPECT_THAT(snv(Eigen::VectorXd::Constant(5, 0.7)).error().message, HasSubstr("flat"));
}

TEST(Preprocess, AbsorbanceClipsAndPipelineTrims) {
  Eigen::VectorXd r(3);
  r << 1.0, 0.1, 0.0;
  Eigen::VectorXd a = absorbance_from_reflectance(r);
  EXPECT_NEAR(a(0), 0, 1e-15);
  EXPECT_NEAR(a(1), 1, 1e-15);
  EXPECT_NEAR(a(2), 4, 1e-12);  // clipped at 1e-4, not infinite
  auto pre = Preprocessor::make(PreprocessParams{}, 201);
  ASSERT_TRUE(pre);
  EXPECT_EQ(pre->output_size(), 191);
  EXPECT_FALSE(pre->apply(Eigen::VectorXd::Zero(100)));
  EXPECT_FALSE(Preprocessor::make(PreprocessParams{.trim = 100}, 201));
}

Scan scan(std::vector<double> values, TimePoint at, double temp) {
  Spectrum s{uniform_grid(1550, 1550 + 2.0 * static_cast<double>(values.size() - 1), 2), values};
  return Scan{s, at, temp};
}

TEST(References, ReflectanceAndWhenToRetakeThem) {
  TimePoint t0{std::chrono::hours(1000)};
  auto refs = make_references(scan({10, 10, 10}, t0, 30.0), scan({110, 210, 60}, t0 + 1s, 30.0));
  ASSERT_TRUE(refs) << refs.error().message;
  auto r = reflectance(scan({60, 110, 35}, t0, 30).raw, *refs);
  ASSERT_TRUE(r);
  EXPECT_THAT(r->values, ::testing::ElementsAre(0.5, 0.5, 0.5));
  EXPECT_THAT(make_references(scan({10, 10}, t0, 30), scan({20, 10}, t0, 30)).error().message,
              HasSubstr("not brighter than dark at 1552 nm"));
  EXPECT_FALSE(reflectance(scan({1, 2}, t0, 30).raw, *refs));

  ReferencePolicy policy;  // 30 min, 2 degC
  EXPECT_EQ(rereference_reason(policy, nullptr, t0, 30), RereferenceReason::Missing);
  EXPECT_EQ(rereference_reason(policy, &*refs, t0 + 29min, 31.9), std::nullopt);
  EXPECT_EQ(rereference_reason(policy, &*refs, t0 + 30min, 30), RereferenceReason::Expired);
  EXPECT_EQ(rereference_reason(policy, &*refs, t0 + 1min, 27.5),
            RereferenceReason::TemperatureDrift);
}

TEST(QualityGates, SaturatedDarkAndTemperatureAreRejectedWithReasons) {
  TimePoint t0{};
  QualityLimits limits;
  limits.saturation_level = 1000;
  Spectrum ok_r{{1550, 1552, 1554}, {0.5, 0.6, 0.4}};
  EXPECT_TRUE(check_quality(scan({500, 600, 400}, t0, 30), ok_r, limits));
  auto sat = check_quality(scan({500, 1000, 400}, t0, 30), ok_r, limits);
  ASSERT_FALSE(sat);
  EXPECT_EQ(sat.error().gate, QualityGate::Saturated);
  EXPECT_THAT(sat.error().message, HasSubstr("saturated: 1 of 3 points, first at 1552 nm"));
  Spectrum bright{{1550, 1552, 1554}, {0.5, 1.7, 0.4}};
  EXPECT_EQ(check_quality(scan({1, 2, 3}, t0, 30), bright, limits).error().gate,
            QualityGate::Saturated);
  Spectrum dark{{1550, 1552, 1554}, {0.01, 0.01, 0.02}};
  auto d = check_quality(scan({1, 2, 3}, t0, 30), dark, limits);
  EXPECT_EQ(d.error().gate, QualityGate::TooDark);
  EXPECT_THAT(d.error().message, HasSubstr("mean reflectance 0.0133 below 0.0200"));
  auto hot = check_quality(scan({1, 2, 3}, t0, 61), ok_r, limits);
  EXPECT_EQ(hot.error().gate, QualityGate::Temperature);
  EXPECT_THAT(hot.error().message, HasSubstr("61.0 degC, allowed 0.0..50.0"));
}

TEST(SpectraCsv, ParsesQuotedLabelsAndNamesFileLineColumnOnErrors) {
  auto t = parse_spectra_csv("label,1550 nm,1552\n\"wheat, flour\",0.1,0.2\n,0.3,4e-1\n", "a.csv");
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_THAT(t->labels, ::testing::ElementsAre("wheat, flour", ""));
  EXPECT_THAT(t->wavelengths_nm, ::testing::ElementsAre(1550, 1552));
  EXPECT_DOUBLE_EQ(t->values(1, 1), 0.4);
  EXPECT_EQ(t->lines[1], 3);
  auto round = parse_spectra_csv(format_spectra_csv(*t), "b.csv");
  ASSERT_TRUE(round);
  EXPECT_EQ(round->labels, t->labels);
  EXPECT_EQ(round->values, t->values);

  auto err = [](const char* text) { return parse_spectra_csv(text, "f.csv").error().message; };
  EXPECT_EQ(err("label,1550,1552\nx,0.1,abc\n"), "f.csv:2:7: 'abc' is not a number (1552 nm)");
  EXPECT_EQ(err("label,1550,1552\n\nx,0.1\n"),
            "f.csv:3:1: 1 values but the header has 2 wavelengths");
  EXPECT_EQ(err("name,1550,1552\n"), "f.csv:1:1: header must start with 'label', found 'name'");
  EXPECT_EQ(err("label,1550,1549\nx,1,2\n"),
            "f.csv:1:12: wavelength 1549 nm does not increase (after 1550 nm)");
  EXPECT_EQ(err("label,1550,x\n"), "f.csv:1:12: header 'x' is not a wavelength in nm");
  EXPECT_EQ(err("label,1550,1552\n\"x,1,2\n"), "f.csv:2:1: unterminated quoted field");
  EXPECT_EQ(err("label,1550,1552\n"), "f.csv:1:1: no spectra");
  EXPECT_EQ(err(""), "f.csv:1:1: empty file (no header)");
  EXPECT_EQ(read_spectra_csv("/nonexistent.csv").error().message, "/nonexistent.csv: cannot open");
}

}  // namespace
