#include "rrr/core/file_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "rrr/core/error.h"

namespace rrr {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("rrr_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(FileUtil, AtomicWriteReplacesAndReadsBack) {
  const auto dir = TempDir("atomic");
  const std::string path = (dir / "out.txt").string();
  WriteFileAtomic(path, "first");
  WriteFileAtomic(path, "second");
  EXPECT_EQ(ReadFileToString(path), "second");
  std::filesystem::remove_all(dir);
}

TEST(FileUtil, UncommittedWriterLeavesTheOldFileAndNoTemporary) {
  const auto dir = TempDir("torn");
  const std::string path = (dir / "out.txt").string();
  WriteFileAtomic(path, "good");
  {
    AtomicFileWriter writer(path);
    writer.Write("half of a new fi");
    // destroyed without Commit(), as when an exception unwinds mid-write
  }
  EXPECT_EQ(ReadFileToString(path), "good");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

// Temporaries of processes that are gone -- exited, or killed and not yet reaped (zombies) -- are
// removed; those of running processes and files of other names are kept.
TEST(FileUtil, StaleTemporariesOfEndedProcessesAreRemoved) {
  const auto dir = TempDir("stale");
  std::filesystem::create_directories(dir / "sub");
  const pid_t zombie = fork();
  if (zombie == 0) _exit(0);
  for (int i = 0; i < 200 && std::filesystem::exists("/proc/" + std::to_string(zombie) + "/stat"); ++i) {
    std::ifstream stat("/proc/" + std::to_string(zombie) + "/stat");
    std::string text;
    std::getline(stat, text);
    if (text.find(") Z") != std::string::npos) break;  // it has exited; not reaped yet
    usleep(5000);
  }
  const std::string mine = std::to_string(::getpid()), dead = std::to_string(zombie);
  for (const std::string& name : std::vector<std::string>{"a.tum.tmp." + dead + ".0", "sub/b.json.tmp." + dead + ".3",
                                                          "c.tum.tmp." + mine + ".1", "d.tmp.notapid.1", "e.tum"}) {
    std::ofstream(dir / name) << "x";
  }
  EXPECT_EQ(RemoveStaleTemporaries(dir.string()), 2);
  waitpid(zombie, nullptr, 0);
  EXPECT_FALSE(std::filesystem::exists(dir / ("a.tum.tmp." + dead + ".0")));
  EXPECT_FALSE(std::filesystem::exists(dir / ("sub/b.json.tmp." + dead + ".3")));
  EXPECT_TRUE(std::filesystem::exists(dir / ("c.tum.tmp." + mine + ".1")));
  EXPECT_TRUE(std::filesystem::exists(dir / "d.tmp.notapid.1"));
  EXPECT_TRUE(std::filesystem::exists(dir / "e.tum"));
  EXPECT_EQ(RemoveStaleTemporaries((dir / "absent").string()), 0);
  std::filesystem::remove_all(dir);
}

TEST(FileUtil, MissingFileIsAnInputErrorNamingThePath) {
  try {
    ReadFileToString("/nonexistent/rrr/file.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/rrr/file.txt");
  }
}

}  // namespace
}  // namespace rrr
