// data_loaders/data_check: per-sequence validation of a dataset tree.
#include "data_loaders/data_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "data_loaders/registry.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

std::string Format(const char* fmt, double a) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), fmt, a);
  return buffer;
}

// Why the intrinsics cannot describe a camera of this image size, or "".
std::string IntrinsicsProblem(const PinholeIntrinsics& k, int width, int height) {
  if (!(k.fx > 0.1 * width && k.fx < 20.0 * width && k.fy > 0.1 * width && k.fy < 20.0 * width)) {
    return "focal length " + Format("%.4g", k.fx) + "/" + Format("%.4g", k.fy) + " px implausible for width " +
           std::to_string(width);
  }
  if (k.fx / k.fy > 2.0 || k.fy / k.fx > 2.0) return "fx/fy ratio implausible";
  if (!(k.cx >= 0 && k.cx <= width && k.cy >= 0 && k.cy <= height)) {
    return "principal point (" + Format("%.4g", k.cx) + ", " + Format("%.4g", k.cy) + ") outside the " +
           std::to_string(width) + "x" + std::to_string(height) + " image";
  }
  return "";
}

SequenceCheck CheckSequence(const Dataset& dataset, const std::string& name, const DataCheckOptions& o) {
  SequenceCheck check;
  check.name = name;
  SequencePtr seq;
  try {
    seq = dataset.OpenSequence(name);
  } catch (const Error& e) {
    check.problems.push_back(std::string("cannot open: ") + e.what());
    return check;
  }
  check.frames = seq->size();
  if (seq->empty()) check.problems.push_back("no frames");
  for (const FrameRecord& rec : seq->records()) {
    for (const auto& [role, path] : rec.files) {
      if (!std::filesystem::exists(path)) {
        ++check.missing_files;
        check.problems.push_back("frame " + rec.name + ": missing " + role + " file " + path);
      }
    }
  }
  std::vector<std::size_t> indices;
  const std::size_t n = seq->size();
  const std::size_t want = o.max_frames > 0 ? std::min<std::size_t>(n, o.max_frames) : n;
  for (std::size_t i = 0; i < want; ++i)
    indices.push_back(want == n ? i : i * (n - 1) / std::max<std::size_t>(1, want - 1));
  std::vector<double> frame_medians;
  std::vector<std::string> frame_names;
  double valid_sum = 0;
  for (std::size_t i : indices) {
    Frame f;
    try {
      f = seq->LoadFrame(i);
    } catch (const Error& e) {
      ++check.unreadable;
      check.problems.push_back("frame " + seq->record(i).name + ": unreadable: " + e.what());
      continue;
    }
    ++check.checked;
    if (f.has_intrinsics) {
      const std::string problem = IntrinsicsProblem(f.intrinsics, f.width(), f.height());
      if (!problem.empty()) check.problems.push_back("frame " + f.name + ": " + problem);
    }
    if (f.depth.empty()) {
      if (seq->info().has_depth) check.problems.push_back("frame " + f.name + ": no depth");
      continue;
    }
    std::vector<double> valid;
    for (int r = 0; r < f.depth.rows; ++r) {
      const float* d = f.depth.ptr<float>(r);
      for (int c = 0; c < f.depth.cols; ++c)
        if (d[c] > 0) valid.push_back(d[c]);
    }
    const double fraction = static_cast<double>(valid.size()) / std::max<std::size_t>(1, f.depth.total());
    valid_sum += fraction;
    if (fraction < o.min_valid_fraction) {
      check.problems.push_back("frame " + f.name + ": only " + Format("%.1f", 100 * fraction) + "% valid depth");
    }
    if (valid.empty()) continue;
    frame_medians.push_back(Median(valid));
    frame_names.push_back(f.name);
  }
  check.valid_fraction = check.checked ? valid_sum / check.checked : 0.0;
  check.median_depth = Median(frame_medians);
  if (!frame_medians.empty() && seq->info().metric &&
      (check.median_depth < o.min_metric_depth || check.median_depth > o.max_metric_depth)) {
    check.problems.push_back("median depth " + Format("%.4g", check.median_depth) + " m is outside the plausible " +
                             Format("%.3g", o.min_metric_depth) + ".." + Format("%.4g", o.max_metric_depth) +
                             " m of a metric dataset (unit error?)");
  }
  for (std::size_t i = 0; i < frame_medians.size(); ++i) {
    const double ratio = frame_medians[i] / check.median_depth;
    if (ratio > o.max_depth_jump || ratio < 1.0 / o.max_depth_jump) {
      check.problems.push_back("frame " + frame_names[i] + ": median depth " + Format("%.4g", frame_medians[i]) +
                               " is " + Format("%.3g", ratio) + "x the sequence's (unit error?)");
    }
  }
  return check;
}

}  // namespace

