// eval/confidence_bins: errors binned by predicted confidence (see the header).
#include "eval/confidence_bins.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "eval/svg_plot.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {

std::vector<ConfidenceBin> BinErrorsByConfidence(const std::vector<PairErrorRecord>& pairs, PairComponent component,
                                                 int bins) {
  if (bins < 1) throw InputError("option", "--bins", "must be >= 1", "a number of bins");
  const bool rotation = component == PairComponent::kRotation;
  std::vector<std::pair<double, double>> conf_err;
  for (const PairErrorRecord& p : pairs) {
    const double err = rotation ? p.rot_err_deg : p.trans_dir_err_deg;
    if (std::isnan(err)) continue;
    conf_err.emplace_back(rotation ? p.rot_conf : p.trans_conf, err);
  }
  std::stable_sort(conf_err.begin(), conf_err.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t n = conf_err.size();
  const std::size_t count = std::min<std::size_t>(n, static_cast<std::size_t>(bins));
  std::vector<ConfidenceBin> out;
  std::size_t begin = 0;
  for (std::size_t b = 0; b < count; ++b) {
    const std::size_t size = n / count + (b < n % count ? 1 : 0);
    ConfidenceBin bin;
    bin.count = static_cast<int64_t>(size);
    bin.conf_min = conf_err[begin].first;
    bin.conf_max = conf_err[begin + size - 1].first;
    std::vector<double> errors;
    double conf_sum = 0.0, err_sum = 0.0;
    for (std::size_t i = begin; i < begin + size; ++i) {
      conf_sum += conf_err[i].first;
      err_sum += conf_err[i].second;
      errors.push_back(conf_err[i].second);
    }
    bin.conf_mean = conf_sum / static_cast<double>(size);
    bin.err_mean_deg = err_sum / static_cast<double>(size);
    bin.err_median_deg = Median(errors);
    out.push_back(bin);
    begin += size;
  }
  return out;
}

namespace {

// Calls row(component name, bin index, bin) for every bin, the rotation bins first.
template <typename Row>
void ForEachBin(const std::vector<ConfidenceBin>& rotation, const std::vector<ConfidenceBin>& translation, Row row) {
  for (std::size_t b = 0; b < rotation.size(); ++b) row("rotation", b, rotation[b]);
  for (std::size_t b = 0; b < translation.size(); ++b) row("translation", b, translation[b]);
}

}  // namespace

std::string ConfidenceBinsCsv(const std::vector<ConfidenceBin>& rotation,
                              const std::vector<ConfidenceBin>& translation) {
  std::ostringstream csv;
  csv << "component,bin,count,conf_min,conf_max,conf_mean,err_mean_deg,err_median_deg\n";
  char line[256];
  ForEachBin(rotation, translation, [&](const char* name, std::size_t b, const ConfidenceBin& x) {
    std::snprintf(line, sizeof(line), "%s,%zu,%lld,%.9g,%.9g,%.9g,%.9g,%.9g\n", name, b,
                  static_cast<long long>(x.count), x.conf_min, x.conf_max, x.conf_mean, x.err_mean_deg,
                  x.err_median_deg);
    csv << line;
  });
  return csv.str();
}

std::string ConfidenceBinsSvg(const std::vector<ConfidenceBin>& rotation,
                              const std::vector<ConfidenceBin>& translation) {
  std::vector<SvgPanel> panels;
  const std::pair<const char*, const std::vector<ConfidenceBin>*> kinds[] = {
      {"rotation error by rotation confidence", &rotation},
      {"translation direction error by translation confidence", &translation}};
  for (const auto& [title, bins] : kinds) {
    SvgPanel panel;
    panel.title = title;
    panel.x_label = "confidence bin, low to high (tick: mean confidence)";
    panel.y_label = "error (deg)";
    SvgSeries median{"median", "#1f77b4", {}, {}}, mean{"mean", "#ff7f0e", {}, {}};
    char tick[32];
    for (std::size_t b = 0; b < bins->size(); ++b) {
      median.x.push_back(static_cast<double>(b));
      median.y.push_back((*bins)[b].err_median_deg);
      mean.x.push_back(static_cast<double>(b));
      mean.y.push_back((*bins)[b].err_mean_deg);
      std::snprintf(tick, sizeof(tick), "%.2g", (*bins)[b].conf_mean);
      panel.x_ticks.push_back(tick);
    }
    panel.series = {median, mean};
    panels.push_back(panel);
  }
  return SvgLinePlot(panels);
}

std::string ConfidenceBinsMarkdown(const std::vector<ConfidenceBin>& rotation,
                                   const std::vector<ConfidenceBin>& translation) {
  std::ostringstream md;
  md << "| component | bin | pairs | confidence (min .. max) | mean error (deg) | median error (deg) |\n"
     << "|---|---:|---:|---|---:|---:|\n";
  char line[256];
  ForEachBin(rotation, translation, [&](const char* name, std::size_t b, const ConfidenceBin& x) {
    std::snprintf(line, sizeof(line), "| %s | %zu | %lld | %.4g .. %.4g | %.3f | %.3f |\n", name, b,
                  static_cast<long long>(x.count), x.conf_min, x.conf_max, x.err_mean_deg, x.err_median_deg);
    md << line;
  });
  return md.str();
}

void WriteConfidenceBins(const std::vector<ConfidenceBin>& rotation, const std::vector<ConfidenceBin>& translation,
                         const std::string& out_dir) {
  CreateDirectories(out_dir);
  WriteFileAtomic(out_dir + "/confidence_bins.csv", ConfidenceBinsCsv(rotation, translation));
  WriteFileAtomic(out_dir + "/confidence_bins.svg", ConfidenceBinsSvg(rotation, translation));
}

}  // namespace rrr
