#include "nir_sensor/link/material_library.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace roboclean::nir {
namespace {

struct Band {
  double center, width, depth;
};

MaterialSpectrum synthetic(double base, double slope, std::initializer_list<Band> bands) {
  MaterialSpectrum s;
  for (double nm = 1500; nm <= 2000; nm += 1) {
    double a = 0;
    for (const Band& b : bands)
      a += b.depth * std::exp(-0.5 * std::pow((nm - b.center) / b.width, 2));
    s.nm.push_back(nm);
    s.reflectance.push_back(
        std::clamp((base + slope * (nm - 1750) / 250) * std::exp(-a), 0.0, 1.0));
  }
  return s;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ','))
    out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

MaterialLibrary MaterialLibrary::builtin() {
  MaterialLibrary lib;
  lib.add("white_reference", synthetic(0.99, 0.0, {}));
  lib.add("dust", synthetic(0.30, -0.03, {{1930, 45, 0.10}}));
  lib.add("wheat_flour",
          synthetic(0.78, -0.04,
                    {{1580, 40, 0.05}, {1700, 25, 0.06}, {1775, 30, 0.05}, {1930, 40, 0.45}}));
  lib.add("peanut_flour",
          synthetic(0.66, -0.02,
                    {{1725, 18, 0.30}, {1762, 18, 0.26}, {1660, 30, 0.06}, {1930, 40, 0.18}}));
  return lib;
}

void MaterialLibrary::add(const std::string& name, MaterialSpectrum spectrum) {
  spectra_[name] = std::move(spectrum);
}

void MaterialLibrary::add_missing(const MaterialLibrary& other) {
  for (const auto& [name, s] : other.spectra_)
    spectra_.try_emplace(name, s);
}

std::vector<std::string> MaterialLibrary::names() const {
  std::vector<std::string> out;
  for (const auto& [name, s] : spectra_)
    out.push_back(name);
  return out;
}

double MaterialLibrary::reflectance(const std::string& name, double nm) const {
  auto it = spectra_.find(name);
  if (it == spectra_.end() || it->second.nm.empty()) return 0.0;
  const auto& x = it->second.nm;
  const auto& y = it->second.reflectance;
  if (nm <= x.front()) return y.front();
  if (nm >= x.back()) return y.back();
  size_t i = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), nm) - x.begin());
  double t = (nm - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}

Result<MaterialLibrary> MaterialLibrary::load_csv(const std::string& path, Values values) {
  std::ifstream in(path);
  if (!in) return fail(Errc::NotFound, path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return fail(Errc::Invalid, path + ":1:1: empty file");
  auto header = split_csv(line);
  if (header.size() < 3 || header[0] != "label") {
    return fail(Errc::Invalid, path + ":1:1: header must be label,<nm>,<nm>,...");
  }
  std::vector<double> nm;
  size_t col = header[0].size() + 2;
  for (size_t i = 1; i < header.size(); ++i) {
    char* end = nullptr;
    double v = std::strtod(header[i].c_str(), &end);
    if (header[i].empty() || *end != '\0' || (!nm.empty() && v <= nm.back())) {
      return fail(Errc::Invalid, fmt::format("{}:1:{}: '{}' is not an ascending wavelength", path,
                                             col, header[i]));
    }
    nm.push_back(v);
    col += header[i].size() + 1;
  }
  std::map<std::string, std::pair<std::vector<double>, int>> sums;
  for (int lineno = 2; std::getline(in, line); ++lineno) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto cells = split_csv(line);
    if (cells.size() != header.size()) {
      return fail(Errc::Invalid, fmt::format("{}:{}:1: {} fields, the header has {}", path, lineno,
                                             cells.size(), header.size()));
    }
    auto& [sum, count] = sums[cells[0]];
    sum.resize(nm.size(), 0.0);
    size_t c = cells[0].size() + 2;
    for (size_t i = 1; i < cells.size(); ++i) {
      char* end = nullptr;
      double v = std::strtod(cells[i].c_str(), &end);
      bool absorbance = values == Values::Absorbance;
      bool ok = !cells[i].empty() && *end == '\0' && std::isfinite(v) &&
                (absorbance ? v > -0.5 && v < 6 : v >= 0 && v <= 2);
      if (!ok) {
        return fail(Errc::Invalid,
                    fmt::format("{}:{}:{}: '{}' is not {}", path, lineno, c, cells[i],
                                absorbance ? "an absorbance in -0.5..6" : "a reflectance in 0..2"));
      }
      sum[i - 1] += absorbance ? std::pow(10.0, -v) : v;  // R = 10^-A
      c += cells[i].size() + 1;
    }
    ++count;
  }
  MaterialLibrary lib;
  for (auto& [name, sc] : sums) {
    MaterialSpectrum s{nm, sc.first};
    for (double& v : s.reflectance)
      v /= sc.second;
    lib.add(name, std::move(s));
  }
  return lib;
}

Result<MaterialLibrary> MaterialLibrary::load_directory(const std::string& dir) {
  return load_csv((std::filesystem::path(dir) / "materials.csv").string(), Values::Absorbance);
}

}  // namespace roboclean::nir