void DataCheckOptions::Visit(OptionVisitor& v) {
  v.Field("max_frames", max_frames, "frames loaded per sequence, evenly spread (0 = all)");
  v.Field("min_metric_depth", min_metric_depth, "lowest plausible median depth of a metric sequence, metres");
  v.Field("max_metric_depth", max_metric_depth, "highest plausible median depth of a metric sequence, metres");
  v.Field("max_depth_jump", max_depth_jump,
          "largest plausible factor between a frame's and the sequence's median depth");
  v.Field("min_valid_fraction", min_valid_fraction, "report frames with less valid depth than this (0 = off)");
}

void DataCheckOptions::Check() const {
  RequireOption(max_frames >= 0, "max_frames", "is negative", ">= 0");
  RequireOption(min_metric_depth > 0 && max_metric_depth > min_metric_depth, "max_metric_depth", "range is empty",
                "0 < min_metric_depth < max_metric_depth");
  RequireOption(max_depth_jump > 1, "max_depth_jump", "must exceed 1", "> 1");
  RequireOption(min_valid_fraction >= 0 && min_valid_fraction <= 1, "min_valid_fraction", "out of range", "0..1");
}

std::size_t DataCheckReport::ProblemCount() const {
  std::size_t n = 0;
  for (const SequenceCheck& s : sequences) n += s.problems.size();
  return n;
}

std::string DataCheckReport::Summary() const {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-40s %7s %7s %7s %10s %12s %7s  %s\n", "sequence", "frames", "checked", "missing",
                "unreadable", "median_depth", "valid%", "status");
  out += line;
  for (const SequenceCheck& s : sequences) {
    std::snprintf(line, sizeof(line), "%-40s %7zu %7zu %7zu %10zu %12.4g %7.1f  %s\n", s.name.c_str(), s.frames,
                  s.checked, s.missing_files, s.unreadable, s.median_depth, 100 * s.valid_fraction,
                  s.ok() ? "ok" : (std::to_string(s.problems.size()) + " problem(s)").c_str());
    out += line;
  }
  for (const SequenceCheck& s : sequences)
    for (const std::string& p : s.problems) out += "  " + s.name + ": " + p + "\n";
  std::size_t bad = 0;
  for (const SequenceCheck& s : sequences) bad += s.ok() ? 0 : 1;
  out += dataset + ": " + std::to_string(sequences.size()) + " sequence(s), " + std::to_string(bad) +
         " with problems, " + std::to_string(ProblemCount()) + " problem(s) in total\n";
  return out;
}

DataCheckReport CheckDataset(const DatasetOptions& dataset_options, const DataCheckOptions& options) {
  options.Check();
  const DatasetPtr dataset = OpenDataset(dataset_options);
  DataCheckReport report;
  report.dataset = dataset_options.name;
  for (const std::string& name : dataset->ListSequences())
    report.sequences.push_back(CheckSequence(*dataset, name, options));
  return report;
}

}  // namespace rrr
