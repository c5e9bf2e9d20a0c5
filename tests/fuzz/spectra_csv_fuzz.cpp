// Labelled spectra as CSV (nir_sensor/spectral/spectra_csv): any text gets a table or a
// located error; a table survives cropping, resampling and a write/read round trip.
#include <cstdlib>

#include "nir_sensor/spectral/spectra_csv.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  auto table = nir::parse_spectra_csv(fuzz::as_text(data, size), "fuzz.csv");
  if (!table) {
    if (table.error().message.find("fuzz.csv") == std::string::npos) std::abort();
    return 0;
  }
  if (table->labels.size() != size_t(table->rows()) ||
      size_t(table->values.cols()) != table->wavelengths_nm.size())
    std::abort();
  for (Eigen::Index r = 0; r < table->rows(); ++r)
    (void)nir::validate(table->spectrum(r));
  (void)table->all_labelled();
  const auto& nm = table->wavelengths_nm;
  if (!nm.empty()) {
    (void)nir::crop(*table, nm.front(), nm.back());
    std::vector<double> grid{nm.front(), (nm.front() + nm.back()) / 2, nm.back()};
    (void)nir::resample(*table, grid);
  }
  auto again = nir::parse_spectra_csv(nir::format_spectra_csv(*table), "again.csv");
  if (!again || again->rows() != table->rows()) std::abort();
  return 0;
}
