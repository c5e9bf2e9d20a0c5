// The allergen model file (nir_sensor/spectral/model_file): any text gets a model or an error
// naming the field; a model that loads classifies a spectrum on its grid and writes itself back.
#include <cstdlib>

#include "nir_sensor/spectral/allergen_model.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  auto model = nir::AllergenModel::from_json(fuzz::as_text(data, size), "fuzz.json");
  if (!model) return 0;
  const size_t n = model->wavelengths().size();
  Eigen::VectorXd absorbance = Eigen::VectorXd::LinSpaced(Eigen::Index(n), 0.1, 0.9);
  (void)model->classify_on_grid(absorbance);
  nir::Spectrum s{model->wavelengths(), std::vector<double>(n, 0.5)};
  (void)model->classify(s, nir::InputKind::Reflectance);
  auto again = nir::AllergenModel::from_json(model->to_json(), "again.json");
  if (!again) std::abort();
  return 0;
}
