#pragma once
/// @file
/// @brief How much memory this process may still allocate before the OS or its container
/// kills it.

#include <cstdint>
#include <string>

namespace il {

/// @brief The smaller of the kernel's MemAvailable (/proc/meminfo) and, inside a control
/// group with a memory limit (cgroup v2 memory.max, or v1 memory.limit_in_bytes), that limit
/// minus the group's current usage. 0 when neither can be read (not Linux).
std::uint64_t availableMemoryBytes();

/// Bytes as "1.23 GiB" / "456 MiB" / "789 kiB" for messages.
std::string formatBytes(double bytes);

}  // namespace il
