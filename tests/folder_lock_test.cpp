#include "il/core/folder_lock.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "il/core/error.h"

namespace il {
namespace {

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "folder_lock";

TEST(FolderLock, ASecondHolderIsRefusedNamingTheFirst) {
  std::filesystem::create_directories(kDir);
  {
    const FolderLock first(kDir, "unit test");
    ASSERT_TRUE(FolderLock::holder(kDir).has_value());
    EXPECT_NE(FolderLock::holder(kDir)->find("unit test (pid " + std::to_string(getpid())),
              std::string::npos);
    try {
      const FolderLock second(kDir, "another");
      FAIL() << "two holders";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("in use by unit test (pid"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(FolderLock::holder(kDir).has_value());  // released
  EXPECT_FALSE(std::filesystem::exists(kDir / ".lock"));
  EXPECT_NO_THROW(FolderLock(kDir, "again"));
}

TEST(FolderLock, AKilledHolderReleasesIt) {
  const auto dir = kDir / "killed";
  std::filesystem::create_directories(dir);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const FolderLock lock(dir, "child");
    for (;;) pause();  // until kill -9
  }
  for (int i = 0; i < 500 && !FolderLock::holder(dir); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(FolderLock::holder(dir).has_value());
  EXPECT_THROW(FolderLock(dir, "parent"), IoError);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_NO_THROW(FolderLock(dir, "parent"));  // the stale .lock file is no obstacle
}

}  // namespace
}  // namespace il
