// rrr export: a training checkpoint -> release safetensors under the official R^3 names
// (train/export.h), without the optimiser state.
#include <iostream>

#include "rrr/cli/commands.h"
#include "rrr/core/enum_names.h"
#include "train/export.h"

namespace rrr::cli {

void RegisterExport(CLI::App& app) {
  struct Args {
    std::string checkpoint, out;
    ExportDtype dtype = ExportDtype::kF32;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Export a training checkpoint (DIR/checkpoints/ckpt_*.pt) to a safetensors file with the official R^3 key "
      "names (da3. prefix) and the model config in its metadata; drops the optimiser state");
  cmd->add_option("--checkpoint", args->checkpoint, "training checkpoint written by `rrr train`")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "safetensors file to write")->required();
  AddEnumOption(cmd, "--dtype", args->dtype, ExportDtypeNames(), "stored dtype: f32, f16 or bf16");
  cmd->callback([args] {
    const int64_t n = ExportCheckpoint(args->checkpoint, args->out, args->dtype);
    std::cout << "wrote " << args->out << " (" << n << " tensors, " << EnumName(args->dtype, ExportDtypeNames()) << ")"
              << std::endl;
  });
}

}  // namespace rrr::cli
