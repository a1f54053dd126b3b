// rrr/core/file_util: reading whole files and writing files atomically.
//
// Every output that matters is written to a temporary file in the destination folder and
// renamed over the destination only once it is complete, so a crash or a kill mid-write
// never leaves a torn file where a good one was.
#pragma once

#include <cstdio>
#include <string>

namespace rrr {

// Reads a whole file; InputError naming the path if it cannot be opened or read.
std::string ReadFileToString(const std::string& path);

// Writes `contents` to `path` atomically (temporary file, fsync, rename).
void WriteFileAtomic(const std::string& path, const std::string& contents);

// Removes the temporaries a killed process left below `dir` (recursively): files named
// "<name>.tmp.<pid>.<n>" (AtomicFileWriter's pattern) whose pid is no running process. A process
// killed with SIGKILL mid-write cannot remove its own; the next run into the same folder does.
// Returns how many were removed; 0 when `dir` does not exist.
int RemoveStaleTemporaries(const std::string& dir);

// Streaming form of WriteFileAtomic: write through file(), then Commit(). Destroying the
// writer without Commit() removes the temporary file and leaves `path` untouched.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::FILE* file() { return file_; }
  void Write(const void* data, std::size_t size);
  void Write(const std::string& text) { Write(text.data(), text.size()); }
  void Commit();
  const std::string& path() const { return path_; }
  const std::string& temporary_path() const { return temporary_path_; }

 private:
  std::string path_;
  std::string temporary_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Creates a directory and its parents; InputError on failure.
void CreateDirectories(const std::string& path);

}  // namespace rrr
