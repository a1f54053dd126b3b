// Runs the real `rrr` program in a shell and captures its exit code, stdout and stderr, for
// tests that check the command line as a user sees it.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rrr::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Runs `command` in a shell (stdin from /dev/null) and captures its exit code and output.
inline CommandResult RunShell(const std::string& command) {
  static int counter = 0;
  const auto base = std::filesystem::temp_directory_path() /
                    ("rrr_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const std::string line = command + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(line.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadWholeFile(out);
  result.err = ReadWholeFile(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return result;
}

// `arguments` is appended to the program path as is (quote paths with spaces yourself).
inline CommandResult RunRrr(const std::string& arguments) {
  return RunShell(std::string("'") + RRR_PROGRAM + "' " + arguments);
}

}  // namespace rrr::testing
