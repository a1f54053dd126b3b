// eval/confidence_bins: the paper's confidence-versus-error diagnostic (appendix figures "Rotation
// error binned by rotation confidence" and its translation twin): the pairs of `rrr eval-pairs`
// sorted by the head's predicted confidence and cut into bins of equal count, each bin's mean and
// median error. A confidence that ranks errors makes the error fall from the first (least
// confident) bin to the last. Written as CSV and as an SVG plot (two panels, median error per bin
// with the mean as a second line), `rrr eval-pairs --bins N --out DIR`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/pair_metrics.h"

namespace rrr {

struct ConfidenceBin {
  int64_t count = 0;
  double conf_min = 0.0, conf_max = 0.0, conf_mean = 0.0;
  double err_mean_deg = 0.0, err_median_deg = 0.0;
};

// Which confidence and error of a pair are binned.
enum class PairComponent {
  kRotation,     // rot_conf against rot_err_deg
  kTranslation,  // trans_conf against trans_dir_err_deg (pairs whose direction error is undefined left out)
};

// Bins hold consecutive pairs in ascending confidence (ties in input order); with n pairs, bin b
// holds n / bins pairs, the first n % bins bins one more. Fewer pairs than bins give n bins of one.
// InputError for bins < 1; no pairs give no bins.
std::vector<ConfidenceBin> BinErrorsByConfidence(const std::vector<PairErrorRecord>& pairs, PairComponent component,
                                                 int bins);

// "component,bin,count,conf_min,conf_max,conf_mean,err_mean_deg,err_median_deg" rows, both components.
std::string ConfidenceBinsCsv(const std::vector<ConfidenceBin>& rotation,
                              const std::vector<ConfidenceBin>& translation);
// A self-contained SVG document: one panel per component, error (degrees) against the bin.
std::string ConfidenceBinsSvg(const std::vector<ConfidenceBin>& rotation,
                              const std::vector<ConfidenceBin>& translation);
// A markdown table of both components, as `rrr eval-pairs --bins` prints it.
std::string ConfidenceBinsMarkdown(const std::vector<ConfidenceBin>& rotation,
                                   const std::vector<ConfidenceBin>& translation);
// <out_dir>/confidence_bins.csv and confidence_bins.svg, atomically.
void WriteConfidenceBins(const std::vector<ConfidenceBin>& rotation, const std::vector<ConfidenceBin>& translation,
                         const std::string& out_dir);

}  // namespace rrr
