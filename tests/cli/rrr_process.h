// tests/cli/rrr_process: the rrr program as a child process, for the tests that signal, kill or
// starve it (stop_signal_cli_test, kill_cli_test, write_failure_cli_test): start it with its
// output in files, wait for it, and list the temporaries it left.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace rrr::testing {

// The repository (configs/, models/), from the test data folder the build passes in.
inline std::string SourceDir() { return std::filesystem::path(RRR_TEST_DATA_DIR).parent_path().parent_path().string(); }

// Starts the rrr program with `args`, stdout into `out` and stderr into `err` (the same file when
// both are the same path). `stdin_fd` >= 0 becomes its standard input (the read end of a pipe, whose
// write end `close_in_child` the child must not hold).
inline pid_t SpawnRrr(const std::vector<std::string>& args, const std::filesystem::path& out,
                      const std::filesystem::path& err, int stdin_fd = -1, int close_in_child = -1) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  if (stdin_fd >= 0) posix_spawn_file_actions_adddup2(&files, stdin_fd, 0);
  if (close_in_child >= 0) posix_spawn_file_actions_addclose(&files, close_in_child);
  posix_spawn_file_actions_addopen(&files, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err == out) {
    posix_spawn_file_actions_adddup2(&files, 1, 2);
  } else {
    posix_spawn_file_actions_addopen(&files, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  std::vector<std::string> strings{RRR_PROGRAM};
  strings.insert(strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, RRR_PROGRAM, &files, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  return pid;
}

// Waits for `pid`: its exit status, or -1000 - the signal that ended it.
inline int ExitCodeOf(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1000 - (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Waits (up to five minutes: a loaded 2-core machine took over a minute to reach frame 40 of a
// reconstruction) until `ready()` holds or the process has exited (it is then reaped); true when
// it holds.
template <class F>
inline bool WaitUntil(pid_t pid, const F& ready) {
  for (int i = 0; i < 30000; ++i) {
    if (ready()) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;  // exited before
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// The files below `dir` named like a temporary of an atomic write ("*.tmp*").
inline std::vector<std::string> TemporaryFiles(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp") != std::string::npos) found.push_back(e.path().string());
  }
  return found;
}

}  // namespace rrr::testing
