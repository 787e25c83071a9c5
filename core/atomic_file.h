#pragma once
/// @file
/// @brief Atomic, durable file output: write to a temporary file beside the target, fsync
/// it, rename it onto the target, fsync the folder.
///
/// A crash, kill or power loss mid-write leaves either the old file or the new one, never a
/// torn one; once the call returns, the new file survives a power loss.

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace il {

/// @brief Calls `write` with a binary stream to `<path>.tmp.<pid>`, flushes it to disk
/// (fsync), renames it onto `path` and flushes the folder. Creates missing parent folders.
/// File systems that do not support fsync (EINVAL) are written without it.
/// @throw IoError naming `path` when the folder, the write, the fsync or the rename fails.
///        The temporary file is removed on failure; an existing `path` is left untouched,
///        except when only the folder's fsync fails (the new file is then in place).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

/// Convenience: atomically writes `text` to `path`.
void writeTextAtomically(const std::filesystem::path& path, std::string_view text);

/// @brief Reads a whole file into a string.
/// @throw IoError naming the file when it is missing or unreadable.
std::string readFile(const std::filesystem::path& path);

}  // namespace il
