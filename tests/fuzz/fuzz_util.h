#pragma once
/// @file
/// @brief Shared pieces of the libFuzzer targets (docs/testing.md, "Fuzzing").
///
/// The readers under test take a path, so every target writes its input to a file in a
/// folder of its own (made once per process, removed at exit) and calls the library's
/// normal entry point. An il::Error is the expected answer to a bad input; anything else
/// that leaves the reader (another exception, a sanitizer report, a failed round-trip
/// check) is a bug, reported as a crash so that libFuzzer keeps the input.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <typeinfo>

#include <nlohmann/json.hpp>

#include "il/core/error.h"

namespace il::fuzz {

/// A private folder under $TMPDIR (or /tmp) for this process's input files.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/il_fuzz_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("il fuzz: mkdtemp");
      std::abort();
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The process's folder (a function-local static: made on first use, removed at exit).
inline const std::filesystem::path& tempDir() {
  static const TempDir dir;
  return dir.path();
}

/// Writes `bytes` to `path`, replacing it; aborts when the file cannot be written (a
/// harness failure, not a finding).
inline void writeBytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "il fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

/// Stops the run with a message: libFuzzer then saves the input as a crash.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "il fuzz: BUG: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// @brief Runs `body`; an il::Error is an expected outcome (returns false), any other
/// exception is a bug (aborts naming its type and message). True when body returned.
template <typename Body>
bool expectIlErrors(Body&& body) {
  try {
    body();
    return true;
  } catch (const il::Error&) {
    return false;
  } catch (const std::exception& e) {
    fail(std::string("non-il exception ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    fail("exception of unknown type");
  }
}

/// @brief True when some string in the JSON document is a path that leaves the target's
/// own folder (absolute, `~`, or with a `..` component).
///
/// The scene and dataset readers resolve, stat, hash or glob the files a document names.
/// Let loose on the whole machine they would hash multi-megabyte libraries or walk `/**`:
/// slow, not a bug, and a fuzz run would measure the file system. Such inputs are skipped;
/// documents that do not parse are passed on (the reader refuses them itself).
inline bool namesOutsidePath(std::string_view text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return false;
  bool outside = false;
  const auto visit = [&](const auto& self, const nlohmann::json& v) -> void {
    if (outside) return;
    if (v.is_string()) {
      const std::string& s = v.get_ref<const std::string&>();
      if (s.starts_with('/') || s.starts_with('~') || s.find("..") != std::string::npos) {
        outside = true;
      }
    } else if (v.is_structured()) {
      for (const auto& [key, child] : v.items()) self(self, child);
    }
  };
  visit(visit, j);
  return outside;
}

}  // namespace il::fuzz
