// rrr/cli/commands: the `rrr` program's subcommands.
//
// Each Register* function declares one subcommand's options and a callback that validates
// them and calls one library function; nothing else lives in the program. Errors are
// thrown as rrr::Error / InputError and turned into a message and exit code by main(); a command
// that ends with another exit status (a run stopped by a signal: 130 / 143) throws ExitStatus.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "rrr/core/options.h"

namespace rrr::cli {

struct ExitStatus {
  int code = 0;
};

// An option whose value is a library enum, given by name: names[i] names the enumerator with value
// i (the library's *Names() list). CLI11 rejects other names, listing the valid ones; --help shows
// them and the default.
template <typename E>
CLI::Option* AddEnumOption(CLI::App* cmd, const std::string& flag, E& value, const std::vector<std::string>& names,
                           const std::string& help) {
  CLI::Option* option = cmd->add_option_function<std::string>(
      flag, [&value, names, flag](const std::string& text) { value = EnumFromName<E>(flag, "", text, names); }, help);
  option->check(CLI::IsMember(names));
  option->default_str(names.at(static_cast<std::size_t>(value)));
  return option;
}

void RegisterEvalTraj(CLI::App& app);
void RegisterModelInfo(CLI::App& app);
void RegisterPlotLog(CLI::App& app);
void RegisterForward(CLI::App& app);
void RegisterEvalDepth(CLI::App& app);
void RegisterEvalPointmap(CLI::App& app);
void RegisterSynth(CLI::App& app);
void RegisterDataCheck(CLI::App& app);
void RegisterSimulateStream(CLI::App& app);
void RegisterReconstruct(CLI::App& app);
void RegisterExport(CLI::App& app);
void RegisterTrain(CLI::App& app);
void RegisterEvalPairs(CLI::App& app);
void RegisterDemo(CLI::App& app);
void RegisterEval(CLI::App& app);
void RegisterConvert(CLI::App& app);
void RegisterView(CLI::App& app);

}  // namespace rrr::cli
