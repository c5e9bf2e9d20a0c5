// Shared helpers of the fuzz targets: inputs of several parts, and the source tree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace roboclean::fuzz {

// Parts of a multi-part input (replies in order, request line and body) are separated by the
// ASCII record separator: one byte, so mutations move it easily, and rare in real text.
inline constexpr char kPartSeparator = '\x1e';

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline std::vector<std::string_view> split_parts(std::string_view text) {
  std::vector<std::string_view> parts;
  for (;;) {
    size_t at = text.find(kPartSeparator);
    parts.push_back(text.substr(0, at));
    if (at == std::string_view::npos) return parts;
    text.remove_prefix(at + 1);
  }
}

// A file of the source tree (maps and configs the targets need as context), read once.
inline std::string source_file(const std::string& relative) {
  std::ifstream in(std::string(ROBOCLEAN_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace roboclean::fuzz
