// tests/export/gltf_validator: runs the Khronos glTF validator (tools/npm/, installed by
// scripts/setup.sh) through node on a file and returns its JSON report.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace rrr::test {

inline std::string GltfValidatorDir() { return std::string(RRR_SOURCE_DIR) + "/tools/npm/node_modules/gltf-validator"; }

// Why the validator cannot run here, or "" when it can.
inline std::string GltfValidatorMissing() {
  if (std::system("command -v node >/dev/null 2>&1") != 0)
    return "node is not installed (scripts/setup.sh installs it)";
  if (!std::filesystem::exists(GltfValidatorDir() + "/package.json")) {
    return "the glTF validator is not installed in tools/npm/ (scripts/setup.sh installs it with npm)";
  }
  return "";
}

inline nlohmann::json ValidateGltf(const std::string& path) {
  const std::string report = path + ".report.json";
  const std::string command = "node '" + std::string(RRR_SOURCE_DIR) + "/tests/export/validate_gltf.js' '" +
                              GltfValidatorDir() + "' '" + path + "' > '" + report + "'";
  const int status = std::system(command.c_str());
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(report);
  if (status != 0) return {{"error", "the validator failed: " + text.str()}};
  return nlohmann::json::parse(text.str());
}

}  // namespace rrr::test
