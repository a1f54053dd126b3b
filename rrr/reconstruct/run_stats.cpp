// rrr/reconstruct/run_stats: samples of throughput, latency and resident memory.
#include "rrr/reconstruct/run_stats.h"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace rrr {
namespace {

// A "VmRSS:   1234 kB" field of /proc/self/status in bytes.
int64_t ProcStatusKb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) == 0 && line.size() > key.size() && line[key.size()] == ':') {
      std::istringstream fields(line.substr(key.size() + 1));
      int64_t kb = 0;
      fields >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

}  // namespace

int64_t CurrentResidentBytes() { return ProcStatusKb("VmRSS"); }
int64_t PeakResidentBytes() { return ProcStatusKb("VmHWM"); }

bool ResetPeakResidentBytes() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

std::string RunStatsSample::ToJson() const {
  nlohmann::json j;
  j["frames"] = frames;
  j["elapsed_s"] = elapsed_s;
  j["frames_per_second"] = frames_per_second;
  j["latency_ms"] = latency_ms;
  j["mean_latency_ms"] = mean_latency_ms;
  j["mean_read_ms"] = 1e3 * mean_timing.read_s;
  j["mean_network_ms"] = 1e3 * mean_timing.network_s;
  j["mean_back_end_ms"] = 1e3 * mean_timing.back_end_s;
  j["mean_write_ms"] = 1e3 * mean_timing.write_s;
  j["resident_mb"] = resident_mb;
  j["peak_resident_mb"] = peak_resident_mb;
  j["kv_cache_mb"] = kv_cache_mb;
  j["context_frames"] = context_frames;
  j["device"] = device;
  j["units"] = units;
  return j.dump();
}

RunStats::RunStats(int every, std::string device) : every_(every), device_(std::move(device)) { Start(); }

void RunStats::Start() {
  start_ = std::chrono::steady_clock::now();
  frames_ = 0;
  window_frames_ = 0;
  window_latency_s_ = 0.0;
  window_timing_ = {};
}

void RunStats::Resume(int64_t frames, double elapsed_s) {
  Start();
  frames_ = frames;
  start_ -= std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(elapsed_s));
}

double RunStats::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool RunStats::FrameDone(double latency_s, const FrameTiming& timing) {
  ++frames_;
  last_latency_s_ = latency_s;
  window_latency_s_ += latency_s;
  window_timing_.read_s += timing.read_s;
  window_timing_.network_s += timing.network_s;
  window_timing_.back_end_s += timing.back_end_s;
  window_timing_.write_s += timing.write_s;
  ++window_frames_;
  return every_ > 0 && frames_ % every_ == 0;
}

RunStatsSample RunStats::Sample(int64_t kv_cache_bytes, int64_t context_frames) {
  RunStatsSample s;
  s.frames = frames_;
  s.elapsed_s = elapsed_s();
  s.frames_per_second = s.elapsed_s > 0.0 ? frames_ / s.elapsed_s : 0.0;
  s.latency_ms = 1e3 * last_latency_s_;
  s.mean_latency_ms = window_frames_ > 0 ? 1e3 * window_latency_s_ / window_frames_ : 0.0;
  if (window_frames_ > 0) {
    const double n = static_cast<double>(window_frames_);
    s.mean_timing = {window_timing_.read_s / n, window_timing_.network_s / n, window_timing_.back_end_s / n,
                     window_timing_.write_s / n};
  }
  s.resident_mb = CurrentResidentBytes() / (1024.0 * 1024.0);
  s.peak_resident_mb = PeakResidentBytes() / (1024.0 * 1024.0);
  s.kv_cache_mb = kv_cache_bytes / (1024.0 * 1024.0);
  s.context_frames = context_frames;
  s.device = device_;
  window_frames_ = 0;
  window_latency_s_ = 0.0;
  window_timing_ = {};
  return s;
}

}  // namespace rrr
