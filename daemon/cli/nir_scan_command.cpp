// roboclean nir scan --tty PATH [--json] [--points N] [--raw]
//                    [--white FILE | --white prompt] [--model FILE]
//
// Calibrated by default: a dark reference (lamp off) taken now, a white reference (PTFE tile)
// either from FILE (the --raw --json output of a scan taken with the tile under this sensor) or
// taken now after a prompt, then R = (S - D) / (W - D), A = log10(1/R) and the quality gates;
// --model also classifies it. --raw prints the raw detector values and a dark scan only.
#include <fmt/format.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "base/clock.hpp"
#include "daemon/cli/commands.hpp"
#include "nir_sensor/link/fd_transport.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/preprocess.hpp"
#include "nir_sensor/spectral/references.hpp"

namespace roboclean::cli {
namespace {

using namespace roboclean::nir;
using nlohmann::json;

constexpr const char* kUsage =
    "usage: roboclean nir scan --tty PATH [--json] [--points N] [--raw]\n"
    "           [--white FILE | --white prompt] [--model FILE]";

int report(const std::string& message) {
  std::cerr << "roboclean nir: " << message << "\n";
  return kExitFailure;
}

json identity_json(const SensorIdentity& id) {
  return {{"type", id.type},
          {"serial", id.serial},
          {"firmware", id.firmware},
          {"min_nm", id.min_nm},
          {"max_nm", id.max_nm}};
}

json optional_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

Scan to_scan(const RawScan& raw) {
  Scan s;
  s.raw = {raw.wavelengths_nm, {raw.values.begin(), raw.values.end()}};
  s.taken_at = raw.time;
  s.temperature_c = raw.temperature_c.value_or(std::nan(""));
  return s;
}

// A white reference saved by `nir scan --raw --json` with the tile under the sensor.
Result<Scan> read_white_file(const std::string& path, const SensorIdentity& id,
                             const std::vector<double>& grid) {
  std::ifstream in(path);
  if (!in) return fail(Errc::NotFound, path + ": cannot open");
  json doc = json::parse(in, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    return fail(Errc::Invalid, path + ": not a JSON document (expected `nir scan --raw --json`)");
  }
  auto field = [&](const char* key) -> const json* {
    auto it = doc.find(key);
    return it == doc.end() ? nullptr : &*it;
  };
  const json* raw = field("raw");
  const json* nm = field("wavelengths_nm");
  if (!raw || !nm || !raw->is_array() || !nm->is_array() || raw->size() != nm->size()) {
    return fail(Errc::Invalid, path + ": needs equally long 'wavelengths_nm' and 'raw' arrays");
  }
  Scan s;
  for (size_t i = 0; i < raw->size(); ++i) {
    if (!(*raw)[i].is_number() || !(*nm)[i].is_number()) {
      return fail(Errc::Invalid, fmt::format("{}: raw[{}]: not a number", path, i));
    }
    s.raw.values.push_back((*raw)[i].get<double>());
    s.raw.wavelengths_nm.push_back((*nm)[i].get<double>());
  }
  if (s.raw.wavelengths_nm != grid) {
    return fail(Errc::Invalid, fmt::format("{}: its wavelength grid ({} points) is not this "
                                           "scan's ({} points); use the same --points",
                                           path, s.raw.size(), grid.size()));
  }
  const json* temp = field("temperature_c");
  s.temperature_c = temp && temp->is_number() ? temp->get<double>() : std::nan("");
  const json* sensor = field("sensor");
  if (sensor && sensor->is_object() && sensor->contains("serial") &&
      (*sensor)["serial"] != id.serial) {
    return fail(Errc::Invalid, fmt::format("{}: taken on sensor {}, this is {}", path,
                                           (*sensor)["serial"].dump(), id.serial));
  }
  return s;
}

bool prompt(const std::string& what) {
  std::cerr << what << ", then press Enter: " << std::flush;
  std::string line;
  return static_cast<bool>(std::getline(std::cin, line));
}

int print_raw(const SensorIdentity& id, const RawScan& sample, const RawScan& dark, bool json_out) {
  const char* note = "raw detector values, not calibrated";
  if (json_out) {
    json doc = {{"sensor", identity_json(id)},
                {"calibrated", false},
                {"note", note},
                {"time_ms", sample.time.time_since_epoch().count()},
                {"wavelengths_nm", sample.wavelengths_nm},
                {"raw", sample.values},
                {"dark", dark.values},
                {"temperature_c", optional_json(sample.temperature_c)}};
    std::cout << doc.dump() << "\n";
    return kExitOk;
  }
  std::cout << fmt::format("# {} serial {} firmware {}, {}..{} nm\n# {}\n", id.type, id.serial,
                           id.firmware, id.min_nm, id.max_nm, note);
  if (sample.temperature_c) std::cout << fmt::format("# temperature {} C\n", *sample.temperature_c);
  std::cout << "nm,raw,dark\n";
  for (size_t i = 0; i < sample.values.size(); ++i) {
    std::cout << fmt::format("{:.2f},{:.6f},{:.6f}\n", sample.wavelengths_nm[i], sample.values[i],
                             dark.values[i]);
  }
  return kExitOk;
}

}  // namespace

int nir_scan(Args& args) {
  bool json_out = args.flag("--json");
  bool raw_only = args.flag("--raw");
  auto tty = args.value("--tty");
  auto points_word = args.value("--points");
  auto white_arg = args.value("--white");
  auto model_path = args.value("--model");
  if (!tty) args.error("missing --tty PATH");
  if (raw_only && (white_arg || model_path)) args.error("--raw excludes --white and --model");
  if (!raw_only && !white_arg) {
    args.error(
        "a calibrated scan needs --white FILE (a `nir scan --raw --json` of the white tile)"
        " or --white prompt; --raw prints uncalibrated values");
  }
  NironeConfig config;
  if (points_word) {
    if (auto p = to_integer(args, "--points", *points_word)) config.points = static_cast<int>(*p);
  }
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);

