// train/plot_log: draws a metrics log (metrics_log.h) as an image of curves, for `rrr plot-log`.
//
// One panel per series -- every loss term, the learning rate, the throughput and the memory --
// against the optimiser step, each with its own y range written on the axis; loss panels show the
// raw values in light colour and an exponential moving average on top.
#pragma once

#include <string>
#include <vector>

#include "train/metrics_log.h"

namespace rrr {

struct PlotLogOptions {
  int panel_width = 420;   // pixels
  int panel_height = 260;  // pixels
  int columns = 3;
  double smoothing = 0.9;  // EMA factor of the smoothed loss curves (0: none)
};

// Renders `records` and writes a PNG (or any format OpenCV writes, by extension) atomically.
// InputError when there is nothing to draw or the extension is not an image format.
void PlotMetricsLog(const std::vector<MetricsRecord>& records, const std::string& out_path,
                    const PlotLogOptions& options = PlotLogOptions());

}  // namespace rrr
