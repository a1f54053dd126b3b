// rrr demo: the README's main job -- render a seeded synthetic sequence, reconstruct it with a
// checkpoint (by default the one bundled in models/) and print the trajectory error next to the
// identity and chaining baselines, and the pair head's rotation error forwards and backwards
// (eval/synthetic_demo.h).
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "eval/synthetic_demo.h"
#include "rrr/cli/commands.h"

#ifndef RRR_BUNDLED_CHECKPOINT
#define RRR_BUNDLED_CHECKPOINT "models/r3_tiny_synthetic.safetensors"
#endif

namespace rrr::cli {

void RegisterDemo(CLI::App& app) {
  auto options = std::make_shared<SyntheticDemoOptions>();
  options->checkpoint = RRR_BUNDLED_CHECKPOINT;
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Render a seeded synthetic sequence, reconstruct it with `rrr reconstruct`'s pipeline and print its "
      "trajectory error (ATE after Sim(3) alignment) against the ground truth, next to the identity and chaining "
      "baselines, and the network's pairwise rotation error on the sequence forwards and played backwards. No "
      "download needed: the default checkpoint is the one bundled in models/");
  cmd->add_option("--out", options->out_dir, "output folder: sequence/ (input) and reconstruction/ (outputs)")
      ->required();
  cmd->add_option("--checkpoint", options->checkpoint, "R^3 safetensors checkpoint")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--model-config", options->model_config, "model config (default: stored in the checkpoint)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", options->seed, "scene seed (the bundled model was trained on seeds 0..511)")
      ->capture_default_str();
  cmd->add_option("--frames", options->frames, "frames to render")->capture_default_str();
  AddEnumOption(cmd, "--mode", options->mode, ReconstructionModeNames(), "stream or full");
  cmd->add_option(
         "--preset", options->preset,
         "stream preset (rrr reconstruct --help); short-context (8 context frames and the new one, a new segment "
         "every 30 frames) suits models trained on short clips, such as the bundled one (up to 9 views); paper for "
         "models trained on longer clips")
      ->capture_default_str();
  cmd->add_option("--set", options->overrides, "override a reconstruction option, name=value (repeatable)");
  cmd->add_flag("--metric-depth", options->metric_depth,
                "anchor the reconstruction to the rendered depth maps (rrr reconstruct --metric-depth "
                "sequence/depth) and report its scale against the ground truth (1 = metres) and its ATE without "
                "scale alignment (SE(3)), of the whole run and of each segment alone");
  cmd->add_flag("--align-edges", options->align_edges,
                "with --metric-depth: align every edge to the two frames' depth maps by dense RGB-D alignment "
                "(stream.metric.align_edges; beyond the paper) before the back-end fuses them");
  cmd->add_flag("--known-intrinsics", options->known_intrinsics,
                "reconstruct with the rendered camera's intrinsics (rrr reconstruct --intrinsics), as an RGB-D "
                "camera's calibration gives them, instead of the predicted focal");
  cmd->add_flag("--reverse", options->reverse,
                "render the sequence played backwards, so the camera circles the room the other way round from "
                "the training scenes' (a model that reads the images does as well)");
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([options, json] {
    const SyntheticDemoResult r = RunSyntheticDemo(*options);
    if (*json) {
      nlohmann::json j = {{"frames", r.frames},
                          {"reversed", options->reverse},
                          {"accepted", r.accepted},
                          {"ate_rmse", r.reconstruction.ate.rmse},
                          {"chaining_ate_rmse", r.chaining.ate.rmse},
                          {"identity_ate_rmse", r.identity_ate_rmse},
                          {"rpe_rot_rmse_deg", r.reconstruction.rpe_rot_deg.rmse},
                          {"chaining_rpe_rot_rmse_deg", r.chaining.rpe_rot_deg.rmse},
                          {"reconstruct_seconds", r.reconstruct_seconds}};
      // eval-pairs' JSON object, with the clips' shape.
      auto pairs_json = [&r](const PairEvaluationResult& pairs) {
        nlohmann::json p = nlohmann::json::parse(PairEvaluationJson(pairs));
        p["views"] = r.pair_views;
        p["stride"] = r.pair_stride;
        return p;
      };
      j["pairs_forward"] = pairs_json(r.pairs_forward);
      j["pairs_backward"] = pairs_json(r.pairs_backward);
      if (options->metric_depth) {
        j["units"] = r.units;
        j["sim3_scale"] = r.reconstruction.alignment.scale();
        j["se3_ate_rmse"] = r.metric.ate.rmse;
        nlohmann::json segments = nlohmann::json::array();
        for (const DemoSegmentMetrics& s : r.segments) {
          segments.push_back({{"segment", s.segment.id},
                              {"first_frame", s.segment.first},
                              {"last_frame", s.segment.last},
                              {"units", s.segment.metric ? "metres" : "model"},
                              {"anchor_scale", s.segment.scale},
                              {"poses", s.sim3.num_poses},
                              {"sim3_scale", s.sim3.alignment.scale()},
                              {"sim3_ate_rmse", s.sim3.ate.rmse},
                              {"se3_ate_rmse", s.se3.ate.rmse}});
        }
        j["segments"] = segments;
      }
      std::cout << j.dump() << std::endl;  // full double precision
      return;
    }
    std::printf("synthetic scene %lld%s: %lld frames at %dx%d, %lld accepted, reconstructed in %.1f s\n",
                static_cast<long long>(options->seed), options->reverse ? " played backwards" : "",
                static_cast<long long>(r.frames), r.image_width, r.image_height, static_cast<long long>(r.accepted),
                r.reconstruct_seconds);
    std::printf("  input   %s\n  outputs %s\n", r.sequence_dir.c_str(), r.reconstruction_dir.c_str());
    if (!r.trajectory_picture.empty()) {
      std::printf("  pictures %s (against the ground truth), %s/depth_vis/, %s/conf_vis/\n",
                  r.trajectory_picture.c_str(), r.reconstruction_dir.c_str(), r.reconstruction_dir.c_str());
    }
    std::printf("%-28s %12s %16s\n", "trajectory (Sim(3)-aligned)", "ATE RMSE (m)", "RPE rot RMSE (deg)");
    std::printf("%-28s %12.4f %16.3f\n", "rrr reconstruct", r.reconstruction.ate.rmse,
                r.reconstruction.rpe_rot_deg.rmse);
    std::printf("%-28s %12.4f %16.3f\n", "chaining baseline", r.chaining.ate.rmse, r.chaining.rpe_rot_deg.rmse);
    std::printf("%-28s %12.4f %16s\n", "identity baseline", r.identity_ate_rmse, "-");
    std::printf("network pairs (%d clips of %d frames at stride %d on this sequence, %lld causal pairs each way)\n",
                static_cast<int>(r.pairs_forward.clips), r.pair_views, r.pair_stride,
                static_cast<long long>(r.pairs_forward.accuracy.num_pairs));
    std::printf("%-28s %12s %16s %8s %18s\n", "median errors", "rot (deg)", "identity (deg)", "ratio",
                "trans-dir (deg)");
    auto print_pairs = [](const char* label, const PairAccuracy& a) {
      std::printf("%-28s %12.2f %16.2f %8.2f %18.1f\n", label, a.median_rot_err_deg, a.median_identity_rot_err_deg,
                  a.median_rot_err_deg / a.median_identity_rot_err_deg, a.median_trans_dir_err_deg);
    };
    print_pairs("forwards", r.pairs_forward.accuracy);
    print_pairs("played backwards", r.pairs_backward.accuracy);
    std::printf("(a model that reads the images scores about the same both ways)\n");
    if (options->metric_depth) {
      std::printf(
          "metric scale (%s): Sim(3) scale against the ground truth %.4f (1 = metres); ATE RMSE without "
          "scale alignment (SE(3)) %.4f m\n",
          r.units.c_str(), r.reconstruction.alignment.scale(), r.metric.ate.rmse);
      if (r.segments.size() > 1) {
        std::printf("%-28s %12s %12s %12s\n", "each segment alone", "Sim(3) scale", "Sim(3) ATE", "SE(3) ATE");
        for (const DemoSegmentMetrics& s : r.segments) {
          const std::string label = "segment " + std::to_string(s.segment.id) + " (frames " +
                                    std::to_string(s.segment.first) + "-" + std::to_string(s.segment.last) + ")";
          std::printf("%-28s %12.4f %12.4f %12.4f\n", label.c_str(), s.sim3.alignment.scale(), s.sim3.ate.rmse,
                      s.se3.ate.rmse);
        }
      }
    }
  });
}

}  // namespace rrr::cli
