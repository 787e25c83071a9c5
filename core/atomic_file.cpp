#include "il/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "il/core/error.h"

namespace il {

namespace {

void removeQuietly(const std::filesystem::path& path) {
  std::error_code ignored;  // the caller is already reporting the first failure
  std::filesystem::remove(path, ignored);
}

/// Flushes `path` (a file or a folder) to stable storage; returns 0 or the errno of the
/// failure. EINVAL means the file system does not do fsync on this kind of file (some
/// network and FUSE file systems, some folders): there is nothing more we can do, so it
/// counts as success.
int syncToDisk(const std::filesystem::path& path, int openFlags) {
  int fd = -1;
  do {
    fd = ::open(path.c_str(), openFlags | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) return errno;
  int rc = 0;
  do {
    rc = ::fsync(fd);
  } while (rc != 0 && errno == EINTR);
  const int err = rc == 0 || errno == EINVAL ? 0 : errno;
  ::close(fd);
  return err;
}

}  // namespace

// Durable as well as atomic: the temporary file is fsync'ed before the rename, so that the
// name never points at data that is not on disk yet (after a power loss ext4 and XFS can
// otherwise show the new name with an empty or partial file), and the folder is fsync'ed
// after it, so that the rename itself survives. The cost is a wait for the disk per file,
// measured on a shared VM's ext4: a 1 KB file takes 0.6-7 ms instead of 0.03 ms; a 50 MB
// file 40-180 ms, about what the page cache would have spent writing it back later anyway.
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write) {
  const std::filesystem::path parent = path.parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) {
      throw IoError(path.string() + ": cannot create folder " + parent.string() + ": " +
                    ec.message());
    }
  }

  // The pid keeps two processes writing the same target from sharing a temporary file.
  std::filesystem::path temp = path;
  temp += ".tmp." + std::to_string(::getpid());

  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) {
    const int err = errno;
    throw IoError(path.string() + ": cannot open temporary file " + temp.string() + ": " +
                  std::strerror(err));
  }
  try {
    write(out);
  } catch (...) {
    out.close();
    removeQuietly(temp);
    throw;  // the writer's own exception (e.g. DataError) says more than we could
  }
  out.flush();
  const bool written = static_cast<bool>(out);
  out.close();
  if (!written || out.fail()) {
    removeQuietly(temp);
    throw IoError(path.string() + ": write failed (disk full or I/O error)");
  }
  // The stream does not expose its descriptor; a second open of the closed file reaches the
  // same inode, whose dirty pages fsync writes out whichever descriptor asks.
  if (const int err = syncToDisk(temp, O_WRONLY); err != 0) {
    removeQuietly(temp);
    throw IoError(path.string() + ": cannot flush temporary file to disk: " + std::strerror(err));
  }

  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    removeQuietly(temp);
    throw IoError(path.string() + ": cannot rename temporary file onto it: " + ec.message());
  }
  // The new content is in place from here on; only its survival of a power loss is at stake.
  const std::filesystem::path folder = parent.empty() ? std::filesystem::path(".") : parent;
  // A folder we may write but not read cannot be opened to sync it: best effort there.
  if (const int err = syncToDisk(folder, O_RDONLY | O_DIRECTORY);
      err != 0 && err != EACCES && err != EPERM) {
    throw IoError(path.string() + ": written, but cannot flush folder " + folder.string() +
                  " to disk: " + std::strerror(err));
  }
}

void writeTextAtomically(const std::filesystem::path& path, std::string_view text) {
  writeFileAtomically(path, [text](std::ostream& out) {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

std::string readFile(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw IoError(path.string() + ": no such file");
  if (std::filesystem::is_directory(status)) throw IoError(path.string() + ": is a folder");

  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw IoError(path.string() + ": cannot open: " + std::strerror(err));
  }
  std::string data;
  std::array<char, 1 << 16> chunk{};
  while (in) {
    in.read(chunk.data(), chunk.size());
    data.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw IoError(path.string() + ": read failed");
  return data;
}

}  // namespace il
