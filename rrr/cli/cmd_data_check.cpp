// rrr data-check: validates a dataset tree through its reader (data_loaders/data_check.h) and
// prints a summary per sequence; exits non-zero when any problem is found.
#include <iostream>

#include "data_loaders/data_check.h"
#include "data_loaders/registry.h"
#include "rrr/cli/commands.h"
#include "rrr/core/error.h"

namespace rrr::cli {

void RegisterDataCheck(CLI::App& app) {
  auto dataset = std::make_shared<DatasetOptions>();
  auto options = std::make_shared<DataCheckOptions>();
  std::string names;
  for (const std::string& n : DatasetRegistry::Builtin().Names()) names += (names.empty() ? "" : ", ") + n;
  CLI::App* cmd = app.add_subcommand(
      "data-check",
      "Validate a dataset tree before training or evaluation: missing or unreadable files, sequences that cannot "
      "be opened (malformed pose files, pose/image count mismatches), implausible depth (unit errors) and "
      "intrinsics. Prints one line per sequence and every problem; exit code 1 if any problem is found.");
  cmd->add_option("--dataset", dataset->name, "dataset reader: " + names)->required();
  cmd->add_option("--root", dataset->root, "dataset root folder (layout: docs/datasets.md)")->required();
  cmd->add_option("--split", dataset->split, "split to check (per dataset: train, test, ...)")->capture_default_str();
  cmd->add_option("--sequence", dataset->sequences, "check only these sequences (repeatable)");
  cmd->add_option("--param", dataset->params, "reader setting key=value (repeatable; see the reader's docs)");
  cmd->add_option("--max-frames", options->max_frames, "frames loaded per sequence, evenly spread (0 = all)")
      ->capture_default_str();
  cmd->add_option("--max-depth-jump", options->max_depth_jump,
                  "report frames whose median depth is more than this factor off the sequence's")
      ->capture_default_str();
  cmd->callback([dataset, options] {
    const DataCheckReport report = CheckDataset(*dataset, *options);
    std::cout << report.Summary();
    if (report.ProblemCount() > 0) {
      throw Error("data-check found " + std::to_string(report.ProblemCount()) + " problem(s) in " + dataset->name);
    }
  });
}

}  // namespace rrr::cli
