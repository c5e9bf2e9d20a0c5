#include "neato_serial/skey.hpp"

#include <array>
#include <cstdint>
#include <utility>

namespace roboclean::neato_serial {

std::optional<std::string> set_event_key(std::string_view serial_mac) {
  if (serial_mac.size() != 12) return std::nullopt;
  // The app's fixed seed (the same in every open implementation of the key).
  static constexpr std::array<uint8_t, 11> kSeed = {0x68, 0x36, 0x43, 0x58, 0x09, 0x09,
                                                    0x3A, 0x3C, 0x2A, 0x7B, 0x59};
  std::array<uint8_t, 256> s{};
  for (size_t i = 0; i < s.size(); ++i)
    s[i] = uint8_t(i);
  for (size_t i = 0, j = 0; i < s.size(); ++i) {
    j = (j + s[i] + kSeed[i % kSeed.size()]) & 0xFF;
    std::swap(s[i], s[j]);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string key;
  for (size_t k = 0, i = 0, j = 0; k < serial_mac.size(); ++k) {
    i = (i + 1) & 0xFF;
    j = (j + s[i]) & 0xFF;
    std::swap(s[i], s[j]);
    const uint8_t byte = s[(s[i] + s[j]) & 0xFF] ^ uint8_t(serial_mac[k]);
    key += kHex[byte >> 4];
    key += kHex[byte & 0xF];
  }
  key += key[6];  // the app's quirk: a copy of the seventh digit at the end
  return key;
}

}  // namespace roboclean::neato_serial
