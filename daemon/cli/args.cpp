#include "daemon/cli/args.hpp"

#include <fmt/format.h>

#include <charconv>

namespace roboclean::cli {

Args::Args(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i)
    words_.emplace_back(argv[i]);
}

char& Args::taken(size_t i) {
  if (taken_.size() < words_.size()) taken_.resize(words_.size(), 0);
  return taken_[i];
}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (size_t i = 0; i < words_.size(); ++i) {
    if (!taken(i) && words_[i] == name) taken(i) = 1, found = true;
  }
  return found;
}

std::optional<std::string> Args::value(const std::string& name) {
  auto v = values(name, 1);
  if (!v) return std::nullopt;
  return (*v)[0];
}

std::optional<std::vector<std::string>> Args::values(const std::string& name, size_t count) {
  for (size_t i = 0; i < words_.size(); ++i) {
    if (taken(i)) continue;
    std::string prefix = name + "=";
    if (count == 1 && words_[i].starts_with(prefix)) {
      taken(i) = 1;
      return std::vector<std::string>{words_[i].substr(prefix.size())};
    }
    if (words_[i] != name) continue;
    taken(i) = 1;
    if (i + count >= words_.size()) {
      errors_.push_back(name + ": expects " + std::to_string(count) + " value" +
                        (count == 1 ? "" : "s"));
      for (size_t k = i + 1; k < words_.size(); ++k)
        taken(k) = 1;
      return std::nullopt;
    }
    std::vector<std::string> out;
    for (size_t k = 1; k <= count; ++k) {
      taken(i + k) = 1;
      out.push_back(words_[i + k]);
    }
    return out;
  }
  return std::nullopt;
}

std::optional<std::string> Args::next_positional() {
  for (size_t i = 0; i < words_.size(); ++i) {
    if (taken(i) || words_[i].starts_with("--")) continue;
    taken(i) = 1;
    return words_[i];
  }
  return std::nullopt;
}

void Args::finish() {
  for (size_t i = 0; i < words_.size(); ++i) {
    if (!taken(i)) errors_.push_back("unexpected argument '" + words_[i] + "'");
  }
}

std::optional<long long> to_integer(Args& args, const std::string& name, const std::string& word) {
  long long v = 0;
  auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc{} || end != word.data() + word.size()) {
    args.error(name + ": '" + word + "' is not an integer");
    return std::nullopt;
  }
  return v;
}

SeedRange seed_range(Args& args, SeedRange defaults) {
  constexpr int64_t kMaxCount = 100000, kMaxSeed = int64_t(1) << 40;
  SeedRange r = defaults;
  if (auto v = args.value("--count")) r.count = to_integer(args, "--count", *v).value_or(1);
  if (auto v = args.value("--first")) r.first = to_integer(args, "--first", *v).value_or(1);
  if (r.count < 1 || r.count > kMaxCount) args.error(fmt::format("--count: 1 to {}", kMaxCount));
  if (r.first < 1 || r.first > kMaxSeed) args.error(fmt::format("--first: 1 to {}", kMaxSeed));
  return r;
}

}  // namespace roboclean::cli
