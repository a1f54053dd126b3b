// tests/fuzz/scratch_file: for fuzz targets whose readers take a path, one file per process that
// each input is written to (in /dev/shm when there is one, so no disk is touched).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace rrr::fuzz {

// `name` inside this process's scratch folder; the folder is made on first use.
inline std::string ScratchPath(const std::string& name) {
  static const std::string dir = [] {
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm")
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    const std::filesystem::path d = base / ("rrr_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir + "/" + name;
}

// Writes `bytes` to ScratchPath(name) and returns the path.
inline std::string WriteScratch(const std::string& name, const std::string& bytes) {
  const std::string path = ScratchPath(name);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f != nullptr) {
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
  return path;
}

}  // namespace rrr::fuzz
