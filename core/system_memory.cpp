#include "il/core/system_memory.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>

namespace il {
namespace {

/// The first whole number in a small text file ("max" and missing files give nothing).
std::optional<std::uint64_t> readNumber(const char* path) {
  std::ifstream in(path);
  std::uint64_t value = 0;
  if (in >> value) return value;
  return std::nullopt;
}

/// `limit - usage` of one cgroup interface; nothing without a limit. cgroup v1 spells "no
/// limit" as a huge number (2^63 rounded down to a page), which min() then ignores.
std::optional<std::uint64_t> cgroupHeadroom(const char* limitPath, const char* usagePath) {
  const auto limit = readNumber(limitPath);
  if (!limit) return std::nullopt;
  const std::uint64_t usage = readNumber(usagePath).value_or(0);
  return *limit > usage ? *limit - usage : 0;
}

}  // namespace

std::uint64_t availableMemoryBytes() {
  std::optional<std::uint64_t> available;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:") {
      available = kib * 1024;
      break;
    }
  }
  for (const auto& headroom :
       {cgroupHeadroom("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
        cgroupHeadroom("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                       "/sys/fs/cgroup/memory/memory.usage_in_bytes")}) {
    if (headroom) available = available ? std::min(*available, *headroom) : *headroom;
  }
  return available.value_or(0);
}

std::string formatBytes(double bytes) {
  char text[32];
  if (bytes >= 1024.0 * 1024 * 1024) {
    std::snprintf(text, sizeof text, "%.2f GiB", bytes / (1024.0 * 1024 * 1024));
  } else if (bytes >= 1024.0 * 1024) {
    std::snprintf(text, sizeof text, "%.0f MiB", bytes / (1024.0 * 1024));
  } else {
    std::snprintf(text, sizeof text, "%.0f kiB", bytes / 1024.0);
  }
  return text;
}

}  // namespace il
