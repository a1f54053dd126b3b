// reconstruct_soak_bench: a long stream through `rrr reconstruct`'s pipeline (RunReconstruction with
// every output on, as the command writes them) to show that latency and memory stay flat.
//
// Streams FRAMES generated frames (tests/common/drifting_clip.h, 42 x 56) with the tiny R^3 parity
// model and the `paper` preset, a run_stats.jsonl sample every 100 frames, then writes
// OUT/soak.csv (frames, mean latency of the last 100 frames, network / back-end / write split,
// resident and peak memory, KV cache, context) and OUT/soak.svg (latency and memory against the
// frame count), and prints the values at frame 1,000, at the first sample whose context has its
// final size (the keyframe bank full: the work per frame stops growing there) and at the end, with
// the ratios of the end to both; exits 1 when the end's latency or memory is more than 10 % above
// the full-bank sample's.
//
//   reconstruct_soak_bench [FRAMES=10000] [OUT=<temp dir>/rrr_soak] [name=value ...]
// Results are recorded in docs/reliability.md ("Soak").
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/svg_plot.h"
#include "rrr/core/file_util.h"
#include "rrr/core/process_memory.h"
#include "rrr/reconstruct/reconstruct_run.h"
#include "tests/common/drifting_clip.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  rrr::RetainFreedMemory();  // as the rrr program does
  const int frames = argc > 1 ? std::stoi(argv[1]) : 10000;
  const fs::path out = argc > 2 ? fs::path(argv[2]) : fs::temp_directory_path() / "rrr_soak";
  std::vector<std::string> overrides = {"output.progress=false", "output.stats_every=100"};
  for (int k = 3; k < argc; ++k) overrides.push_back(argv[k]);
  if (frames < 1000) {
    std::fprintf(stderr, "reconstruct_soak_bench: FRAMES must be >= 1000 (the reference point)\n");
    return 2;
  }
  const std::string data = RRR_TEST_DATA_DIR;
  fs::remove_all(out / "run");
  fs::create_directories(out);
  rrr::testing::WriteDriftingClip((out / "clip.safetensors").string(), frames, 42, 56);
  rrr::ReconstructRunOptions o;
  o.input = (out / "clip.safetensors").string();
  o.checkpoint = data + "/parity/r3_tiny_a/weights.safetensors";
  o.model_config = data + "/parity/r3_tiny_a/model.json";
  o.out_dir = (out / "run").string();
  o.preset = "paper";
  rrr::ResolveReconstructOptions(o, overrides);
  const rrr::ReconstructRunReport report = rrr::RunReconstruction(o);

  std::ifstream in(out / "run" / "run_stats.jsonl");
  std::string csv =
      "frames,mean_latency_ms,mean_network_ms,mean_back_end_ms,mean_write_ms,resident_mb,peak_resident_mb,kv_cache_mb,"
      "context_frames\n";
  rrr::SvgSeries latency{"mean latency of the last 100 frames", "#1f77b4", {}, {}};
  rrr::SvgSeries resident{"resident", "#d62728", {}, {}}, peak{"peak", "#ff7f0e", {}, {}};
  nlohmann::json at1000, last;
  std::vector<nlohmann::json> samples;
  char line[256];
  for (std::string text; std::getline(in, text);) {
    const nlohmann::json s = nlohmann::json::parse(text);
    const int n = s["frames"].get<int>();
    std::snprintf(line, sizeof(line), "%d,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.4f,%d\n", n,
                  s["mean_latency_ms"].get<double>(), s.value("mean_network_ms", 0.0), s.value("mean_back_end_ms", 0.0),
                  s.value("mean_write_ms", 0.0), s["resident_mb"].get<double>(), s["peak_resident_mb"].get<double>(),
                  s["kv_cache_mb"].get<double>(), s["context_frames"].get<int>());
    csv += line;
    latency.x.push_back(n);
    latency.y.push_back(s["mean_latency_ms"].get<double>());
    resident.x.push_back(n);
    resident.y.push_back(s["resident_mb"].get<double>());
    peak.x.push_back(n);
    peak.y.push_back(s["peak_resident_mb"].get<double>());
    if (n == 1000) at1000 = s;
    last = s;
    samples.push_back(s);
  }
  rrr::WriteFileAtomic((out / "soak.csv").string(), csv);
  rrr::WriteFileAtomic((out / "soak.svg").string(),
                       rrr::SvgLinePlot({{"latency per frame", "frames streamed", "ms", {}, {latency}},
                                         {"memory", "frames streamed", "MiB", {}, {resident, peak}}}));
  if (at1000.is_null()) {
    std::fprintf(stderr, "reconstruct_soak_bench: no sample at frame 1000\n");
    return 2;
  }
  // The first sample whose context is as large as the last one's: the bank is full from there on.
  nlohmann::json full;
  for (const nlohmann::json& x : samples) {
    if (x["context_frames"] == last["context_frames"]) {
      full = x;
      break;
    }
  }
  auto show = [](const char* what, const nlohmann::json& x) {
    std::printf("%-28s frame %5d: %.3f ms, %.1f MiB resident (peak %.1f), KV %.3f MiB, context %d\n", what,
                x["frames"].get<int>(), x["mean_latency_ms"].get<double>(), x["resident_mb"].get<double>(),
                x["peak_resident_mb"].get<double>(), x["kv_cache_mb"].get<double>(), x["context_frames"].get<int>());
  };
  auto ratio = [&](const nlohmann::json& ref, const char* key) {
    return last[key].get<double>() / ref[key].get<double>();
  };
  std::printf("frames %lld in %.1f s\n", static_cast<long long>(report.frames), report.seconds);
  show("frame 1000", at1000);
  show("first with the full context", full);
  show("end", last);
  const double lat_ratio = ratio(full, "mean_latency_ms"), mem_ratio = ratio(full, "resident_mb");
  std::printf("end / frame 1000: latency %.3f, resident memory %.3f\n", ratio(at1000, "mean_latency_ms"),
              ratio(at1000, "resident_mb"));
  std::printf("end / first full-context sample: latency %.3f, resident memory %.3f -> %s (bound 1.10)\n", lat_ratio,
              mem_ratio, lat_ratio <= 1.10 && mem_ratio <= 1.10 ? "within" : "OUTSIDE");
  std::printf("%s, %s\n", (out / "soak.csv").c_str(), (out / "soak.svg").c_str());
  return lat_ratio <= 1.10 && mem_ratio <= 1.10 ? 0 : 1;
}
