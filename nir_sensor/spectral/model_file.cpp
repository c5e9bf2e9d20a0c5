// The model file: versioned JSON with the preprocessing, the wavelength grid and the matrices.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nir_sensor/spectral/allergen_model.hpp"

namespace roboclean::nir {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "roboclean-nir-model";

json to_json_vector(const Eigen::VectorXd& v) {
  return json(std::vector<double>(v.begin(), v.end()));
}

json to_json_rows(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    rows.push_back(to_json_vector(m.row(i).transpose()));
  return rows;
}

// Reads fields with errors that name the file and the field.
struct Reader {
  const std::string& path;

  Error bad(const std::string& field, const std::string& why) const {
    return Error{Errc::Invalid, fmt::format("{}: {}: {}", path, field, why)};
  }
  Result<const json*> member(const json& obj, const std::string& field, const char* key) const {
    if (!obj.is_object() || !obj.contains(key)) return std::unexpected(bad(field, "missing"));
    return &obj.at(key);
  }
  Result<double> number(const json& j, const std::string& field) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) {
      return std::unexpected(bad(field, "expected a finite number"));
    }
    return j.get<double>();
  }
  Result<int> integer(const json& j, const std::string& field) const {
    if (!j.is_number_integer()) return std::unexpected(bad(field, "expected an integer"));
    return j.get<int>();
  }
  Result<Eigen::VectorXd> vector(const json& j, const std::string& field, Eigen::Index size) const {
    if (!j.is_array()) return std::unexpected(bad(field, "expected an array of numbers"));
    if (size >= 0 && static_cast<Eigen::Index>(j.size()) != size) {
      return std::unexpected(
          bad(field, fmt::format("expected {} numbers, found {}", size, j.size())));
    }
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (size_t i = 0; i < j.size(); ++i) {
      auto x = number(j[i], fmt::format("{}[{}]", field, i));
      if (!x) return std::unexpected(x.error());
      v(static_cast<Eigen::Index>(i)) = *x;
    }
    return v;
  }
  Result<double> number_at(const json& obj, const std::string& field, const char* key) const {
    auto j = member(obj, field, key);
    if (!j) return std::unexpected(j.error());
    return number(**j, field);
  }
  Result<int> integer_at(const json& obj, const std::string& field, const char* key) const {
    auto j = member(obj, field, key);
    if (!j) return std::unexpected(j.error());
    return integer(**j, field);
  }
  Result<Eigen::MatrixXd> rows(const json& j, const std::string& field, Eigen::Index rows,
                               Eigen::Index cols) const {
    if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != rows) {
      return std::unexpected(bad(field, fmt::format("expected {} rows", rows)));
    }
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      auto v = vector(j[static_cast<size_t>(i)], fmt::format("{}[{}]", field, i), cols);
      if (!v) return std::unexpected(v.error());
      m.row(i) = v->transpose();
    }
    return m;
  }
};

#define TRY_ASSIGN(var, expr)                            \
  auto var##_r = (expr);                                 \
  if (!var##_r) return std::unexpected(var##_r.error()); \
  auto var = std::move(*var##_r)

Result<json> parse_json(std::string_view text, const std::string& path) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    size_t at = std::min(e.byte, text.size());
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < at; ++i) {
      if (text[i] == '\n')
        ++line, col = 1;
      else
        ++col;
    }
    return fail(Errc::Invalid, fmt::format("{}:{}:{}: not valid JSON", path, line, col));
  } catch (const json::exception& e) {
    // A number too large for a double ("1e999999"): nlohmann names it, with no position.
    return fail(Errc::Invalid, fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
}

// The format tag, a version this build reads (returned), and absorbance input.
Result<int> check_header(const Reader& r, const json& j) {
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat) {
    return fail(Errc::Invalid,
                r.path + ": not a RoboClean NIR model (\"format\" is not \"" + kFormat + "\")");
  }
  TRY_ASSIGN(version, r.integer_at(j, "version", "version"));
  if (version != 1 && version != kModelVersion) {
    return fail(Errc::Unsupported,
                fmt::format("{}: model version {} is not supported (this build reads versions 1 "
                            "to {}); retrain it with `roboclean nir train`",
                            r.path, version, kModelVersion));
  }
  if (!j.contains("input") || j["input"] != "absorbance") {
    return std::unexpected(r.bad("input", "must be \"absorbance\""));
  }
  return version;
}

