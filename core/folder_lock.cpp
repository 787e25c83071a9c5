#include "il/core/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include "il/core/error.h"

namespace il {
namespace {

std::string readHolder(int fd) {
  char buffer[512] = {};
  const ssize_t n = pread(fd, buffer, sizeof buffer - 1, 0);
  std::string line(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line.empty() ? "another process" : line;
}

std::string holderLine(const std::string& purpose) {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::time(nullptr);
  char when[32] = {};
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return purpose + " (pid " + std::to_string(getpid()) + " on " + host + ", since " + when + ")\n";
}

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& folder, const std::string& purpose)
    : path_(folder / ".lock") {
  // The file may be unlinked by a holder releasing it between our open and flock; then the
  // lock we got is on a file nobody else will see. Check it is still the file at the path.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw IoError(path_.string() + ": cannot create the lock file (" + std::strerror(errno) +
                    ")");
    }
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const std::string who = readHolder(fd_);
      close(fd_);
      fd_ = -1;
      throw IoError(folder.string() + ": in use by " + who +
                    "; wait for it to finish, or give another folder");
    }
    struct stat held {
    }, now{};
    if (fstat(fd_, &held) == 0 && stat(path_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      const std::string line = holderLine(purpose);
      if (ftruncate(fd_, 0) != 0 || pwrite(fd_, line.data(), line.size(), 0) < 0) {
        // The lock holds without the line; the message will just say "another process".
      }
      return;
    }
    close(fd_);
    fd_ = -1;
  }
  throw IoError(path_.string() + ": the lock file keeps changing; another process is busy here");
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  // Unlink while still holding the lock, so that nobody locks the old file after us.
  unlink(path_.c_str());
  close(fd_);
}

std::optional<std::string> FolderLock::holder(const std::filesystem::path& folder) {
  const std::filesystem::path path = folder / ".lock";
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<std::string> who;
  if (flock(fd, LOCK_SH | LOCK_NB) != 0) {
    who = readHolder(fd);
  } else {
    flock(fd, LOCK_UN);
  }
  close(fd);
  return who;
}

}  // namespace il
