#include "il/core/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "il/core/error.h"

namespace il {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "atomic" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::size_t entryCount(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesCreatesFoldersAndReadsBack) {
  const auto dir = freshDir("write");
  const auto path = dir / "a" / "b" / "out.bin";
  const std::string bytes("binary\0data\n\xff", 13);
  writeTextAtomically(path, bytes);
  EXPECT_EQ(readFile(path), bytes);
  EXPECT_EQ(entryCount(path.parent_path()), 1u);  // no temporary left behind
}

TEST(AtomicFile, OverwritesExisting) {
  const auto path = freshDir("overwrite") / "out.txt";
  writeTextAtomically(path, "first version, longer");
  writeTextAtomically(path, "second");
  EXPECT_EQ(readFile(path), "second");
}

TEST(AtomicFile, ThrowingWriterKeepsOldFileAndPropagates) {
  const auto dir = freshDir("throwing");
  const auto path = dir / "out.txt";
  writeTextAtomically(path, "old");
  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "partial";
                                     throw DataError("writer gave up");
                                   }),
               DataError);
  EXPECT_EQ(readFile(path), "old");
  EXPECT_EQ(entryCount(dir), 1u);
}

TEST(AtomicFile, StreamFailureIsIoErrorAndKeepsOldFile) {
  const auto dir = freshDir("badstream");
  const auto path = dir / "out.txt";
  writeTextAtomically(path, "old");
  try {
    // Stands in for a full disk: the stream goes bad without an exception.
    writeFileAtomically(path, [](std::ostream& out) {
      out << "new";
      out.setstate(std::ios::badbit);
    });
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path.string()), HasSubstr("write failed")));
  }
  EXPECT_EQ(readFile(path), "old");
  EXPECT_EQ(entryCount(dir), 1u);
}

TEST(AtomicFile, ParentIsAFileGivesIoError) {
  const auto dir = freshDir("parentfile");
  writeTextAtomically(dir / "plain", "x");
  const auto path = dir / "plain" / "child.txt";
  try {
    writeTextAtomically(path, "y");
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
}

TEST(AtomicFile, RenameFailureRemovesTemporary) {
  const auto dir = freshDir("rename");
  const auto path = dir / "target";
  std::filesystem::create_directories(path / "occupied");  // a non-empty folder cannot be replaced
  try {
    writeTextAtomically(path, "data");
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path.string()), HasSubstr("rename")));
  }
  EXPECT_EQ(entryCount(dir), 1u);
  EXPECT_TRUE(std::filesystem::is_directory(path / "occupied"));
}

TEST(AtomicFile, ContentIsCompleteAfterManySmallWrites) {
  const auto dir = freshDir("complete");
  const auto path = dir / "big.bin";
  // 4 MiB in 1,021-byte pieces (not a multiple of any buffer size), every byte position-coded.
  std::string expected(std::size_t{4} << 20, '\0');
  for (std::size_t i = 0; i < expected.size(); ++i) {
    expected[i] = static_cast<char>((i * 2654435761u) >> 13);
  }
  writeFileAtomically(path, [&](std::ostream& out) {
    for (std::size_t at = 0; at < expected.size(); at += 1021) {
      out.write(expected.data() + at,
                static_cast<std::streamsize>(std::min<std::size_t>(1021, expected.size() - at)));
    }
  });
  EXPECT_EQ(std::filesystem::file_size(path), expected.size());
  EXPECT_TRUE(readFile(path) == expected);  // not EXPECT_EQ: a mismatch would print 8 MiB
  EXPECT_EQ(entryCount(dir), 1u);
}

TEST(AtomicFile, RelativePathWithoutFolder) {
  // No parent folder in the path: the folder that is flushed after the rename is ".".
  const auto dir = freshDir("relative");
  const auto previous = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  writeTextAtomically("plain.txt", "here");
  std::filesystem::current_path(previous);
  EXPECT_EQ(readFile(dir / "plain.txt"), "here");
  EXPECT_EQ(entryCount(dir), 1u);
}

/// The outcome of writing into a folder the process may not write to, as an exit code of
/// the child that tried (see UnwritableFolderIsIoErrorAndKeepsOldFile).
enum class Unwritable { Ok = 0, NoException = 1, MessageLacksPath = 2, OtherException = 3 };

TEST(AtomicFile, UnwritableFolderIsIoErrorAndKeepsOldFile) {
  const auto dir = freshDir("unwritable");
  const auto path = dir / "out.txt";
  writeTextAtomically(path, "old");
  ASSERT_EQ(::chmod(dir.c_str(), 0555), 0);
  // Root writes anywhere, so the attempt runs in a child that drops to `nobody` first
  // (a forked child also keeps the lost privileges out of the other tests).
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(99);
    Unwritable result = Unwritable::Ok;
    try {
      writeTextAtomically(path, "new content");
      result = Unwritable::NoException;
    } catch (const IoError& e) {
      if (std::string(e.what()).find(path.string()) == std::string::npos)
        result = Unwritable::MessageLacksPath;
    } catch (...) {
      result = Unwritable::OtherException;
    }
    ::_exit(static_cast<int>(result));
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ::chmod(dir.c_str(), 0755);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), static_cast<int>(Unwritable::Ok))
      << "1: no exception, 2: message lacks the path, 3: not IoError, 99: setuid failed";
  EXPECT_EQ(readFile(path), "old");
  EXPECT_EQ(entryCount(dir), 1u);
}

TEST(ReadFile, MissingFileNamesIt) {
  const auto path = freshDir("missing") / "nothing.txt";
  try {
    readFile(path);
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path.string()), HasSubstr("no such file")));
  }
}

TEST(ReadFile, EmptyFileAndFolder) {
  const auto dir = freshDir("empty");
  { std::ofstream(dir / "empty.txt"); }
  EXPECT_EQ(readFile(dir / "empty.txt"), "");
  EXPECT_THROW(readFile(dir), IoError);
}

}  // namespace
}  // namespace il
