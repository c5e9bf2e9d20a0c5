#include "speech/voice/mllr_file.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace roboclean::speech {

namespace {

// Reads whitespace-separated numbers, keeping the line of each for the error.
class Numbers {
 public:
  Numbers(std::string_view text, const std::string& path) : text_(text), path_(path) {}

  Result<double> next(std::string_view what) {
    skip_space();
    if (at_ == text_.size())  // at the line of the last number, not the empty one after it
      return fail(Errc::Invalid,
                  fmt::format("{}:{}: the file ends before {}", path_, last_line_, what));
    last_line_ = line_;
    size_t end = at_;
    while (end < text_.size() && !is_space(text_[end]))
      ++end;
    std::string_view token = text_.substr(at_, end - at_);
    at_ = end;
    double value = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
      return fail(Errc::Invalid, fmt::format("{}:{}: {}: \"{}\" is not a finite number", path_,
                                             line_, what, token.substr(0, 40)));
    }
    return value;
  }

  Result<void> expect_count(std::string_view what, int wanted) {
    auto n = next(what);
    if (!n) return std::unexpected(n.error());
    if (*n != wanted)
      return fail(Errc::Invalid, fmt::format("{}:{}: {} is {:g}; this model needs {}", path_, line_,
                                             what, *n, wanted));
    return {};
  }

  bool at_end() {  // and the line of what follows, if anything
    skip_space();
    return at_ == text_.size();
  }
  int line() const { return line_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  void skip_space() {
    for (; at_ < text_.size() && is_space(text_[at_]); ++at_)
      if (text_[at_] == '\n') ++line_;
  }

  std::string_view text_;
  const std::string& path_;
  size_t at_ = 0;
  int line_ = 1;
  int last_line_ = 1;
};

}  // namespace

Result<void> check_mllr(std::string_view text, const std::string& path,
                        const std::vector<int>& stream_sizes) {
  Numbers in(text, path);
  if (auto ok = in.expect_count("the number of classes", 1); !ok) return ok;
  if (auto ok = in.expect_count("the number of feature streams", int(stream_sizes.size())); !ok)
    return ok;
  for (size_t s = 0; s < stream_sizes.size(); ++s) {
    int size = stream_sizes[s];
    if (auto ok = in.expect_count(fmt::format("the size of stream {}", s + 1), size); !ok)
      return ok;
    // A (size x size), then b and h (size each).
    for (int i = 0; i < (size + 2) * size; ++i) {
      int row = i / size;
      std::string what = row < size    ? fmt::format("row {} of stream {}'s matrix", row + 1, s + 1)
                         : row == size ? fmt::format("stream {}'s offset", s + 1)
                                       : fmt::format("stream {}'s variance scale", s + 1);
      if (auto n = in.next(what); !n) return std::unexpected(n.error());
    }
  }
  if (!in.at_end())
    return fail(Errc::Invalid,
                fmt::format("{}:{}: more after the last stream's transform", path, in.line()));
  return {};
}

Result<std::vector<int>> stream_sizes_of(std::string_view svspec, int feature_size) {
  if (svspec.empty()) return std::vector<int>{feature_size};
  auto unsupported = fail(Errc::Invalid, fmt::format("the model's -svspec \"{}\" is not one this "
                                                     "adaptation supports",
                                                     svspec));
  auto number = [](std::string_view digits, int& out) {
    auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    return ec == std::errc() && ptr == digits.data() + digits.size();
  };
  std::vector<int> sizes;
  int next_first = 0;
  for (std::string_view rest = svspec; !rest.empty();) {
    size_t slash = rest.find('/');
    std::string_view range = rest.substr(0, slash);
    if (slash + 1 == rest.size()) return unsupported;  // a trailing '/'
    rest = slash == std::string_view::npos ? "" : rest.substr(slash + 1);
    size_t dash = range.find('-');
    int first = -1, last = -1;
    // Only contiguous ranges in order: what mllr_solve writes for the models PocketSphinx ships.
    if (dash == std::string_view::npos || !number(range.substr(0, dash), first) ||
        !number(range.substr(dash + 1), last) || first != next_first || last < first ||
        last - first >= 1024)
      return unsupported;
    sizes.push_back(last - first + 1);
    next_first = last + 1;
  }
  return sizes;
}

}  // namespace roboclean::speech
