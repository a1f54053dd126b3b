// train/metrics_log: the training run's JSONL metrics log and its terminal progress line.
//
// One JSON object per line, one line per logged optimiser step:
//   {"step": 120, "lr": 9.7e-05, "views_per_s": 14.2, "rss_mb": 812.5, "elapsed_s": 63.1,
//    "grad_norm": 0.83, "losses": {"total": 1.25, "rot": 0.31, ...}}
// On resume the log is cut back to the checkpoint's step (lines written after that checkpoint
// belong to the part of the run that is being redone), so the file always describes one run.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace rrr {

struct MetricsRecord {
  int64_t step = 0;
  double learning_rate = 0.0;
  double views_per_second = 0.0;
  double rss_mb = 0.0;  // peak resident memory of the process
  double elapsed_seconds = 0.0;
  double grad_norm = 0.0;
  int64_t views = 0;                     // views trained on in the step, all ranks and micro-batches (0 = not recorded)
  std::vector<std::string> shapes;       // input shapes of the step's micro-batches ("WxH"), in order
  std::map<std::string, double> losses;  // by term: total, rot, trans, focal, depth, ...
};

class MetricsLog {
 public:
  // Opens `path` for appending; keeps only existing records with step <= keep_up_to_step
  // (rewritten atomically first); -1 starts a new, empty log.
  MetricsLog(std::string path, int64_t keep_up_to_step);
  ~MetricsLog();
  MetricsLog(const MetricsLog&) = delete;
  MetricsLog& operator=(const MetricsLog&) = delete;

  void Append(const MetricsRecord& record);  // one line, flushed
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

std::string MetricsRecordToJson(const MetricsRecord& record);
// Reads a whole log; InputError naming the file and line of a malformed record. A last line without
// its newline is a record being written (or cut by a kill) and is left out.
std::vector<MetricsRecord> ReadMetricsLog(const std::string& path);

// "step 120/2000 | loss 1.2500 (rot 0.3100 trans 0.5000 ...) | lr 9.70e-05 | 14.2 views/s | 812 MB | eta 4m10s"
// `first_step` is the step this process started from (a resumed run's checkpoint step): the ETA's
// rate is the record's elapsed_seconds over the steps taken since then.
std::string ProgressLine(const MetricsRecord& record, int64_t total_steps, int64_t first_step = 0);

// Peak resident set size of this process in MiB (VmHWM), 0 where /proc is not available.
double PeakResidentMegabytes();

}  // namespace rrr
