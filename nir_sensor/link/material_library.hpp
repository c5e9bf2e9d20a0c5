// Reflectance spectra of materials, for the sensor emulator.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "base/result.hpp"

namespace roboclean::nir {

struct MaterialSpectrum {
  std::vector<double> nm;           // ascending
  std::vector<double> reflectance;  // 0..1, one per nm
};

class MaterialLibrary {
 public:
  /// Synthetic built-ins (dust, wheat_flour, peanut_flour, white_reference), made from the band
  /// positions of the reference notes: fat C-H near 1725/1760 nm, starch, water near 1940 nm.
  static MaterialLibrary builtin();
  enum class Values : uint8_t { Reflectance, Absorbance };
  /// Reads DIR/materials.csv, the config/nir library format: absorbance log10(1/R) spectra.
  static Result<MaterialLibrary> load_directory(const std::string& dir);
  /// Header `label,<nm>,<nm>,...`, one spectrum per row; rows with the same label are averaged.
  /// Errors name file:line:column.
  static Result<MaterialLibrary> load_csv(const std::string& path, Values values);

  void add(const std::string& name, MaterialSpectrum spectrum);
  /// Adds the materials of @p other that this library lacks (e.g. the built-in floor dust under a
  /// config/nir library).
  void add_missing(const MaterialLibrary& other);
  bool contains(const std::string& name) const { return spectra_.contains(name); }
  std::vector<std::string> names() const;
  /// Reflectance at @p nm, linearly interpolated, held constant beyond the ends.
  double reflectance(const std::string& name, double nm) const;

 private:
  std::map<std::string, MaterialSpectrum> spectra_;
};

}  // namespace roboclean::nir
