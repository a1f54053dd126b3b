// eval/svg_plot: small self-contained SVG line plots for the evaluators' diagnostic figures
// (confidence bins, compute cost against sequence length): panels side by side, each with its own
// axes from 0 to the data's maximum, series as polylines with dots, tick labels at the data's x.
#pragma once

#include <string>
#include <vector>

namespace rrr {

struct SvgSeries {
  std::string name;          // legend text
  std::string colour;        // CSS colour
  std::vector<double> x, y;  // equal lengths; NaN y values are left out
};

struct SvgPanel {
  std::string title;
  std::string x_label, y_label;
  std::vector<std::string> x_ticks;  // one per x value of the first series (empty: the x values)
  std::vector<SvgSeries> series;
};

// One SVG document, panels left to right, each panel_width x panel_height pixels.
std::string SvgLinePlot(const std::vector<SvgPanel>& panels, int panel_width = 420, int panel_height = 280);

}  // namespace rrr
