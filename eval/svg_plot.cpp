// eval/svg_plot: SVG line plots (see the header).
#include "eval/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace rrr {

namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

// Text for SVG: the five XML specials escaped.
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string SvgLinePlot(const std::vector<SvgPanel>& panels, int panel_width, int panel_height) {
  const int left = 56, right = 16, top = 26, bottom = 46;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << panel_width * static_cast<int>(panels.size())
      << "\" height=\"" << panel_height << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  char pt[64];
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const SvgPanel& panel = panels[p];
    const double x0 = static_cast<double>(p) * panel_width + left, y0 = top;
    const double w = panel_width - left - right, h = panel_height - top - bottom;
    double x_min = 0.0, x_max = 0.0, y_max = 0.0;
    bool first = true;
    for (const SvgSeries& s : panel.series) {
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (std::isnan(s.y[i])) continue;
        x_min = first ? s.x[i] : std::min(x_min, s.x[i]);
        x_max = first ? s.x[i] : std::max(x_max, s.x[i]);
        y_max = std::max(y_max, s.y[i]);
        first = false;
      }
    }
    if (y_max <= 0.0) y_max = 1.0;
    const double x_span = x_max > x_min ? x_max - x_min : 1.0;
    auto px = [&](double x) { return x_max > x_min ? x0 + w * (x - x_min) / x_span : x0 + w / 2; };
    auto py = [&](double y) { return y0 + h * (1.0 - y / y_max); };
    svg << "<text x=\"" << x0 << "\" y=\"16\">" << Escape(panel.title) << "</text>\n"
        << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << w << "\" height=\"" << h
        << "\" fill=\"none\" stroke=\"#888\"/>\n"
        << "<text x=\"" << x0 - 4 << "\" y=\"" << y0 + 10 << "\" text-anchor=\"end\">" << Number(y_max) << "</text>\n"
        << "<text x=\"" << x0 - 4 << "\" y=\"" << y0 + h << "\" text-anchor=\"end\">0</text>\n"
        << "<text x=\"" << x0 - 40 << "\" y=\"" << y0 + h / 2 << "\" transform=\"rotate(-90 " << x0 - 40 << " "
        << y0 + h / 2 << ")\" text-anchor=\"middle\">" << Escape(panel.y_label) << "</text>\n"
        << "<text x=\"" << x0 + w / 2 << "\" y=\"" << y0 + h + 32 << "\" text-anchor=\"middle\">"
        << Escape(panel.x_label) << "</text>\n";
    if (!panel.series.empty()) {
      const SvgSeries& s = panel.series[0];
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const std::string tick = i < panel.x_ticks.size() ? panel.x_ticks[i] : Number(s.x[i]);
        svg << "<text x=\"" << px(s.x[i]) << "\" y=\"" << y0 + h + 14 << "\" text-anchor=\"middle\">" << Escape(tick)
            << "</text>\n";
      }
    }
    double legend_y = y0 + 14;
    for (const SvgSeries& s : panel.series) {
      svg << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"2\" points=\"";
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (std::isnan(s.y[i])) continue;
        std::snprintf(pt, sizeof(pt), "%.1f,%.1f ", px(s.x[i]), py(s.y[i]));
        svg << pt;
      }
      svg << "\"/>\n";
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (std::isnan(s.y[i])) continue;
        std::snprintf(pt, sizeof(pt), "cx=\"%.1f\" cy=\"%.1f\"", px(s.x[i]), py(s.y[i]));
        svg << "<circle " << pt << " r=\"3\" fill=\"" << s.colour << "\"/>\n";
      }
      if (!s.name.empty()) {
        svg << "<text x=\"" << x0 + w - 6 << "\" y=\"" << legend_y << "\" text-anchor=\"end\" fill=\"" << s.colour
            << "\">" << Escape(s.name) << "</text>\n";
        legend_y += 14;
      }
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace rrr
