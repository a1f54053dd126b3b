// rrr plot-log: draws a training run's metrics log (metrics.jsonl, train/metrics_log.h) as curves
// in an image (train/plot_log.h).
#include <iostream>

#include "rrr/cli/commands.h"
#include "train/metrics_log.h"
#include "train/plot_log.h"

namespace rrr::cli {

void RegisterPlotLog(CLI::App& app) {
  struct Args {
    std::string log, out;
    int columns = 3;
    double smoothing = 0.9;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "plot-log",
      "Draw a training metrics log (JSONL written by `rrr train`) as curves: one panel per loss term, learning "
      "rate, gradient norm, throughput and memory, against the optimiser step");
  cmd->add_option("--log", args->log, "metrics log (DIR/metrics.jsonl of a training run)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "image to write; the extension picks the format (.png, .jpg)")->required();
  cmd->add_option("--columns", args->columns, "panels per row")->check(CLI::Range(1, 12))->capture_default_str();
  cmd->add_option("--smoothing", args->smoothing, "EMA factor of the smoothed loss curves (0: raw only)")
      ->check(CLI::Range(0.0, 0.999))
      ->capture_default_str();
  cmd->callback([args] {
    const std::vector<MetricsRecord> records = ReadMetricsLog(args->log);
    PlotLogOptions options;
    options.columns = args->columns;
    options.smoothing = args->smoothing;
    PlotMetricsLog(records, args->out, options);
    std::cout << "wrote " << args->out << " (" << records.size() << " records, steps " << records.front().step << ".."
              << records.back().step << ")" << std::endl;
  });
}

}  // namespace rrr::cli
