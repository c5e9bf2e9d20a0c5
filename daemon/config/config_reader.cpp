#include "daemon/config/config_reader.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>

namespace roboclean::config {

std::string Section::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
}

const toml::node* Section::find(std::string_view key) {
  if (table_ == nullptr) return nullptr;
  read_.emplace(key);
  return table_->get(key);
}

const toml::node* Section::node(std::string_view key) {
  return find(key);
}

void Section::error(std::string_view key, std::string_view reason) {
  const toml::node* n = table_ != nullptr ? table_->get(key) : nullptr;
  if (n != nullptr) {
    errors_.add(*n, key_path(key), reason);
  } else if (table_ != nullptr) {
    errors_.add(*table_, key_path(key), reason);
  } else {
    errors_.add(toml::source_region{}, key_path(key), reason);
  }
}

void Section::error_at(const toml::node& node, std::string_view key, std::string_view reason) {
  errors_.add(node, key_path(key), reason);
}

std::optional<std::string> Section::string(std::string_view key) {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_string()) {
    error(key, "must be a string");
    return std::nullopt;
  }
  return *n->value<std::string>();
}

std::optional<std::string> Section::choice(std::string_view key,
                                           std::span<const std::string_view> choices) {
  auto s = string(key);
  if (!s) return std::nullopt;
  for (auto c : choices) {
    if (c == *s) return s;
  }
  std::string list;
  for (auto c : choices)
    list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", c);
  error(key, fmt::format("\"{}\" is not one of {}", *s, list));
  return std::nullopt;
}

std::optional<int64_t> Section::integer(std::string_view key, int64_t min, int64_t max) {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_integer()) {
    error(key, "must be an integer");
    return std::nullopt;
  }
  int64_t v = *n->value<int64_t>();
  if (v < min || v > max) {
    error(key, fmt::format("{} is out of range [{}, {}]", v, min, max));
    return std::nullopt;
  }
  return v;
}

std::optional<double> Section::number(std::string_view key, double min, double max) {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_number()) {
    error(key, "must be a number");
    return std::nullopt;
  }
  double v = *n->value<double>();
  if (!std::isfinite(v) || v < min || v > max) {
    error(key, fmt::format("{} is out of range [{}, {}]", v, min, max));
    return std::nullopt;
  }
  return v;
}

std::optional<bool> Section::boolean(std::string_view key) {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_boolean()) {
    error(key, "must be true or false");
    return std::nullopt;
  }
  return *n->value<bool>();
}

std::optional<Duration> Section::duration(std::string_view key, Duration min) {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  auto d = n->is_string() ? parse_duration(*n->value<std::string>()) : std::nullopt;
  if (!d) {
    error(key, "must be a duration such as \"250ms\", \"5s\", \"2m\" or \"1h30m\"");
    return std::nullopt;
  }
  if (*d < min) {
    error(key, fmt::format("must be at least {}", format_duration(min)));
    return std::nullopt;
  }
  return d;
}

std::optional<std::vector<std::string>> Section::strings(std::string_view key) {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  const toml::array* a = n->as_array();
  std::vector<std::string> out;
  if (a != nullptr) {
    for (const auto& item : *a) {
      if (!item.is_string()) {
        error_at(item, key, "must be an array of strings");
        return std::nullopt;
      }
      out.push_back(*item.value<std::string>());
    }
    return out;
  }
  error(key, "must be an array of strings");
  return std::nullopt;
}

std::optional<std::string> Section::file_path(std::string_view key) {
  auto s = string(key);
  if (!s || s->empty()) return s;
  std::filesystem::path p(*s);
  if (p.is_relative()) {
    const toml::node* n = table_->get(key);
    if (n->source().path) {
      p = std::filesystem::path(*n->source().path).parent_path() / p;
    }
  }
  return p.lexically_normal().string();
}

const toml::table* Section::subtable(std::string_view key) {
  const toml::node* n = find(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) {
    error(key, "must be a table");
    return nullptr;
  }
  return n->as_table();
}

const toml::array* Section::table_array(std::string_view key) {
  const toml::node* n = find(key);
  if (n == nullptr) return nullptr;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables()) {
    if (a == nullptr || !a->empty()) {
      error(key, fmt::format("must be an array of tables ([[{}]])", key));
      return nullptr;
    }
  }
  return a;
}

void Section::reject_unknown() {
  if (table_ == nullptr) return;
  for (const auto& [key, node] : *table_) {
    if (!read_.contains(key.str())) errors_.add(key.source(), key_path(key.str()), "unknown key");
  }
}

}  // namespace roboclean::config
