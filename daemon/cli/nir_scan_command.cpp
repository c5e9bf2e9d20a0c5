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
#include "nir_sensor/link/nirone_client.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/preprocess.hpp"
#include "nir_sensor/spectral/references.hpp"
#include "serial_link/fd_transport.hpp"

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

struct ScanOptions {
  bool json_out = false;
  bool raw_only = false;
  std::string tty;
  std::optional<std::string> white;  // a file, or "prompt"
  std::optional<std::string> model_path;
  NironeConfig sensor;
};

// Takes the options out of @p args; nullopt when they are wrong (the errors are in @p args).
std::optional<ScanOptions> parse_scan_options(Args& args) {
  ScanOptions o;
  o.json_out = args.flag("--json");
  o.raw_only = args.flag("--raw");
  auto tty = args.value("--tty");
  auto points_word = args.value("--points");
  o.white = args.value("--white");
  o.model_path = args.value("--model");
  if (!tty) args.error("missing --tty PATH");
  if (o.raw_only && (o.white || o.model_path)) args.error("--raw excludes --white and --model");
  if (!o.raw_only && !o.white) {
    args.error(
        "a calibrated scan needs --white FILE (a `nir scan --raw --json` of the white tile)"
        " or --white prompt; --raw prints uncalibrated values");
  }
  if (points_word) {
    if (auto p = to_integer(args, "--points", *points_word)) o.sensor.points = static_cast<int>(*p);
  }
  args.finish();
  if (!args.ok()) return std::nullopt;
  o.tty = *tty;
  return o;
}

Result<std::optional<AllergenModel>> load_model(const std::optional<std::string>& path) {
  if (!path) return std::optional<AllergenModel>();
  auto m = AllergenModel::load(*path);
  if (!m) return std::unexpected(m.error());
  return std::optional<AllergenModel>(std::move(*m));
}

// The emulator's Unix socket, or a real sensor's tty.
std::unique_ptr<Transport> open_transport(const std::string& path, const Clock& clock) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) {
    return std::make_unique<UnixSocketTransport>(path, clock);
  }
  return std::make_unique<TtyTransport>(path, clock);
}

// The white reference from its file, or scanned now between two prompts (the tile, then the
// sample under the sensor).
Result<Scan> white_reference(NironeClient& client, const std::string& white,
                             const SensorIdentity& id) {
  if (white != "prompt") return read_white_file(white, id, client.wavelengths());
  if (!prompt("Put the white reference tile under the sensor")) return fail(Errc::Io, "no answer");
  auto w = client.scan(true);
  if (!w) return fail(w.error().code, "white reference: " + w.error().message);
  if (!prompt("Now put the sample under the sensor")) return fail(Errc::Io, "no answer");
  return to_scan(*w);
}

// A sample scan made into reflectance and absorbance against the references, its quality
// checked and, with a model, classified.
struct Calibrated {
  Scan scan;
  Spectrum reflectance;
  Spectrum absorbance;
  std::expected<void, QualityFailure> quality;
  std::optional<Classification> classification;
};

Result<Calibrated> calibrate(const RawScan& sample, const RawScan& dark, Scan white,
                             const std::optional<AllergenModel>& model) {
  Scan s = to_scan(sample);
  ReferencePolicy policy;
  if (std::abs(s.temperature_c - white.temperature_c) > policy.max_temperature_drift_c) {
    return fail(Errc::Invalid,
                fmt::format("white reference at {:.1f} degC, sensor now at {:.1f} degC (more than "
                            "{:.1f} apart): take a new white reference",
                            white.temperature_c, s.temperature_c, policy.max_temperature_drift_c));
  }
  auto refs = make_references(to_scan(dark), std::move(white));
  if (!refs) return std::unexpected(refs.error());
  auto r = reflectance(s.raw, *refs);
  if (!r) return std::unexpected(r.error());
  Spectrum a = absorbance_from_reflectance(*r);
  auto quality = check_quality(s, *r, QualityLimits{});
  std::optional<Classification> cls;
  if (model && quality) {
    auto c = model->classify(a, InputKind::Absorbance);
    if (!c) return std::unexpected(c.error());
    cls = *c;
  }
  return Calibrated{std::move(s), std::move(*r), std::move(a), quality, cls};
}

