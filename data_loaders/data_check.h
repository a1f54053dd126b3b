// data_loaders/data_check: validation of a dataset tree before a long training or evaluation run
// (`rrr data-check`).
//
// Opens every sequence of a dataset through its reader and reports, per sequence: files that a
// frame refers to but that do not exist, frames that cannot be read (corrupt files, wrong sizes
// or types), sequences that cannot be opened at all (malformed pose files, count mismatches
// between poses and images, ...), and implausible values: depth whose median is outside the
// range expected for a metric dataset (the signature of a unit error: millimetres read as metres
// or the reverse), frames whose median depth jumps by more than `max_depth_jump` from the
// sequence's median, and intrinsics that cannot describe a real camera for the image size.
#pragma once

#include <string>
#include <vector>

#include "data_loaders/dataset.h"

namespace rrr {

struct DataCheckOptions {
  int max_frames = 0;               // frames loaded per sequence, evenly spread (0 = all)
  double min_metric_depth = 0.05;   // metres; a metric sequence's median depth below this is implausible
  double max_metric_depth = 300.0;  // metres; above this is implausible
  double max_depth_jump = 8.0;      // a frame's median depth more than this factor off the sequence's
  double min_valid_fraction = 0.0;  // a frame with less valid depth than this is reported (0 = off)

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct SequenceCheck {
  std::string name;
  std::size_t frames = 0;   // frames the reader lists
  std::size_t checked = 0;  // frames loaded
  std::size_t missing_files = 0;
  std::size_t unreadable = 0;         // frames whose loading failed
  double median_depth = 0.0;          // median over checked frames of each frame's median valid depth
  double valid_fraction = 0.0;        // mean fraction of valid depth pixels
  std::vector<std::string> problems;  // one line each, naming the file or frame
  bool ok() const { return problems.empty(); }
};

struct DataCheckReport {
  std::string dataset;
  std::vector<SequenceCheck> sequences;
  std::size_t ProblemCount() const;
  // One line per sequence, then the problems, then a total line.
  std::string Summary() const;
};

// Throws InputError only when the dataset itself cannot be opened (unknown name, missing root);
// every problem inside a sequence goes into the report.
DataCheckReport CheckDataset(const DatasetOptions& dataset, const DataCheckOptions& options);

}  // namespace rrr
