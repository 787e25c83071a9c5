#pragma once
/// @file
/// @brief Atomic file output: write to a temporary file beside the target, then rename.
///
/// A crash or kill mid-write leaves either the old file or the new one, never a torn one.

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace il {

/// @brief Calls `write` with a binary stream to `<path>.tmp.<pid>`, flushes it, and renames
/// it onto `path`. Creates missing parent folders.
/// @throw IoError naming `path` when the folder, the write or the rename fails. The
///        temporary file is removed on failure; an existing `path` is left untouched.
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

/// Convenience: atomically writes `text` to `path`.
void writeTextAtomically(const std::filesystem::path& path, std::string_view text);

/// @brief Reads a whole file into a string.
/// @throw IoError naming the file when it is missing or unreadable.
std::string readFile(const std::filesystem::path& path);

}  // namespace il
