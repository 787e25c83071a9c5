#pragma once
/// @file
/// @brief An exclusive lock on a folder that the operating system releases when the holding
/// process dies (kill -9 included), so that a killed run can be resumed at once.
///
/// flock(2) on `<folder>/.lock`, which holds a line naming the holder (pid, host, start
/// time, what it does) for the message another process gets. Advisory: it keeps our own
/// processes apart, nothing else. Written here rather than taken from a library because none
/// of the project's libraries offers one (Boost's interprocess file_lock is not in use).

#include <filesystem>
#include <optional>
#include <string>

namespace il {

class FolderLock {
 public:
  /// @brief Takes the lock, without waiting.
  /// @param purpose what the holder does, for the message, e.g. "landscape dataset".
  /// @throw IoError naming the folder and the holder when another process holds it, or
  ///        when the lock file cannot be created.
  FolderLock(const std::filesystem::path& folder, const std::string& purpose);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// The holder's line when some process holds the lock on `folder` now, else nothing.
  static std::optional<std::string> holder(const std::filesystem::path& folder);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace il
