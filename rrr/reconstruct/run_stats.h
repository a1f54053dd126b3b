// rrr/reconstruct/run_stats: throughput, latency and memory of a reconstruction, sampled every N
// frames into run_stats.jsonl (docs/outputs.md), so that "bounded memory" and "constant time per
// frame" are measured on the real run, not claimed.
//
// Resident memory is the process's (Linux /proc/self/status: VmRSS now, VmHWM = peak so far);
// latency is the wall time of one Reconstructor::Push (network step + back-end), measured by
// the caller, and itemised with the frame's reading and writing (FrameTiming) so that a slow run
// says where its time went; frames per second count every pushed frame since Start().
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace rrr {

// Resident set size of this process now / its peak so far, in bytes (0 where unavailable).
int64_t CurrentResidentBytes();
int64_t PeakResidentBytes();
// Resets the peak (VmHWM) to the current resident size by writing "5" to /proc/self/clear_refs
// (Linux >= 4.0), so the peak of one of several runs in a process can be measured. Returns false
// where that is not possible; PeakResidentBytes() then stays the process's peak so far.
bool ResetPeakResidentBytes();

// Where one frame's wall time went, in seconds.
struct FrameTiming {
  double read_s = 0.0;      // decoding and resizing the frame (FrameSource::Next)
  double network_s = 0.0;   // the network step: forward with the KV cache, pair head, read-back
  double back_end_s = 0.0;  // the rest of Push: fusion, bank, gate, cache update, bridge replays
  double write_s = 0.0;     // the per-frame outputs (ReconstructionWriter::Write)
};

// One line of run_stats.jsonl.
struct RunStatsSample {
  int64_t frames = 0;              // frames pushed so far (the sample is taken after frame frames-1)
  double elapsed_s = 0.0;          // since Start()
  double frames_per_second = 0.0;  // frames / elapsed_s
  double latency_ms = 0.0;         // the last frame's latency
  double mean_latency_ms = 0.0;    // mean latency over the frames since the previous sample
  FrameTiming mean_timing;         // means over the same frames, itemised (ToJson: *_ms)
  double resident_mb = 0.0;        // VmRSS
  double peak_resident_mb = 0.0;   // VmHWM
  double kv_cache_mb = 0.0;        // bytes allocated by the network's KV cache
  int64_t context_frames = 0;      // frames held in the KV cache
  std::string device;              // "cpu" or the accelerator's name
  std::string units = "model";     // of the current segment's depths and translations: model or metres
  std::string ToJson() const;      // one JSON object, no newline
};

class RunStats {
 public:
  // A sample every `every` frames (0 = never).
  RunStats(int every, std::string device);
  void Start();
  // A resumed run: `frames` were done in `elapsed_s` before it (the frame count and the elapsed time
  // go on from there; the first sample's window starts at the resume).
  void Resume(int64_t frames, double elapsed_s);
  // Records one frame's latency and its itemised timing; returns true when a sample is due (then
  // call Sample()).
  bool FrameDone(double latency_s, const FrameTiming& timing = {});
  RunStatsSample Sample(int64_t kv_cache_bytes, int64_t context_frames);
  int64_t frames() const { return frames_; }
  double elapsed_s() const;
  const std::string& device() const { return device_; }

 private:
  int every_;
  std::string device_;
  std::chrono::steady_clock::time_point start_;
  int64_t frames_ = 0;
  double last_latency_s_ = 0.0, window_latency_s_ = 0.0;
  FrameTiming window_timing_;
  int64_t window_frames_ = 0;
};

}  // namespace rrr
