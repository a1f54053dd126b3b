// tests/bench/train_step_bench: training-step time and memory of a config on this machine.
//
// Runs `--steps` optimiser steps of the config's training (train/trainer.h, the same code as
// `rrr train`, into a temporary run folder) and reports the median and mean step time after
// `--warmup` steps, the training throughput in views/s, and the process's peak resident memory
// (and the CUDA allocator's peak on a GPU). Output: a table, and --json FILE.
#include <sys/resource.h>
#include <unistd.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "rrr/core/process_memory.h"
#include "rrr/model/compute_threads.h"
#include "train/train_options.h"
#include "train/trainer.h"

int main(int argc, char** argv) {
  rrr::RetainFreedMemory();  // as the rrr program does (rrr/core/process_memory.h)
  CLI::App app("Training-step time and memory of a training config");
  std::string config = "configs/train/tiny_synthetic.yaml", json_path;
  std::vector<std::string> overrides;
  int64_t steps = 20, warmup = 3;
  int threads = 0, blas_threads = 1;
  app.add_option("--config", config, "training config YAML")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--set", overrides, "override a config field, name=value (repeatable)");
  app.add_option("--steps", steps, "optimiser steps to run")
      ->check(CLI::Range(int64_t{2}, int64_t{100000}))
      ->capture_default_str();
  app.add_option("--warmup", warmup, "first steps left out of the statistics")->capture_default_str();
  app.add_option("--threads", threads, "intra-op threads (0 = all cores)");
  app.add_option("--blas-threads", blas_threads,
                 "OpenBLAS threads (see rrr/model/compute_threads.h; a config's threads > 0 sets it back to 1)")
      ->capture_default_str();
  app.add_option("--json", json_path, "also write the results as JSON");
  CLI11_PARSE(app, argc, argv);
  rrr::SetComputeThreads(threads, blas_threads);

  overrides.push_back("steps=" + std::to_string(steps));
  overrides.push_back("log.progress=false");
  overrides.push_back("checkpoint.every=1000000");
  const rrr::TrainOptions options = rrr::LoadTrainOptions(config, overrides);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rrr_train_step_bench_" + std::to_string(::getpid()));
  rrr::TrainerControls controls;
  controls.out_dir = dir.string();
  controls.stop_after_step = steps;
  const rrr::TrainerResult result = rrr::RunTraining(options, controls);
  std::filesystem::remove_all(dir);

  std::vector<double> times(result.step_seconds.begin() + std::min<int64_t>(warmup, steps - 1),
                            result.step_seconds.end());
  std::sort(times.begin(), times.end());
  const double median = times[times.size() / 2];
  const double mean = std::accumulate(times.begin(), times.end(), 0.0) / static_cast<double>(times.size());
  const double total = std::accumulate(result.step_seconds.begin(), result.step_seconds.end(), 0.0);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_rss_gb = usage.ru_maxrss / 1024.0 / 1024.0;
  const double views_per_second = static_cast<double>(result.views_seen) / total;

  std::printf("config %s, device %s, %d threads\n", config.c_str(), options.device.c_str(), torch::get_num_threads());
  std::printf("trainable parameters %lld of %lld\n", static_cast<long long>(result.trainable_parameters),
              static_cast<long long>(result.total_parameters));
  std::printf("steps %lld (statistics over the last %zu): median %.4f s, mean %.4f s per step\n",
              static_cast<long long>(steps), times.size(), median, mean);
  std::printf("throughput %.2f views/s, peak RSS %.3f GB\n", views_per_second, peak_rss_gb);
  nlohmann::json j = {{"config", config},
                      {"device", options.device},
                      {"threads", torch::get_num_threads()},
                      {"steps", steps},
                      {"median_step_seconds", median},
                      {"mean_step_seconds", mean},
                      {"views_per_second", views_per_second},
                      {"peak_rss_gb", peak_rss_gb},
                      {"trainable_parameters", result.trainable_parameters}};
  if (options.device == "cuda") {
    std::printf("(CUDA peak memory is not read through LibTorch 1.13's C++ API here; see nvidia-smi)\n");
  }
  if (!json_path.empty()) std::ofstream(json_path) << j.dump(2) << "\n";
  return 0;
}
