#include "rrr/core/file_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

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
