#include "neato_client/signing.hpp"

#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <array>
#include <cctype>
#include <chrono>
#include <cstdio>

namespace roboclean::neato {
namespace {

constexpr std::array<const char*, 7> kDays = {"Sun", "Mon", "Tue", "Wed", "Thu", "Fri", "Sat"};
constexpr std::array<const char*, 12> kMonths = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                                 "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};

}  // namespace

// Formatted by hand: strftime's %a/%b follow the locale, and a localised Date gets HTTP 400.
std::string http_date(TimePoint t) {
  using namespace std::chrono;
  const auto secs = floor<seconds>(t);
  const auto day = floor<days>(secs);
  const year_month_day ymd{day};
  const hh_mm_ss hms{secs - day};
  const weekday wd{day};
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s, %02u %s %04d %02d:%02d:%02d GMT", kDays[wd.c_encoding()],
                unsigned(ymd.day()), kMonths[unsigned(ymd.month()) - 1], int(ymd.year()),
                int(hms.hours().count()), int(hms.minutes().count()), int(hms.seconds().count()));
  return buf;
}

std::string hmac_sha256_hex(std::string_view key, std::string_view message) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  HMAC(EVP_sha256(), key.data(), int(key.size()),
       reinterpret_cast<const unsigned char*>(message.data()), message.size(), digest, &len);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(len * 2);
  for (unsigned int i = 0; i < len; ++i) {
    out.push_back(kHex[digest[i] >> 4]);
    out.push_back(kHex[digest[i] & 15]);
  }
  return out;
}

std::string nucleo_signature(std::string_view serial, std::string_view date, std::string_view body,
                             std::string_view secret_key) {
  std::string text;
  text.reserve(serial.size() + date.size() + body.size() + 2);
  for (char c : serial)
    text.push_back(char(std::tolower(static_cast<unsigned char>(c))));
  text.push_back('\n');
  text.append(date);
  text.push_back('\n');
  text.append(body);
  return hmac_sha256_hex(secret_key, text);
}

bool parse_http_date(std::string_view text, TimePoint& out) {
  using namespace std::chrono;
  if (text.size() != 29 || text.substr(3, 2) != ", " || text.substr(25) != " GMT") return false;
  int wd = -1, mon = -1;
  for (size_t i = 0; i < kDays.size(); ++i)
    if (text.substr(0, 3) == kDays[i]) wd = int(i);
  for (size_t i = 0; i < kMonths.size(); ++i)
    if (text.substr(8, 3) == kMonths[i]) mon = int(i) + 1;
  auto num = [&](size_t pos, size_t n, int& v) {
    v = 0;
    for (size_t i = pos; i < pos + n; ++i) {
      if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
      v = v * 10 + (text[i] - '0');
    }
    return true;
  };
  int d, y, h, m, s;
  if (wd < 0 || mon < 0 || text[7] != ' ' || text[11] != ' ' || text[16] != ' ' ||
      text[19] != ':' || text[22] != ':' || !num(5, 2, d) || !num(12, 4, y) || !num(17, 2, h) ||
      !num(20, 2, m) || !num(23, 2, s) || h > 23 || m > 59 || s > 60)
    return false;
  const year_month_day ymd{year{y}, month{unsigned(mon)}, day{unsigned(d)}};
  if (!ymd.ok() || weekday{sys_days{ymd}}.c_encoding() != unsigned(wd)) return false;
  out = TimePoint{sys_days{ymd} + hours{h} + minutes{m} + seconds{s}};
  return true;
}

}  // namespace roboclean::neato
