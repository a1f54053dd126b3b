// rrr/cli/help_format: how `rrr --help` lists the subcommands -- grouped by job, one short line each;
// the whole description stays in the subcommand's own --help.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace rrr::cli {

struct SubcommandLine {
  std::string name;
  std::string summary;  // what `rrr --help` prints for it (one line)
};
struct SubcommandGroup {
  std::string title;
  std::vector<SubcommandLine> subcommands;
};

// The subcommands by job, in the order `rrr --help` shows them.
const std::vector<SubcommandGroup>& SubcommandGroups();

class GroupedHelpFormatter : public CLI::Formatter {
 public:
  std::string make_subcommand(const CLI::App* sub) const override;
};

// Puts every subcommand of `app` into its group (an Error naming a subcommand no group lists, or a
// listed one that does not exist) and installs the formatter and a footer on `app` only.
void GroupSubcommands(CLI::App& app);

}  // namespace rrr::cli