  std::optional<AllergenModel> model;
  if (model_path) {
    auto m = AllergenModel::load(*model_path);
    if (!m) return report(m.error().message);
    model = std::move(*m);
  }
  SystemClock clock;
  struct stat st {};
  std::unique_ptr<Transport> transport;
  if (::stat(tty->c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) {
    transport = std::make_unique<UnixSocketTransport>(*tty, clock);
  } else {
    transport = std::make_unique<TtyTransport>(*tty, clock);
  }
  NironeClient client(*transport, clock, config);
  if (auto c = client.connect(); !c) return report(c.error().message);
  const SensorIdentity id = *client.identity();

  std::optional<Scan> white;
  std::string white_source = white_arg.value_or("");
  if (white_arg && *white_arg == "prompt") {
    if (!prompt("Put the white reference tile under the sensor")) return report("no answer");
    auto w = client.scan(true);
    if (!w) return report("white reference: " + w.error().message);
    white = to_scan(*w);
    if (!prompt("Now put the sample under the sensor")) return report("no answer");
  } else if (white_arg) {
    auto w = read_white_file(*white_arg, id, client.wavelengths());
    if (!w) return report(w.error().message);
    white = std::move(*w);
  }
  auto sample = client.scan(true);
  if (!sample) return report(sample.error().message);
  auto dark = client.scan(false);
  if (!dark) return report(dark.error().message);
  if (raw_only) return print_raw(id, *sample, *dark, json_out);

  Scan s = to_scan(*sample);
  ReferencePolicy policy;
  if (std::abs(s.temperature_c - white->temperature_c) > policy.max_temperature_drift_c) {
    return report(
        fmt::format("white reference at {:.1f} degC, sensor now at {:.1f} degC (more than "
                    "{:.1f} apart): take a new white reference",
                    white->temperature_c, s.temperature_c, policy.max_temperature_drift_c));
  }
  auto refs = make_references(to_scan(*dark), std::move(*white));
  if (!refs) return report(refs.error().message);
  auto r = reflectance(s.raw, *refs);
  if (!r) return report(r.error().message);
  Spectrum a = absorbance_from_reflectance(*r);
  auto quality = check_quality(s, *r, QualityLimits{});
  std::optional<Classification> cls;
  if (model && quality) {
    auto c = model->classify(a, InputKind::Absorbance);
    if (!c) return report(c.error().message);
    cls = *c;
  }

  if (json_out) {
    json doc = {{"sensor", identity_json(id)},
                {"calibrated", true},
                {"white_reference", white_source},
                {"wavelengths_nm", s.raw.wavelengths_nm},
                {"reflectance", r->values},
                {"absorbance", a.values},
                {"temperature_c", optional_json(sample->temperature_c)},
                {"quality", quality ? json("ok") : json(quality.error().message)}};
    if (model) {
      doc["classification"] = cls ? json{{"label", cls->unknown ? "unknown" : cls->label},
                                         {"nearest", cls->label},
                                         {"score", cls->score},
                                         {"distance", cls->distance},
                                         {"q_residual", cls->q_residual},
                                         {"unknown", cls->unknown}}
                                  : json(nullptr);
    }
    std::cout << doc.dump() << "\n";
    return kExitOk;
  }
  std::cout << fmt::format("# {} serial {} firmware {}, {}..{} nm\n", id.type, id.serial,
                           id.firmware, id.min_nm, id.max_nm);
  std::cout << fmt::format("# calibrated: dark (lamp off) now, white reference {}\n", white_source);
  if (sample->temperature_c)
    std::cout << fmt::format("# temperature {} C\n", *sample->temperature_c);
  std::cout << "# quality: " << (quality ? "ok" : quality.error().message) << "\n";
  if (cls) {
    std::cout << fmt::format("# classification: {} score {:.3f} distance {:.2f}{}\n", cls->label,
                             cls->score, cls->distance,
                             cls->unknown ? " (beyond the class limits: unknown material)" : "");
  }
  std::cout << "nm,reflectance,absorbance\n";
  for (size_t i = 0; i < a.size(); ++i) {
    std::cout << fmt::format("{:.2f},{:.6f},{:.6f}\n", a.wavelengths_nm[i], r->values[i],
                             a.values[i]);
  }
  return kExitOk;
}

}  // namespace roboclean::cli
