#include "core/atomic_file.h"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "core/error.h"

namespace il {

namespace {

void removeQuietly(const std::filesystem::path& path) {
  std::error_code ignored;  // the caller is already reporting the first failure
  std::filesystem::remove(path, ignored);
}

}  // namespace

// No fsync before the rename: this guards against our own process dying mid-write (kill,
// crash, Ctrl-C on a long run), which is what leaves torn frames behind in practice. Power
// loss would need an fsync per file, which costs more than writing a whole VTK frame.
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

  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    removeQuietly(temp);
    throw IoError(path.string() + ": cannot rename temporary file onto it: " + ec.message());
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
