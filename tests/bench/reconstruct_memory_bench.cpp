// reconstruct_memory_bench: bounded memory and per-frame latency of the streaming reconstructor.
//
// Streams a generated clip (a textured pattern drifting and rotating slowly, 42 x 56 pixels) through
// `RunReconstruction` with the tiny random-weight R^3 parity model, once per preset, with only
// run_stats.jsonl written (a sample every 10 frames), and prints per preset the resident-memory
// peak (VmHWM), the KV cache size, the context size and the mean latency of the 10 frames before
// frame 100 and before the last frame, with their ratios. The `paper` preset keeps a bounded
// context (anchor + bank, M_max = 100); `official-test` keeps every frame, so it must grow.
//
//   reconstruct_memory_bench [FRAMES=300] [PRESET...] [stream.name=value...]
// Results are recorded in docs/streaming.md ("Bounded memory").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rrr/core/process_memory.h"
#include "tests/common/drifting_clip.h"
#include "rrr/io/safetensors.h"
#include "rrr/reconstruct/reconstruct_run.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  rrr::RetainFreedMemory();  // as the rrr program does (rrr/core/process_memory.h)
  const int frames = argc > 1 ? std::stoi(argv[1]) : 300;
  std::vector<std::string> presets, sets;  // arguments with '=' are --set overrides for every preset
  for (int k = 2; k < argc; ++k)
    (std::string(argv[k]).find('=') != std::string::npos ? sets : presets).push_back(argv[k]);
  if (presets.empty()) presets = {"paper", "official-test"};
  const std::string data = RRR_TEST_DATA_DIR;
  const fs::path dir = fs::temp_directory_path() / "rrr_reconstruct_memory_bench";
  fs::create_directories(dir);
  const int h = 42, w = 56;
  rrr::testing::WriteDriftingClip((dir / "clip.safetensors").string(), frames, h, w);
  std::printf("%-14s %7s %10s %10s %9s %9s %10s %10s %8s %8s\n", "preset", "frames", "peak_MB@100", "peak_MB@end",
              "ctx@100", "ctx@end", "lat_ms@100", "lat_ms@end", "mem_x", "lat_x");
  for (const std::string& preset : presets) {
    rrr::ReconstructRunOptions o;
    o.input = (dir / "clip.safetensors").string();
    o.checkpoint = data + "/parity/r3_tiny_a/weights.safetensors";
    o.model_config = data + "/parity/r3_tiny_a/model.json";
    o.out_dir = (dir / preset).string();
    o.preset = preset;
    std::vector<std::string> overrides = {"output.color=false",   "output.depth=false",  "output.cameras=false",
                                          "output.points=false",  "output.colmap=false", "output.progress=false",
                                          "output.stats_every=10"};
    overrides.insert(overrides.end(), sets.begin(), sets.end());
    rrr::ResolveReconstructOptions(o, overrides);
    rrr::RunReconstruction(o);
    std::ifstream in(dir / preset / "run_stats.jsonl");
    nlohmann::json at100, last;
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json s = nlohmann::json::parse(line);
      if (s["frames"] == 100) at100 = s;
      last = s;
    }
    if (at100.is_null()) {
      std::fprintf(stderr, "need at least 100 frames\n");
      return 1;
    }
    const double mem_ratio = last["peak_resident_mb"].get<double>() / at100["peak_resident_mb"].get<double>();
    const double lat_ratio = last["mean_latency_ms"].get<double>() / at100["mean_latency_ms"].get<double>();
    std::printf("%-14s %7d %10.1f %10.1f %9d %9d %10.2f %10.2f %8.3f %8.3f   kv_cache_MB %.3f -> %.3f\n",
                preset.c_str(), last["frames"].get<int>(), at100["peak_resident_mb"].get<double>(),
                last["peak_resident_mb"].get<double>(), at100["context_frames"].get<int>(),
                last["context_frames"].get<int>(), at100["mean_latency_ms"].get<double>(),
                last["mean_latency_ms"].get<double>(), mem_ratio, lat_ratio, at100["kv_cache_mb"].get<double>(),
                last["kv_cache_mb"].get<double>());
  }
  fs::remove_all(dir);
  return 0;
}