Result<std::vector<double>> read_grid(const Reader& r, const json& j) {
  TRY_ASSIGN(grid_j, r.member(j, "wavelengths_nm", "wavelengths_nm"));
  TRY_ASSIGN(grid, r.vector(*grid_j, "wavelengths_nm", -1));
  std::vector<double> out(grid.begin(), grid.end());
  if (auto ok = validate(Spectrum{out, out}, "wavelengths_nm"); !ok) {
    return fail(Errc::Invalid, r.path + ": " + ok.error().message);
  }
  return out;
}

Result<SavgolParams> read_savgol(const Reader& r, const json& sg) {
  // Every field's presence first, then the types: the order of errors the format always had.
  const std::string f = "preprocessing.savgol.";
  TRY_ASSIGN(w, r.member(sg, f + "window", "window"));
  TRY_ASSIGN(o, r.member(sg, f + "polyorder", "polyorder"));
  TRY_ASSIGN(d, r.member(sg, f + "deriv", "deriv"));
  TRY_ASSIGN(h, r.member(sg, f + "delta_nm", "delta_nm"));
  TRY_ASSIGN(wv, r.integer(*w, f + "window"));
  TRY_ASSIGN(ov, r.integer(*o, f + "polyorder"));
  TRY_ASSIGN(dv, r.integer(*d, f + "deriv"));
  TRY_ASSIGN(hv, r.number(*h, f + "delta_nm"));
  return SavgolParams{wv, ov, dv, hv};
}

Result<PreprocessParams> read_preprocessing(const Reader& r, const json& j) {
  TRY_ASSIGN(pre_j, r.member(j, "preprocessing", "preprocessing"));
  PreprocessParams p;
  TRY_ASSIGN(sg_j, r.member(*pre_j, "preprocessing.savgol", "savgol"));
  p.use_savgol = !sg_j->is_null();
  if (p.use_savgol) {
    TRY_ASSIGN(sg, read_savgol(r, *sg_j));
    p.savgol = sg;
  }
  TRY_ASSIGN(snv_j, r.member(*pre_j, "preprocessing.snv", "snv"));
  if (!snv_j->is_boolean())
    return std::unexpected(r.bad("preprocessing.snv", "expected true/false"));
  p.use_snv = snv_j->get<bool>();
  TRY_ASSIGN(trim, r.integer_at(*pre_j, "preprocessing.trim", "trim"));
  p.trim = trim;
  return p;
}

// Mean, PCA loadings and LDA whitening of a model whose preprocessing yields @p dims values;
// the centroids come with the classes.
Result<PcaLda> read_projection(const Reader& r, const json& j, Eigen::Index dims) {
  PcaLda core;
  TRY_ASSIGN(mean_j, r.member(j, "mean_centring", "mean_centring"));
  TRY_ASSIGN(mean, r.vector(*mean_j, "mean_centring", dims));
  core.mean = mean;
  TRY_ASSIGN(load_j, r.member(j, "pca_loadings", "pca_loadings"));
  if (!load_j->is_array() || load_j->empty()) {
    return std::unexpected(r.bad("pca_loadings", "expected a non-empty array of components"));
  }
  const auto k = static_cast<Eigen::Index>(load_j->size());
  TRY_ASSIGN(loadings, r.rows(*load_j, "pca_loadings", k, dims));
  core.loadings = loadings.transpose();
  TRY_ASSIGN(white_j, r.member(j, "lda_whitening", "lda_whitening"));
  TRY_ASSIGN(white, r.rows(*white_j, "lda_whitening", k, k));
  core.whitening = white;
  return core;
}

struct ClassEntry {
  ClassInfo info;
  Eigen::VectorXd centroid;
};

// Version 1 limits: a distance and a Q quantile.
Result<void> read_quantile_limits(const Reader& r, const json& cj, const std::string& f,
                                  ClassInfo& info) {
  TRY_ASSIGN(dl, r.number_at(cj, f + "distance_limit", "distance_limit"));
  TRY_ASSIGN(ql, r.number_at(cj, f + "q_limit", "q_limit"));
  info.distance_limit = dl;
  info.q_limit = ql;
  return {};
}

