// rrr: one program, one subcommand per job. `rrr --help` lists them.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "rrr/cli/commands.h"
#include "rrr/cli/help_format.h"
#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/core/process_memory.h"
#include "rrr/core/version.h"
#include "rrr/model/compute_threads.h"

int main(int argc, char** argv) {
  rrr::RetainFreedMemory();  // before the first large allocation (rrr/core/process_memory.h)
  CLI::App app{"rrr: streaming feed-forward 3D reconstruction by relative-pose regression (R^3)"};
  app.set_version_flag("--version", std::string("rrr ") + rrr::Version());
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "debug, info, warning, error or silent")->capture_default_str();
  app.require_subcommand(1);
  app.fallthrough();
  // LibTorch starts with one intra-op thread here; every non-BLAS op would run on one core.
  // SetComputeThreads also keeps OpenBLAS's own pool from fighting LibTorch's for the cores.
  int threads = 0;
  app.add_option("--threads", threads, "LibTorch intra-op threads (0 = one per core)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.parse_complete_callback([&] {
    rrr::SetLogLevel(rrr::ParseLogLevel(log_level));
    rrr::SetComputeThreads(threads);
  });

  // Registered in the order of `rrr --help`'s groups (rrr/cli/help_format.cpp).
  rrr::cli::RegisterReconstruct(app);
  rrr::cli::RegisterDemo(app);
  rrr::cli::RegisterView(app);
  rrr::cli::RegisterConvert(app);
  rrr::cli::RegisterTrain(app);
  rrr::cli::RegisterExport(app);
  rrr::cli::RegisterModelInfo(app);
  rrr::cli::RegisterForward(app);
  rrr::cli::RegisterEval(app);
  rrr::cli::RegisterEvalTraj(app);
  rrr::cli::RegisterEvalDepth(app);
  rrr::cli::RegisterEvalPointmap(app);
  rrr::cli::RegisterEvalPairs(app);
  rrr::cli::RegisterPlotLog(app);
  rrr::cli::RegisterSynth(app);
  rrr::cli::RegisterDataCheck(app);
  rrr::cli::RegisterSimulateStream(app);
  rrr::cli::GroupSubcommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rrr::cli::ExitStatus& e) {
    return e.code;
  } catch (const rrr::Error& e) {
    std::fprintf(stderr, "rrr: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rrr: unexpected error: %s\n", e.what());
    return 2;
  }
  return 0;
}
