#include "cache.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace wetdem {
namespace {

// The first line of a small file, or "" when it cannot be read.
std::string first_line(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return "";
  char buf[64] = {0};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  return ok ? std::string(buf) : std::string();
}

// sysfs sizes read "8192K" (also "32M"); 0 when not a size.
std::size_t parse_size(const std::string& s) {
  std::size_t v = 0, i = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9')
    v = 10 * v + static_cast<std::size_t>(s[i++] - '0');
  if (i == 0) return 0;
  const char u = i < s.size() ? s[i] : '\n';
  if (u == 'K') return v << 10;
  if (u == 'M') return v << 20;
  if (u == 'G') return v << 30;
  return v;
}

std::size_t read_last_level_cache() {
  int best_level = 0;
  std::size_t best = 0;
  for (int k = 0; k < 16; ++k) {
    const std::string dir = "/sys/devices/system/cpu/cpu0/cache/index" + std::to_string(k) + "/";
    const std::string level = first_line(dir + "level");
    if (level.empty()) continue;
    const std::string type = first_line(dir + "type");
    if (type.rfind("Instruction", 0) == 0) continue;
    const int lv = std::atoi(level.c_str());
    const std::size_t size = parse_size(first_line(dir + "size"));
    if (size > 0 && lv > best_level) {
      best_level = lv;
      best = size;
    }
  }
  return best > 0 ? best : kDefaultLastLevelCache;
}

std::atomic<std::size_t>& threshold() {
  static std::atomic<std::size_t> t{default_stream_threshold_bytes()};
  return t;
}

}  // namespace

std::size_t last_level_cache_bytes() {
  static const std::size_t bytes = read_last_level_cache();
  return bytes;
}

std::size_t default_stream_threshold_bytes() {
  return last_level_cache_bytes() / 4 * 3;
}

std::size_t stream_threshold_bytes() {
  return threshold().load(std::memory_order_relaxed);
}

void set_stream_threshold_bytes(std::size_t bytes) {
  threshold().store(bytes, std::memory_order_relaxed);
}

}  // namespace wetdem
