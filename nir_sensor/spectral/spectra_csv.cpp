#include "nir_sensor/spectral/spectra_csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "base/text.hpp"

namespace roboclean::nir {

namespace {

struct Field {
  std::string text;
  int column = 1;  // 1-based character column where the field starts
};

// Splits one CSV line; a quoted field may contain commas and doubled quotes.
Result<std::vector<Field>> split_line(std::string_view line, const std::string& where) {
  std::vector<Field> out;
  size_t i = 0;
  while (true) {
    Field f;
    f.column = static_cast<int>(i) + 1;
    if (i < line.size() && line[i] == '"') {
      ++i;
      while (true) {
        if (i >= line.size()) {
          return fail(Errc::Invalid,
                      fmt::format("{}:{}: unterminated quoted field", where, f.column));
        }
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            f.text += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        f.text += line[i++];
      }
      if (i < line.size() && line[i] != ',') {
        return fail(Errc::Invalid, fmt::format("{}:{}: text after a closing quote", where, i + 1));
      }
    } else {
      size_t end = line.find(',', i);
      if (end == std::string_view::npos) end = line.size();
      f.text = std::string(line.substr(i, end - i));
      i = end;
    }
    out.push_back(std::move(f));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return out;
}

bool to_double(std::string_view s, double& out) {
  s = trim_blanks(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc{} && end == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

Spectrum SpectraTable::spectrum(Eigen::Index row) const {
  Spectrum s{wavelengths_nm, std::vector<double>(wavelengths_nm.size())};
  for (size_t j = 0; j < s.values.size(); ++j)
    s.values[j] = values(row, static_cast<Eigen::Index>(j));
  return s;
}

bool SpectraTable::all_labelled() const {
  for (const auto& l : labels) {
    if (l.empty()) return false;
  }
  return !labels.empty();
}

Result<SpectraTable> parse_spectra_csv(std::string_view text, const std::string& path) {
  SpectraTable t;
  std::vector<std::vector<double>> rows;
  int line_no = 0;
  bool have_header = false;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim_blanks(line).empty()) continue;
    std::string where = fmt::format("{}:{}", path, line_no);
    auto fields = split_line(line, where);
    if (!fields) return std::unexpected(fields.error());
    if (!have_header) {
      have_header = true;
      if (trim_blanks((*fields)[0].text) != "label") {
        return fail(Errc::Invalid, fmt::format("{}:1: header must start with 'label', found '{}'",
                                               where, (*fields)[0].text));
      }
      for (size_t j = 1; j < fields->size(); ++j) {
        const Field& f = (*fields)[j];
        std::string_view w = trim_blanks(f.text);
        if (w.ends_with("nm")) w = trim_blanks(w.substr(0, w.size() - 2));
        double nm = 0;
        if (!to_double(w, nm)) {
          return fail(Errc::Invalid, fmt::format("{}:{}: header '{}' is not a wavelength in nm",
                                                 where, f.column, f.text));
        }
        if (!t.wavelengths_nm.empty() && !(nm > t.wavelengths_nm.back())) {
          return fail(Errc::Invalid,
                      fmt::format("{}:{}: wavelength {} nm does not increase (after {} nm)", where,
                                  f.column, nm, t.wavelengths_nm.back()));
        }
        t.wavelengths_nm.push_back(nm);
      }
      if (t.wavelengths_nm.size() < 2) {
        return fail(Errc::Invalid, fmt::format("{}:1: fewer than 2 wavelength columns", where));
      }
      continue;
    }
    if (fields->size() != t.wavelengths_nm.size() + 1) {
      return fail(Errc::Invalid, fmt::format("{}:1: {} values but the header has {} wavelengths",
                                             where, fields->size() - 1, t.wavelengths_nm.size()));
    }
    std::vector<double> row(t.wavelengths_nm.size());
    for (size_t j = 1; j < fields->size(); ++j) {
      const Field& f = (*fields)[j];
      if (!to_double(f.text, row[j - 1])) {
        return fail(Errc::Invalid, fmt::format("{}:{}: '{}' is not a number ({} nm)", where,
                                               f.column, f.text, t.wavelengths_nm[j - 1]));
      }
    }
    t.labels.emplace_back(trim_blanks((*fields)[0].text));
    t.lines.push_back(line_no);
    rows.push_back(std::move(row));
  }
  if (!have_header) return fail(Errc::Invalid, path + ":1:1: empty file (no header)");
  if (rows.empty()) return fail(Errc::Invalid, fmt::format("{}:{}:1: no spectra", path, line_no));
  t.values.resize(static_cast<Eigen::Index>(rows.size()),
                  static_cast<Eigen::Index>(t.wavelengths_nm.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows[i].size(); ++j) {
      t.values(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
    }
  }
  return t;
}

Result<SpectraTable> read_spectra_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::Io, path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_spectra_csv(ss.str(), path);
}

Result<SpectraTable> crop(const SpectraTable& table, double lo_nm, double hi_nm) {
  SpectraTable out = table;
  std::vector<Eigen::Index> keep;
  out.wavelengths_nm.clear();
  for (size_t j = 0; j < table.wavelengths_nm.size(); ++j) {
    if (table.wavelengths_nm[j] >= lo_nm && table.wavelengths_nm[j] <= hi_nm) {
      keep.push_back(static_cast<Eigen::Index>(j));
      out.wavelengths_nm.push_back(table.wavelengths_nm[j]);
    }
  }
  if (keep.size() < 2) {
    return fail(Errc::Invalid, fmt::format("fewer than 2 wavelengths in {}-{} nm", lo_nm, hi_nm));
  }
  out.values = table.values(Eigen::all, keep);
  return out;
}

Result<SpectraTable> resample(const SpectraTable& table, const std::vector<double>& grid) {
  SpectraTable out = table;
  out.wavelengths_nm = grid;
  out.values.resize(table.rows(), static_cast<Eigen::Index>(grid.size()));
  for (Eigen::Index i = 0; i < table.rows(); ++i) {
    auto s = resample(table.spectrum(i), grid);
    if (!s)
      return fail(s.error().code, fmt::format("line {}: {}", table.lines[static_cast<size_t>(i)],
                                              s.error().message));
    for (size_t j = 0; j < grid.size(); ++j)
      out.values(i, static_cast<Eigen::Index>(j)) = s->values[j];
  }
  return out;
}

std::string format_spectra_csv(const SpectraTable& table) {
  std::string out = "label";
  for (double w : table.wavelengths_nm)
    out += fmt::format(",{}", w);
  out += '\n';
  for (Eigen::Index i = 0; i < table.rows(); ++i) {
    const std::string& label = table.labels[static_cast<size_t>(i)];
    if (label.find_first_of(",\"") == std::string::npos) {
      out += label;
    } else {
      out += '"';
      for (char c : label)
        out += c == '"' ? std::string("\"\"") : std::string(1, c);
      out += '"';
    }
    for (Eigen::Index j = 0; j < table.values.cols(); ++j)
      out += fmt::format(",{}", table.values(i, j));
    out += '\n';
  }
  return out;
}

}  // namespace roboclean::nir