// Version 2 limits: the scales of the combined statistic and its limit, all positive.
Result<void> read_combined_limits(const Reader& r, const json& cj, const std::string& f,
                                  ClassInfo& info) {
  for (auto [key, out] :
       {std::pair{"distance_scale", &info.distance_scale}, std::pair{"q_scale", &info.q_scale},
        std::pair{"q_dof", &info.q_dof}, std::pair{"limit", &info.limit}}) {
    TRY_ASSIGN(v, r.number_at(cj, f + key, key));
    if (!(v > 0)) return std::unexpected(r.bad(f + key, "must be positive"));
    *out = v;
  }
  return {};
}

Result<ClassEntry> read_class(const Reader& r, const json& cj, size_t c, Eigen::Index k,
                              int version) {
  const std::string f = fmt::format("classes[{}].", c);
  ClassEntry out;
  TRY_ASSIGN(label_j, r.member(cj, f + "label", "label"));
  if (!label_j->is_string() || label_j->get<std::string>().empty()) {
    return std::unexpected(r.bad(f + "label", "expected a non-empty string"));
  }
  out.info.label = label_j->get<std::string>();
  auto limits = version == 1 ? read_quantile_limits(r, cj, f, out.info)
                             : read_combined_limits(r, cj, f, out.info);
  if (!limits) return std::unexpected(limits.error());
  TRY_ASSIGN(cen_j, r.member(cj, f + "centroid", "centroid"));
  TRY_ASSIGN(cen, r.vector(*cen_j, f + "centroid", k));
  if (cj.contains("training_rows") && cj["training_rows"].is_number_integer()) {
    out.info.training_rows = cj["training_rows"].get<int>();
  }
  out.centroid = std::move(cen);
  return out;
}

// The classes, their centroids written into @p core.
Result<std::vector<ClassInfo>> read_classes(const Reader& r, const json& j, PcaLda& core,
                                            int version) {
  TRY_ASSIGN(classes_j, r.member(j, "classes", "classes"));
  if (!classes_j->is_array() || classes_j->size() < 2) {
    return std::unexpected(r.bad("classes", "expected an array of at least 2 classes"));
  }
  const Eigen::Index k = core.components();
  core.centroids.resize(static_cast<Eigen::Index>(classes_j->size()), k);
  std::vector<ClassInfo> classes;
  for (size_t c = 0; c < classes_j->size(); ++c) {
    TRY_ASSIGN(entry, read_class(r, (*classes_j)[c], c, k, version));
    core.centroids.row(static_cast<Eigen::Index>(c)) = entry.centroid.transpose();
    classes.push_back(std::move(entry.info));
  }
  return classes;
}

// The training summary is informational: whatever of it is missing or malformed is left out.
TrainReport read_report(const json& j, int components) {
  TrainReport rep;
  rep.components = components;
  if (j.contains("rejection") && j["rejection"].is_object() &&
      j["rejection"].value("alpha", json()).is_number()) {
    rep.alpha = j["rejection"]["alpha"].get<double>();
  }
  if (j.contains("training") && j["training"].is_object()) {
    const json& t = j["training"];
    auto num = [&](const char* key, double& out) {
      if (t.contains(key) && t[key].is_number()) out = t[key].get<double>();
    };
    num("known_accepted", rep.chosen.known_accepted);
    num("open_set_refused", rep.chosen.open_set_refused);
    num("criterion", rep.chosen.criterion);
    num("cv_accuracy", rep.chosen_cv_accuracy);
    if (t.contains("folds") && t["folds"].is_number_integer()) rep.folds = t["folds"].get<int>();
    if (t.contains("limits_from") && t["limits_from"].is_string()) {
      rep.limits_from = t["limits_from"].get<std::string>();
    }
    if (t.contains("cv_accuracy_by_components") && t["cv_accuracy_by_components"].is_array()) {
      for (const auto& v : t["cv_accuracy_by_components"]) {
        if (v.is_number()) rep.cv_accuracy.push_back(v.get<double>());
      }
    }
  }
  return rep;
}

}  // namespace

