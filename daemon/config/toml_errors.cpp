#include "daemon/config/toml_errors.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "agents/factory_map.hpp"

namespace roboclean::config {

void ErrorList::add(const toml::source_region& where, std::string_view key,
                    std::string_view reason) {
  std::string file = where.path ? std::string(*where.path) : source_;
  if (where.begin.line == 0) {  // a key that is absent has no place of its own
    errors_.push_back(fmt::format("{}: {}: {}", file, key, reason));
    return;
  }
  errors_.push_back(
      fmt::format("{}:{}:{}: {}: {}", file, where.begin.line, where.begin.column, key, reason));
}

std::string ErrorList::joined() const {
  std::string out;
  for (const auto& e : errors_) {
    if (!out.empty()) out += '\n';
    out += e;
  }
  return out;
}

void ErrorList::append(const ErrorList& other) {
  errors_.insert(errors_.end(), other.errors_.begin(), other.errors_.end());
}

void reject_unknown_keys(const toml::table& table, std::initializer_list<std::string_view> known,
                         std::string_view prefix, ErrorList& errors) {
  for (const auto& [key, node] : table) {
    if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
      std::string full =
          prefix.empty() ? std::string(key.str()) : fmt::format("{}.{}", prefix, key.str());
      errors.add(key.source(), full, "unknown key");
    }
  }
}

namespace {
std::string key_path(std::string_view path, std::string_view key) {
  return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
}
}  // namespace

std::optional<int64_t> read_int(const toml::table& t, std::string_view key, std::string_view path,
                                ErrorList& errors, bool required) {
  const toml::node* node = t.get(key);
  if (node == nullptr) {
    if (required) errors.add(t.source(), key_path(path, key), "missing (an integer is required)");
    return std::nullopt;
  }
  // Type first: value<int64_t>() converts a float node, undefined beyond the int64 range.
  if (node->is_integer()) return *node->value<int64_t>();
  errors.add(*node, key_path(path, key), "must be an integer");
  return std::nullopt;
}

std::expected<Rect, std::string> rect_value(const toml::node& node) {
  const toml::array* r = node.as_array();
  if (r == nullptr || r->size() != 4 ||
      !std::all_of(r->begin(), r->end(), [](const toml::node& n) { return n.is_integer(); })) {
    return std::unexpected("must be four integers [X, Y, X1, Y1]");
  }
  int32_t v[4];
  for (size_t k = 0; k < 4; ++k) {
    int64_t x = *(*r)[k].value<int64_t>();
    if (x < 0 || x > kMaxMapSide) {
      return std::unexpected(
          fmt::format("{} is out of range: coordinates are 0..{}", x, kMaxMapSide));
    }
    v[k] = int32_t(x);
  }
  Rect rect{v[0], v[1], v[2], v[3]};
  if (rect.area() == 0) return std::unexpected("empty: X1 must exceed X and Y1 must exceed Y");
  return rect;
}

std::optional<std::string> read_string(const toml::table& t, std::string_view key,
                                       std::string_view path, ErrorList& errors, bool required) {
  const toml::node* node = t.get(key);
  if (node == nullptr) {
    if (required) errors.add(t.source(), key_path(path, key), "missing (a string is required)");
    return std::nullopt;
  }
  if (auto v = node->value<std::string>(); v && node->is_string()) return *v;
  errors.add(*node, key_path(path, key), "must be a string");
  return std::nullopt;
}

Result<toml::table> parse_toml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return fail(Errc::Invalid, fmt::format("{}:{}:{}: {}", source, e.source().begin.line,
                                           e.source().begin.column, e.description()));
  }
}

}  // namespace roboclean::config
