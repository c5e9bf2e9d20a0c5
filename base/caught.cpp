#include "base/caught.hpp"

#include <mutex>

namespace roboclean {
namespace {

std::mutex& lock() {
  static std::mutex m;
  return m;
}

std::map<std::string, uint64_t, std::less<>>& counts() {
  static std::map<std::string, uint64_t, std::less<>> c;
  return c;
}

}  // namespace

void count_caught(std::string_view component) noexcept {
  try {
    std::lock_guard g(lock());
    auto it = counts().find(component);
    if (it == counts().end()) it = counts().emplace(std::string(component), 0).first;
    ++it->second;
  } catch (...) {  // out of memory: the count is lost, the barrier still holds
  }
}

std::map<std::string, uint64_t> caught_counts() {
  std::map<std::string, uint64_t> out;
  for (std::string_view c : kCaughtComponents)
    out.emplace(std::string(c), 0);
  std::lock_guard g(lock());
  for (const auto& [c, n] : counts())
    out[c] = n;
  return out;
}

}  // namespace roboclean
