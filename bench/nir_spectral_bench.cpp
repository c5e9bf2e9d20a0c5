// Time to classify one spectrum with the committed allergen model, and the spectral pipeline
// from a raw scan to the preprocessed vector (S2.0 grid: 201 points, 1550-1950 nm).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/references.hpp"

namespace {

using namespace roboclean::nir;

const std::string kDir = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/nir/";

struct Fixture {
  AllergenModel model;
  Spectrum peanut;  // absorbance on the model grid
};

const Fixture& fixture() {
  static const Fixture f = [] {
    auto m = AllergenModel::load(kDir + "allergen-model.json");
    auto lib = read_spectra_csv(kDir + "materials.csv");
    if (!m || !lib) {
      std::cerr << (m ? lib.error().message : m.error().message) << "\n";
      std::exit(1);
    }
    return Fixture{*m, lib->spectrum(1)};
  }();
  return f;
}

void BM_ClassifyOneSpectrum(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state)
    benchmark::DoNotOptimize(f.model.classify(f.peanut));
}
BENCHMARK(BM_ClassifyOneSpectrum);

// The same spectrum on a 1 nm grid: classification includes resampling to the model's grid.
void BM_ClassifyOneSpectrumResampled(benchmark::State& state) {
  const Fixture& f = fixture();
  Spectrum fine = *resample(f.peanut, uniform_grid(1550, 1950, 1));
  for (auto _ : state)
    benchmark::DoNotOptimize(f.model.classify(fine));
}
BENCHMARK(BM_ClassifyOneSpectrumResampled);

// Raw scan -> reflectance (dark/white) -> quality gates -> absorbance -> SG(11,2,1) -> SNV -> trim.
void BM_PipelineRawToPreprocessed(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto& grid = f.peanut.wavelengths_nm;
  Spectrum dark{grid, std::vector<double>(grid.size(), 120.0)};
  Spectrum white{grid, std::vector<double>(grid.size(), 30000.0)};
  Spectrum raw{grid, {}};
  for (double a : f.peanut.values)
    raw.values.push_back(120.0 + std::pow(10.0, -a) * 29880.0);
  auto refs = *make_references(Scan{dark, {}, 30}, Scan{white, {}, 30});
  Scan scan{raw, {}, 30};
  QualityLimits limits;
  auto pre =
      *Preprocessor::make(f.model.preprocess_params(), static_cast<Eigen::Index>(grid.size()));
  for (auto _ : state) {
    auto r = reflectance(scan.raw, refs);
    auto q = check_quality(scan, *r, limits);
    benchmark::DoNotOptimize(q);
    Spectrum a = absorbance_from_reflectance(*r);
    benchmark::DoNotOptimize(pre.apply(
        Eigen::Map<const Eigen::VectorXd>(a.values.data(), static_cast<Eigen::Index>(a.size()))));
  }
}
BENCHMARK(BM_PipelineRawToPreprocessed);

void BM_SavgolOnly(benchmark::State& state) {
  const Fixture& f = fixture();
  auto sg = *SavgolFilter::make(f.model.preprocess_params().savgol, 201);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(f.peanut.values.data(), 201);
  for (auto _ : state)
    benchmark::DoNotOptimize(sg.apply(x));
}
BENCHMARK(BM_SavgolOnly);

void BM_LoadModelFile(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(AllergenModel::load(kDir + "allergen-model.json"));
}
BENCHMARK(BM_LoadModelFile)->Unit(benchmark::kMicrosecond);

}  // namespace