void print_calibrated_json(const SensorIdentity& id, const RawScan& sample, const Calibrated& c,
                           const std::string& white_source, bool with_model) {
  json doc = {{"sensor", identity_json(id)},
              {"calibrated", true},
              {"white_reference", white_source},
              {"wavelengths_nm", c.scan.raw.wavelengths_nm},
              {"reflectance", c.reflectance.values},
              {"absorbance", c.absorbance.values},
              {"temperature_c", optional_json(sample.temperature_c)},
              {"quality", c.quality ? json("ok") : json(c.quality.error().message)}};
  if (with_model) {
    const auto& cls = c.classification;
    doc["classification"] = cls ? json{{"label", cls->unknown ? "unknown" : cls->label},
                                       {"nearest", cls->label},
                                       {"score", cls->score},
                                       {"distance", cls->distance},
                                       {"q_residual", cls->q_residual},
                                       {"unknown", cls->unknown}}
                                : json(nullptr);
  }
  std::cout << doc.dump() << "\n";
}

void print_calibrated_text(const SensorIdentity& id, const RawScan& sample, const Calibrated& c,
                           const std::string& white_source) {
  std::cout << fmt::format("# {} serial {} firmware {}, {}..{} nm\n", id.type, id.serial,
                           id.firmware, id.min_nm, id.max_nm);
  std::cout << fmt::format("# calibrated: dark (lamp off) now, white reference {}\n", white_source);
  if (sample.temperature_c) std::cout << fmt::format("# temperature {} C\n", *sample.temperature_c);
  std::cout << "# quality: " << (c.quality ? "ok" : c.quality.error().message) << "\n";
  if (const auto& cls = c.classification) {
    std::cout << fmt::format("# classification: {} score {:.3f} distance {:.2f}{}\n", cls->label,
                             cls->score, cls->distance,
                             cls->unknown ? " (beyond the class limits: unknown material)" : "");
  }
  std::cout << "nm,reflectance,absorbance\n";
  const Spectrum& a = c.absorbance;
  for (size_t i = 0; i < a.size(); ++i) {
    std::cout << fmt::format("{:.2f},{:.6f},{:.6f}\n", a.wavelengths_nm[i], c.reflectance.values[i],
                             a.values[i]);
  }
}

}  // namespace

int nir_scan(Args& args) {
  auto o = parse_scan_options(args);
  if (!o) return usage_error(args, kUsage);
  auto model = load_model(o->model_path);
  if (!model) return report(model.error().message);
  SystemClock clock;
  std::unique_ptr<Transport> transport = open_transport(o->tty, clock);
  NironeClient client(*transport, clock, o->sensor);
  if (auto c = client.connect(); !c) return report(c.error().message);
  const SensorIdentity id = *client.identity();

  std::optional<Scan> white;
  if (o->white) {
    auto w = white_reference(client, *o->white, id);
    if (!w) return report(w.error().message);
    white = std::move(*w);
  }
  auto sample = client.scan(true);
  if (!sample) return report(sample.error().message);
  auto dark = client.scan(false);
  if (!dark) return report(dark.error().message);
  if (o->raw_only) return print_raw(id, *sample, *dark, o->json_out);

  auto calibrated = calibrate(*sample, *dark, std::move(*white), *model);
  if (!calibrated) return report(calibrated.error().message);
  if (o->json_out) {
    print_calibrated_json(id, *sample, *calibrated, *o->white, model->has_value());
  } else {
    print_calibrated_text(id, *sample, *calibrated, *o->white);
  }
  return kExitOk;
}

}  // namespace roboclean::cli
