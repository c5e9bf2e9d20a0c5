// A scripted HttpTransport for the Neato targets: each exchange answers with the next part of
// the fuzz input, written as "<status>\n<name>: <value>\n...\n\n<body>"; none left: a transport
// error.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "neato_client/http_transport.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace roboclean::fuzz {

inline neato::HttpResponse parse_scripted_response(std::string_view part) {
  neato::HttpResponse r;
  r.status = 200;
  size_t eol = part.find('\n');
  std::string_view first = part.substr(0, eol);
  int32_t status = 0;
  auto [p, ec] = std::from_chars(first.data(), first.data() + first.size(), status);
  if (ec == std::errc{} && p != first.data()) r.status = status;
  if (eol == std::string_view::npos) return r;
  part.remove_prefix(eol + 1);
  bool content_type = false;
  while (!part.empty() && part.front() != '\n') {
    eol = part.find('\n');
    std::string_view line = part.substr(0, eol);
    part.remove_prefix(eol == std::string_view::npos ? part.size() : eol + 1);
    size_t colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    std::string name(line.substr(0, colon));
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    std::string_view value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ')
      value.remove_prefix(1);
    content_type = content_type || name == "content-type";
    r.headers.emplace_back(std::move(name), std::string(value));
  }
  if (!part.empty()) part.remove_prefix(1);  // the blank line
  if (!content_type) r.headers.emplace_back("content-type", "application/json");
  r.body = std::string(part);
  return r;
}

class ScriptedHttp final : public neato::HttpTransport {
 public:
  explicit ScriptedHttp(std::string_view script) : parts_(split_parts(script)) {}

  Result<neato::HttpResponse> perform(const neato::HttpRequest&) override {
    if (next_ >= parts_.size()) return fail(Errc::Transport, "script: no more replies");
    return parse_scripted_response(parts_[next_++]);
  }

 private:
  std::vector<std::string_view> parts_;
  size_t next_ = 0;
};

}  // namespace roboclean::fuzz
