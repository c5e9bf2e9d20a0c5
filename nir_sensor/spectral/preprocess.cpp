#include "nir_sensor/spectral/preprocess.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace roboclean::nir {

Result<InputKind> parse_input_kind(const std::string& word) {
  if (word == "absorbance") return InputKind::Absorbance;
  if (word == "reflectance") return InputKind::Reflectance;
  return fail(Errc::Invalid,
              fmt::format("--input: '{}' is neither 'absorbance' nor 'reflectance'", word));
}

const char* to_string(InputKind kind) {
  return kind == InputKind::Absorbance ? "absorbance" : "reflectance";
}

Eigen::VectorXd absorbance_from_reflectance(const Eigen::VectorXd& reflectance) {
  return reflectance.unaryExpr(
      [](double r) { return -std::log10(std::clamp(r, kMinReflectance, 2.0)); });
}

Spectrum absorbance_from_reflectance(const Spectrum& reflectance) {
  Spectrum a = reflectance;
  for (double& v : a.values)
    v = -std::log10(std::clamp(v, kMinReflectance, 2.0));
  return a;
}

Result<Eigen::VectorXd> snv(const Eigen::VectorXd& x) {
  if (x.size() < 2) return fail(Errc::Invalid, "snv: fewer than 2 points");
  double mean = x.mean();
  Eigen::VectorXd c = x.array() - mean;
  double sd = std::sqrt(c.squaredNorm() / static_cast<double>(x.size() - 1));
  if (!(sd > 1e-12 * std::max(1.0, std::abs(mean)))) {
    return fail(Errc::Invalid, "snv: the spectrum is flat (standard deviation 0)");
  }
  return c / sd;
}

Result<Preprocessor> Preprocessor::make(const PreprocessParams& p, Eigen::Index input_size) {
  Preprocessor pre;
  pre.params_ = p;
  pre.input_size_ = input_size;
  if (p.trim < 0 || 2 * static_cast<Eigen::Index>(p.trim) + 2 > input_size) {
    return fail(Errc::Invalid,
                fmt::format("trim {} leaves fewer than 2 of {} points", p.trim, input_size));
  }
  if (p.use_savgol) {
    auto f = SavgolFilter::make(p.savgol, input_size);
    if (!f) return std::unexpected(f.error());
    pre.savgol_ = std::move(*f);
  }
  return pre;
}

Result<Eigen::VectorXd> Preprocessor::apply(const Eigen::VectorXd& absorbance) const {
  if (absorbance.size() != input_size_) {
    return fail(Errc::Invalid,
                fmt::format("preprocess: {} points, expected {}", absorbance.size(), input_size_));
  }
  Eigen::VectorXd x = savgol_ ? savgol_->apply(absorbance) : absorbance;
  if (params_.use_snv) {
    auto s = snv(x);
    if (!s) return std::unexpected(s.error());
    x = std::move(*s);
  }
  return Eigen::VectorXd(x.segment(params_.trim, output_size()));
}

}  // namespace roboclean::nir
