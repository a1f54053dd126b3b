// eval/paper_tables: `rrr eval --table NAME` -- every benchmark of one table of the R^3 paper, run
// under the paper's protocol (the runners' defaults, docs/benchmarks.md) over one data root, and
// one markdown table in the paper's layout with the paper's published R^3 values beside this run's.
//
// Data root: one folder per dataset, named as PaperTableDatasetFolder says (ROOT/sintel is
// MPI-Sintel's training folder, ROOT/tum the TUM RGB-D sequences, ...). A benchmark whose folder is
// absent is listed as skipped; a present folder that cannot be read is an error, as in
// `rrr eval --benchmark`. Runs: OUT/<row>/<benchmark>/ holds each benchmark's own results.json,
// results.md and per-sequence files; OUT/table.md and OUT/table.json the table.
//
// Rows: the main tables have one row, the run's settings (its --mode picks the paper's streaming or
// full-context row for comparison); the ablation tables one row per variant of the paper (top-K,
// all-reference, + PGO; the novelty threshold tau), each a set of reconstruct overrides on top of
// the run's. Values are read from each benchmark's results.json (PaperTableColumn::value).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "eval/benchmark_reconstruct.h"

namespace rrr {

struct PaperTableColumn {
  std::string benchmark;  // rrr eval benchmark name
  std::string group;      // dataset header, e.g. "Sintel"
  std::string header;     // metric header, e.g. "ATE"
  // Path into the benchmark's results.json: keys and array indices separated by '/', '*' = the mean
  // over the array's elements ("ate", "lengths/0/acc", "settings/*/success_rate").
  std::string value;
  int decimals = 3;
};

struct PaperTableRow {
  std::string name;                              // "R^3", "Top-1", "tau 0.96"
  std::vector<std::string> overrides;            // reconstruct options of this variant ("stream.aggregation.top_k=1")
  std::optional<ReconstructionMode> mode;        // unset: the run's --mode
  std::vector<double> paper;                     // published values per column (NaN: not reported)
  std::vector<double> paper_full;                // the full-context row where the paper has one (else empty)
  std::vector<std::string> benchmark_sets = {};  // "benchmark:option=value" options of this row's runs only
};

struct PaperTable {
  std::string name;                         // pose, pointmap, ...
  std::string title;                        // the paper's caption, shortened
  std::string label;                        // tab:pose_online
  std::vector<std::string> benchmark_sets;  // "benchmark:option=value" options of this table's runs
  std::vector<PaperTableColumn> columns;
  std::vector<PaperTableRow> rows;
};

// pose, pointmap, video-depth, long-sequence, dl3dv, robustness, aggregation-ablation,
// threshold-ablation.
std::vector<std::string> PaperTableNames();
PaperTable PaperTableByName(const std::string& name);  // InputError for an unknown name

// The folder of ROOT that holds `benchmark`'s dataset ("sintel", "tum", "scannet", ...).
std::string PaperTableDatasetFolder(const std::string& benchmark);

struct PaperTableRequest {
  std::string table;
  std::string root;         // one folder per dataset (PaperTableDatasetFolder)
  std::string predictions;  // instead of a checkpoint: PRED/<row>/<benchmark>/ per benchmark
  std::string out;
  BenchmarkReconstructOptions reconstruct;  // checkpoint, model config, mode, preset, overrides
};

struct PaperTableCell {
  bool present = false;
  double value = 0.0;
};
struct PaperTableRun {
  PaperTable table;
  ReconstructionMode mode = ReconstructionMode::kStream;  // the run's mode
  std::vector<std::vector<PaperTableCell>> values;        // [row][column]
  std::vector<std::string> skipped;                       // "benchmark: reason", in table order
};

// Runs every benchmark of the table (each once per row), writes OUT/table.{md,json}, returns the run.
PaperTableRun RunPaperTable(const PaperTableRequest& request);
std::string PaperTableMarkdown(const PaperTableRun& run);

// The value at `path` of a results.json document (PaperTableColumn::value); present = false when
// a key is missing or a value is not a number (a benchmark row that was not evaluated).
PaperTableCell ResultsValue(const std::string& results_json_text, const std::string& path);

}  // namespace rrr
