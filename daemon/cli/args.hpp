// A small command-line reader: options are taken out by name, what remains is positional.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace roboclean::cli {

class Args {
 public:
  Args(int argc, char** argv, int first);
  explicit Args(std::vector<std::string> words) : words_(std::move(words)) {}

  bool flag(const std::string& name);
  // The value after `name`; records an error if `name` is last.
  std::optional<std::string> value(const std::string& name);
  std::optional<std::vector<std::string>> values(const std::string& name, size_t count);
  std::optional<std::string> next_positional();
  // Records an error for any word not taken yet. Call after reading everything.
  void finish();
  bool ok() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }
  void error(std::string message) { errors_.push_back(std::move(message)); }

 private:
  std::vector<std::string> words_;
  std::vector<char> taken_;
  std::vector<std::string> errors_;
  char& taken(size_t i);
};

// Parses an integer word; records "name: 'word' is not an integer" otherwise.
std::optional<long long> to_integer(Args& args, const std::string& name, const std::string& word);

// `--count N` and `--first SEED` of a seeded benchmark: N from 1 to 100000, seeds from 1 to 2^40,
// so that no seed of the range wraps. Records an error naming the option otherwise.
struct SeedRange {
  int64_t count = 0;
  int64_t first = 0;
};
SeedRange seed_range(Args& args, SeedRange defaults);

}  // namespace roboclean::cli
