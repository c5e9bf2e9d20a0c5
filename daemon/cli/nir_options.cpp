// Options `nir train` and `nir evaluate` share.
#include "daemon/cli/nir_options.hpp"

#include <fmt/format.h>

#include <charconv>
#include <iostream>

#include "daemon/cli/commands.hpp"

namespace roboclean::cli {
namespace {

using namespace roboclean::nir;

std::optional<double> to_number(Args& args, const std::string& name, const std::string& word) {
  double v = 0;
  auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc{} || end != word.data() + word.size()) {
    args.error(name + ": '" + word + "' is not a number");
    return std::nullopt;
  }
  return v;
}

void int_option(Args& args, const std::string& name, int& out) {
  if (auto w = args.value(name)) {
    if (auto v = to_integer(args, name, *w)) out = static_cast<int>(*v);
  }
}

}  // namespace

InputKind nir_input_option(Args& args) {
  auto w = args.value("--input");
  if (!w) return InputKind::Absorbance;
  auto k = parse_input_kind(*w);
  if (!k) {
    args.error(k.error().message);
    return InputKind::Absorbance;
  }
  return *k;
}

// Any preprocessing option fixes the preprocessing (the others at their defaults: SG 11/2/1st
// derivative, SNV, trim 5) instead of searching the grid.
void nir_training_options(Args& args, TrainOptions& opt) {
  opt.input = nir_input_option(args);
  PreprocessParams p;
  bool fixed = false;
  auto fix_int = [&](const char* name, int& out) {
    if (auto w = args.value(name)) {
      fixed = true;
      if (auto v = to_integer(args, name, *w)) out = static_cast<int>(*v);
    }
  };
  fix_int("--window", p.savgol.window);
  fix_int("--polyorder", p.savgol.polyorder);
  fix_int("--deriv", p.savgol.deriv);
  fix_int("--trim", p.trim);
  if (args.flag("--no-savgol")) p.use_savgol = false, fixed = true;
  if (args.flag("--no-snv")) p.use_snv = false, fixed = true;
  if (fixed) opt.preprocessing = {p};
  int_option(args, "--components", opt.components);
  int_option(args, "--max-components", opt.max_components);
  int_option(args, "--folds", opt.folds);
  if (auto w = args.value("--alpha")) {
    if (auto a = to_number(args, "--alpha", *w)) {
      if (*a > 0 && *a < 1)
        opt.alphas = {*a};
      else
        args.error("--alpha: must be in (0, 1)");
    }
  }
}

NirTableShape NirTableShape::parse(Args& args) {
  NirTableShape s;
  if (auto w = args.values("--range", 2)) {
    auto lo = to_number(args, "--range", (*w)[0]), hi = to_number(args, "--range", (*w)[1]);
    if (lo && hi) s.range = {*lo, *hi};
  }
  if (auto w = args.values("--grid", 3)) {
    auto lo = to_number(args, "--grid", (*w)[0]), hi = to_number(args, "--grid", (*w)[1]);
    auto step = to_number(args, "--grid", (*w)[2]);
    if (lo && hi && step) s.grid = uniform_grid(*lo, *hi, *step);
    if (lo && hi && step && s.grid.size() < 2) args.error("--grid: needs LO < HI and STEP > 0");
  }
  return s;
}

Result<SpectraTable> NirTableShape::read(const std::string& path) const {
  auto t = read_spectra_csv(path);
  if (t && range) t = crop(*t, range->first, range->second);
  if (t && !grid.empty()) t = resample(*t, grid);
  return t;
}

int nir_report(const Error& e) {
  std::cerr << "roboclean nir: " << e.message << "\n";
  return kExitFailure;
}

}  // namespace roboclean::cli
