// Typed reads from one TOML table that remember which keys were read, so that every key nobody
// asked for is reported as unknown. Errors name file:line:column and the dotted key.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/time.hpp"
#include "daemon/config/toml_errors.hpp"

namespace roboclean::config {

class Section {
 public:
  // `table` may be null (the section is absent): every read then yields nullopt.
  Section(const toml::table* table, std::string path, ErrorList& errors)
      : table_(table), path_(std::move(path)), errors_(errors) {}

  bool present() const { return table_ != nullptr; }
  bool has(std::string_view key) const { return table_ != nullptr && table_->contains(key); }
  const std::string& path() const { return path_; }
  std::string key_path(std::string_view key) const;
  ErrorList& errors() { return errors_; }
  const toml::table* table() const { return table_; }

  std::optional<std::string> string(std::string_view key);
  // One of `choices`.
  std::optional<std::string> choice(std::string_view key,
                                    std::span<const std::string_view> choices);
  std::optional<std::string> choice(std::string_view key,
                                    std::initializer_list<std::string_view> choices) {
    return choice(key, std::span<const std::string_view>(choices.begin(), choices.size()));
  }
  std::optional<int64_t> integer(std::string_view key, int64_t min, int64_t max);
  std::optional<double> number(std::string_view key, double min, double max);
  std::optional<bool> boolean(std::string_view key);
  // "250ms", "5s", "2m", "1h" or combinations such as "1h30m"; at least `min`.
  std::optional<Duration> duration(std::string_view key, Duration min = Duration{1});
  std::optional<std::vector<std::string>> strings(std::string_view key);
  // A path; a relative one is taken relative to the directory of the file that set it.
  std::optional<std::string> file_path(std::string_view key);
  // The raw node (marked as read), for values with a shape of their own.
  const toml::node* node(std::string_view key);
  const toml::table* subtable(std::string_view key);
  const toml::array* table_array(std::string_view key);

  void error(std::string_view key, std::string_view reason);
  void error_at(const toml::node& node, std::string_view key, std::string_view reason);
  // Reports every key of the table that no read asked for.
  void reject_unknown();

 private:
  const toml::node* find(std::string_view key);

  const toml::table* table_;
  std::string path_;
  ErrorList& errors_;
  std::set<std::string, std::less<>> read_;
};

}  // namespace roboclean::config
