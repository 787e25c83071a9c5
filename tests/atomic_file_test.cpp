#include "core/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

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
