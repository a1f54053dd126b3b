// rrr/core/file_util: reading whole files and writing files atomically.
//
// Every output that matters is written to a temporary file in the destination folder and
// renamed over the destination only once it is complete, so a crash or a kill mid-write
// never leaves a torn file where a good one was.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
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
  // Resumable form: writes into `working_path` (a fixed name, kept when the writer is destroyed
  // without Commit(), so that a later process can go on appending to it). `resume_at` < 0 starts the
  // file afresh; otherwise the file must hold at least that many bytes and is cut back to them
  // (what was written after the last Flush() the caller recorded is dropped).
  AtomicFileWriter(std::string path, std::string working_path, int64_t resume_at);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::FILE* file() { return file_; }
  void Write(const void* data, std::size_t size);
  void Write(const std::string& text) { Write(text.data(), text.size()); }
  void Commit();
  // Flushes to the disk (fsync); returns the bytes written so far (a resume point).
  int64_t Flush();
  // A new writer for the same destination holding a copy of what this one wrote so far, to be
  // finished (trailer, patches) and committed while this one stays as it is: the outputs of a run
  // that stops but keeps its working files for a resume.
  std::unique_ptr<AtomicFileWriter> CopyForCommit();
  const std::string& path() const { return path_; }
  const std::string& temporary_path() const { return temporary_path_; }

 private:
  std::string path_;
  std::string temporary_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  bool keep_uncommitted_ = false;  // resumable: the working file outlives the writer
};

// Creates a directory and its parents; InputError on failure.
void CreateDirectories(const std::string& path);

}  // namespace rrr
