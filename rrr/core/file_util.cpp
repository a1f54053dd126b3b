#include "rrr/core/file_util.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "rrr/core/error.h"

namespace rrr {
namespace {
std::string TemporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}
}  // namespace

std::string ReadFileToString(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "read error");
  return buffer.str();
}

AtomicFileWriter::AtomicFileWriter(std::string path)
    : path_(std::move(path)), temporary_path_(TemporaryPathFor(path_)) {
  file_ = std::fopen(temporary_path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw InputError(path_, "", std::string("cannot create file: ") + std::strerror(errno));
  }
}

AtomicFileWriter::AtomicFileWriter(std::string path, std::string working_path, int64_t resume_at)
    : path_(std::move(path)), temporary_path_(std::move(working_path)), keep_uncommitted_(true) {
  if (resume_at < 0) {
    file_ = std::fopen(temporary_path_.c_str(), "wb");
    if (file_ == nullptr) throw InputError(path_, "", std::string("cannot create file: ") + std::strerror(errno));
    return;
  }
  file_ = std::fopen(temporary_path_.c_str(), "r+b");
  if (file_ == nullptr) {
    throw InputError(temporary_path_, "",
                     std::string("cannot open the working file to resume: ") + std::strerror(errno));
  }
  struct stat info {};
  if (::fstat(::fileno(file_), &info) != 0 || info.st_size < resume_at) {
    const std::string size = ::fstat(::fileno(file_), &info) == 0 ? std::to_string(info.st_size) : "unknown";
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(temporary_path_, "size", size + " bytes",
                     "at least the " + std::to_string(resume_at) + " bytes of the resume state");
  }
  if (::ftruncate(::fileno(file_), static_cast<off_t>(resume_at)) != 0 || std::fseek(file_, 0, SEEK_END) != 0) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(temporary_path_, "", std::string("cannot cut back to the resume point: ") + std::strerror(errno));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !keep_uncommitted_) std::remove(temporary_path_.c_str());
}

int64_t AtomicFileWriter::Flush() {
  RRR_CHECK(file_ != nullptr && !committed_) << "flush after commit of " << path_;
  if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) {
    throw InputError(path_, "", std::string("write failed: ") + std::strerror(errno));
  }
  const long at = std::ftell(file_);
  RRR_CHECK(at >= 0) << "ftell failed on " << temporary_path_;
  return static_cast<int64_t>(at);
}

std::unique_ptr<AtomicFileWriter> AtomicFileWriter::CopyForCommit() {
  const int64_t size = Flush();
  auto copy = std::make_unique<AtomicFileWriter>(path_);
  std::FILE* in = std::fopen(temporary_path_.c_str(), "rb");
  if (in == nullptr) throw InputError(temporary_path_, "", std::string("cannot open: ") + std::strerror(errno));
  std::vector<char> buffer(1 << 20);
  int64_t left = size;
  while (left > 0) {
    const size_t want = static_cast<size_t>(std::min<int64_t>(left, static_cast<int64_t>(buffer.size())));
    const size_t got = std::fread(buffer.data(), 1, want, in);
    if (got == 0) break;
    copy->Write(buffer.data(), got);
    left -= static_cast<int64_t>(got);
  }
  std::fclose(in);
  if (left != 0) throw InputError(temporary_path_, "", "shorter than the bytes written to it");
  return copy;
}

void AtomicFileWriter::Write(const void* data, std::size_t size) {
  RRR_CHECK(file_ != nullptr && !committed_) << "write after commit to " << path_;
  if (size > 0 && std::fwrite(data, 1, size, file_) != size) {
    throw InputError(path_, "", std::string("write failed: ") + std::strerror(errno));
  }
}

void AtomicFileWriter::Commit() {
  RRR_CHECK(file_ != nullptr && !committed_) << "double commit of " << path_;
  const bool flushed = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    throw InputError(path_, "", std::string("write failed: ") + std::strerror(errno));
  }
  if (std::rename(temporary_path_.c_str(), path_.c_str()) != 0) {
    throw InputError(path_, "", std::string("cannot rename temporary file: ") + std::strerror(errno));
  }
  committed_ = true;
}

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  AtomicFileWriter writer(path);
  writer.Write(contents);
  writer.Commit();
}

namespace {

// Whether `pid` is a process that can still write: it exists (kill(pid, 0) succeeds, or is refused
// for another user's process) and is not a zombie waiting for its parent (found by hand: a SIGKILLed
// run whose parent had not reaped it yet kept its temporaries from the next run).
bool ProcessRuns(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return true;  // no /proc: trust kill()
  const auto close = text.rfind(')');          // "pid (comm) state ...": comm may hold spaces
  return close == std::string::npos || close + 2 >= text.size() || text[close + 2] != 'Z';
}

}  // namespace

int RemoveStaleTemporaries(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(dir, error)) return 0;
  int removed = 0;
  for (fs::recursive_directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
    if (!it->is_regular_file(error)) continue;
    // "<name>.tmp.<pid>.<n>": the last two dot-separated fields are digits.
    const std::string name = it->path().filename().string();
    const auto last = name.rfind('.');
    if (last == std::string::npos || last == 0) continue;
    const auto middle = name.rfind('.', last - 1);
    if (middle == std::string::npos || middle < 4 || name.compare(middle - 4, 4, ".tmp") != 0) continue;
    const std::string pid_text = name.substr(middle + 1, last - middle - 1), n_text = name.substr(last + 1);
    auto digits = [](const std::string& s) {
      return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos;
    };
    if (!digits(pid_text) || !digits(n_text)) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    const bool alive = pid == ::getpid() || ProcessRuns(pid);
    if (alive) continue;
    std::error_code remove_error;
    if (fs::remove(it->path(), remove_error)) ++removed;
  }
  return removed;
}

void CreateDirectories(const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) throw InputError(path, "", "cannot create directory: " + error.message());
}

}  // namespace rrr
