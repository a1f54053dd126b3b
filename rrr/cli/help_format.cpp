// rrr/cli/help_format: the grouped, one-line-per-subcommand listing of `rrr --help`.
#include "rrr/cli/help_format.h"

#include <set>
#include <sstream>

#include "rrr/core/error.h"

namespace rrr::cli {

const std::vector<SubcommandGroup>& SubcommandGroups() {
  static const std::vector<SubcommandGroup> groups = {
      {"Reconstruct",
       {{"reconstruct", "poses, depth, points and hand-offs from images, a video or a camera"},
        {"demo", "reconstruct a rendered sequence with the bundled model and score it"},
        {"view", "show a reconstruction (finished or being written) in the browser"},
        {"convert", "make COLMAP, nerfstudio, PLY or glTF files from a reconstruction"}}},
      {"Train and deploy",
       {{"train", "train R^3 from a YAML config (one process or c10d ranks)"},
        {"export", "turn a training checkpoint into a safetensors file"},
        {"model-info", "parameter counts of a model config"},
        {"forward", "run the network on a tensor file and write every output"}}},
      {"Evaluate",
       {{"eval", "run a benchmark or a table of the paper"},
        {"eval-traj", "trajectory error (ATE, RPE) against ground truth"},
        {"eval-depth", "video-depth metrics against ground truth"},
        {"eval-pointmap", "point-map accuracy, completeness and normal consistency"},
        {"eval-pairs", "pairwise relative-pose accuracy and confidence ranking"},
        {"plot-log", "draw a training metrics log as curves"}}},
      {"Data and developer tools",
       {{"synth", "render a synthetic sequence with exact depth and poses"},
        {"data-check", "validate a dataset tree before training or evaluation"},
        {"simulate-stream", "replay a trajectory as noisy edges through the streaming back-end"}}},
  };
  return groups;
}

std::string GroupedHelpFormatter::make_subcommand(const CLI::App* sub) const {
  std::string summary = sub->get_description();
  for (const SubcommandGroup& group : SubcommandGroups()) {
    for (const SubcommandLine& line : group.subcommands) {
      if (line.name == sub->get_name()) summary = line.summary;
    }
  }
  std::stringstream out;
  CLI::detail::format_help(out, sub->get_display_name(true), summary, get_column_width());
  return out.str();
}

void GroupSubcommands(CLI::App& app) {
  std::set<std::string> listed;
  for (const SubcommandGroup& group : SubcommandGroups()) {
    for (const SubcommandLine& line : group.subcommands) {
      const std::string& name = line.name;
      CLI::App* sub = nullptr;
      try {
        sub = app.get_subcommand(name);
      } catch (const CLI::OptionNotFound&) {
        throw Error("rrr --help lists subcommand '" + name + "', which is not registered");
      }
      sub->group(group.title);
      listed.insert(name);
    }
  }
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (listed.count(sub->get_name()) == 0) {
      throw Error("subcommand '" + sub->get_name() + "' is in no group of rrr/cli/help_format.cpp");
    }
  }
  app.formatter(std::make_shared<GroupedHelpFormatter>());
  // Set after the subcommands exist, so that they do not inherit it.
  app.footer("Run rrr SUBCOMMAND --help for a subcommand's options. Documentation: docs/ (README.md lists it).");
}

}  // namespace rrr::cli
