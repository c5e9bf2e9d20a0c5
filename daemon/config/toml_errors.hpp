// Collecting TOML validation errors as "file:line:column: key: reason".
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <vector>

#include "agents/geometry.hpp"
#include "base/result.hpp"

namespace roboclean::config {

class ErrorList {
 public:
  explicit ErrorList(std::string source) : source_(std::move(source)) {}

  void add(const toml::source_region& where, std::string_view key, std::string_view reason);
  void add(const toml::node& node, std::string_view key, std::string_view reason) {
    add(node.source(), key, reason);
  }
  // An error already formatted with its place (a syntax error of another file).
  void add_line(std::string line) { errors_.push_back(std::move(line)); }
  bool empty() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }
  std::string joined() const;
  const std::string& source() const { return source_; }
  void append(const ErrorList& other);

 private:
  std::string source_;
  std::vector<std::string> errors_;
};

// Reports every key of `table` that is not in `known`.
void reject_unknown_keys(const toml::table& table, std::initializer_list<std::string_view> known,
                         std::string_view prefix, ErrorList& errors);

// Readers that record an error and return nullopt when the value is missing or of the wrong type.
std::optional<int64_t> read_int(const toml::table& t, std::string_view key, std::string_view path,
                                ErrorList& errors, bool required = true);
std::optional<std::string> read_string(const toml::table& t, std::string_view key,
                                       std::string_view path, ErrorList& errors,
                                       bool required = true);

// Reads rect = [X, Y, X1, Y1]: four integers, each 0..kMaxMapSide (no map is larger, and a wider
// value would wrap into some other cell), with X1 > X and Y1 > Y. On failure, the reason.
std::expected<Rect, std::string> rect_value(const toml::node& node);

// Parses a TOML document; a syntax error reads "file:line:column: reason".
Result<toml::table> parse_toml(std::string_view text, const std::string& source);

}  // namespace roboclean::config