std::string AllergenModel::to_json() const {
  const PreprocessParams& p = pre_->params();
  json j;
  j["format"] = kFormat;
  j["version"] = rejection_ == Rejection::Quantile ? 1 : kModelVersion;
  j["input"] = "absorbance";
  j["wavelengths_nm"] = grid_;
  json pre;
  if (p.use_savgol) {
    pre["savgol"] = {{"window", p.savgol.window},
                     {"polyorder", p.savgol.polyorder},
                     {"deriv", p.savgol.deriv},
                     {"delta_nm", p.savgol.delta}};
  } else {
    pre["savgol"] = nullptr;
  }
  pre["snv"] = p.use_snv;
  pre["trim"] = p.trim;
  j["preprocessing"] = pre;
  j["mean_centring"] = to_json_vector(core_.mean);
  j["pca_loadings"] = to_json_rows(core_.loadings.transpose());
  j["lda_whitening"] = to_json_rows(core_.whitening);
  if (rejection_ == Rejection::Combined) {
    j["rejection"] = {{"method", "combined-chi-square"}, {"alpha", report_.alpha}};
  }
  json classes = json::array();
  for (size_t c = 0; c < classes_.size(); ++c) {
    const ClassInfo& ci = classes_[c];
    json cj = {{"label", ci.label}, {"training_rows", ci.training_rows}};
    if (rejection_ == Rejection::Quantile) {
      cj["distance_limit"] = ci.distance_limit;
      cj["q_limit"] = ci.q_limit;
    } else {
      cj["distance_scale"] = ci.distance_scale;
      cj["q_scale"] = ci.q_scale;
      cj["q_dof"] = ci.q_dof;
      cj["limit"] = ci.limit;
    }
    cj["centroid"] = to_json_vector(core_.centroids.row(static_cast<Eigen::Index>(c)).transpose());
    classes.push_back(std::move(cj));
  }
  j["classes"] = classes;
  j["training"] = {{"components", report_.components},
                   {"cv_accuracy_by_components", report_.cv_accuracy},
                   {"limits_from", report_.limits_from}};
  if (rejection_ == Rejection::Combined) {
    j["training"]["selection"] = "cross-validation on the training set (model_selection.hpp)";
    j["training"]["folds"] = report_.folds;
    j["training"]["cv_accuracy"] = report_.chosen_cv_accuracy;
    j["training"]["known_accepted"] = report_.chosen.known_accepted;
    j["training"]["open_set_refused"] = report_.chosen.open_set_refused;
    j["training"]["criterion"] = report_.chosen.criterion;
  }
  return j.dump(1) + "\n";
}

Result<AllergenModel> AllergenModel::from_json(std::string_view text, const std::string& path) {
  TRY_ASSIGN(j, parse_json(text, path));
  const Reader r{path};
  TRY_ASSIGN(version, check_header(r, j));
  AllergenModel m;
  m.rejection_ = version == 1 ? Rejection::Quantile : Rejection::Combined;
  TRY_ASSIGN(grid, read_grid(r, j));
  m.grid_ = std::move(grid);
  TRY_ASSIGN(p, read_preprocessing(r, j));
  auto pre = Preprocessor::make(p, static_cast<Eigen::Index>(m.grid_.size()));
  if (!pre) return fail(Errc::Invalid, path + ": preprocessing: " + pre.error().message);
  m.pre_ = std::move(*pre);
  TRY_ASSIGN(core, read_projection(r, j, m.pre_->output_size()));
  m.core_ = std::move(core);
  TRY_ASSIGN(classes, read_classes(r, j, m.core_, version));
  m.classes_ = std::move(classes);
  m.report_ = read_report(j, m.core_.components());
  return m;
}

Result<AllergenModel> AllergenModel::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::Io, path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return from_json(ss.str(), path);
}

Result<void> AllergenModel::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return fail(Errc::Io, path + ": cannot write");
  out << to_json();
  out.close();
  if (!out) return fail(Errc::Io, path + ": write failed");
  return {};
}

}  // namespace roboclean::nir
