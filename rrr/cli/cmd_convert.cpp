// rrr convert: the hand-off files (COLMAP model with tracks, nerfstudio transforms.json, point
// cloud) made afresh from the per-frame files of a finished or stopped output folder (rrr/export).
#include <cstdio>

#include "rrr/cli/commands.h"
#include "rrr/core/options.h"
#include "rrr/export/exporters.h"

namespace rrr::cli {

void RegisterConvert(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  auto in = std::make_shared<std::string>();
  auto overrides = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Make a hand-off file from an output folder of `rrr reconstruct` (its camera/, depth/, conf/ and color/ "
      "files): a COLMAP model whose points have tracks, nerfstudio's transforms.json, points.ply, or a glTF "
      "scene (scene.glb: points, camera frustums, trajectory) (docs/outputs.md)");
  cmd->add_option("--in", *in, "output folder of rrr reconstruct / rrr demo")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddEnumOption(cmd, "--to", options->to, ExportTargetNames(), "colmap, nerfstudio, ply or glb")->required();
  cmd->add_option(
      "--out", options->out,
      "where to write (default: IN/colmap/, IN/transforms.json, IN/points.ply or IN/scene.glb, replacing the "
      "run's)");
  cmd->add_option("--set", *overrides,
                  "name=value (repeatable): colmap_format (text / binary), colmap_tracks.{stride, window, "
                  "depth_tolerance, confidence_quantile, max_reprojection_error, min_track_length, max_points}, "
                  "point_confidence_quantile, point_stride, glb_scene.{max_points, max_frustums, frustum_size} (the "
                  "names of options.yaml's output.*)");
  cmd->callback([options, in, overrides] {
    ApplyOverrides(VisitOf(*options), *overrides);
    const ConvertResult r = ConvertOutputFolder(*in, *options);
    if (options->to == ExportTarget::kColmap) {
      std::printf(
          "%s: %lld images, %lld points, %lld observations, mean track length %.2f, mean reprojection error "
          "%.3f px\n",
          r.path.c_str(), static_cast<long long>(r.frames), static_cast<long long>(r.points),
          static_cast<long long>(r.tracks.observations), r.tracks.mean_track_length, r.tracks.mean_reprojection_error);
    } else if (options->to == ExportTarget::kNerfstudio) {
      std::printf("%s: %lld frames\n", r.path.c_str(), static_cast<long long>(r.frames));
    } else if (options->to == ExportTarget::kGlb) {
      std::printf("%s: %lld points, %lld cameras, %.2f MB\n", r.path.c_str(), static_cast<long long>(r.points),
                  static_cast<long long>(r.frames), r.bytes / 1e6);
    } else {
      std::printf("%s: %lld points from %lld frames\n", r.path.c_str(), static_cast<long long>(r.points),
                  static_cast<long long>(r.frames));
    }
  });
}

}  // namespace rrr::cli
