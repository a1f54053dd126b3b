// rrr simulate-stream: replays a ground-truth trajectory as noisy pair edges and synthetic frame
// tokens through the streaming back-end (rrr/stream/stream_simulator.h), and reports the aggregated
// trajectory's ATE against naive chaining, the context size, keyframes and the gate's decisions.
#include <iostream>
#include <nlohmann/json.hpp>

#include "eval/trajectory_metrics.h"
#include "rrr/cli/commands.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/trajectory_io.h"
#include "rrr/stream/stream_options.h"
#include "rrr/stream/stream_simulator.h"

namespace rrr::cli {

void RegisterSimulateStream(CLI::App& app) {
  struct Args {
    std::string gt, format = "tum", preset = "paper", out;
    std::vector<std::string> sets;
    int64_t seed = 1, max_frames = 0, stride = 1;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "simulate-stream",
      "Replay a ground-truth trajectory as noisy relative-pose edges with confidences (a share corrupted, with low "
      "confidence), synthetic frame tokens and injected off-scene distractor frames, through the streaming "
      "back-end; report ATE of the aggregated trajectory and of naive chaining (Sim(3)-aligned, as eval-traj), "
      "peak context, keyframes and distractor / clean acceptance. The noise model is in docs/streaming.md.");
  cmd->add_option("--gt", args->gt, "ground-truth trajectory (camera-to-world)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--format", args->format, "tum or kitti")
      ->check(CLI::IsMember({"tum", "kitti"}))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed (same as --set sim.seed=S)")->capture_default_str();
  cmd->add_option(
         "--preset", args->preset,
         "stream preset: " + StreamPresetList() + ", or a YAML file")
      ->capture_default_str();
  cmd->add_option("--set", args->sets,
                  "override an option by its dotted name, e.g. keyframes.novelty_threshold=0.97 or "
                  "sim.corrupt_fraction=0.2 (sim.* are the noise model's)");
  cmd->add_option("--max-frames", args->max_frames, "use only the first N poses (after --stride); 0 = all")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--stride", args->stride, "use every k-th pose")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--out", args->out,
                  "folder for options.yaml (resolved stream + sim options), estimate.tum and chain.tum (created)");
  cmd->add_flag("--json", args->json, "print one JSON object instead of a summary");
  cmd->callback([args] {
    const TrajectoryFormat format = ParseTrajectoryFormat(args->format);
    const Trajectory full = ReadTrajectory(args->gt, format);
    Trajectory gt;
    for (std::size_t k = 0; k < full.size(); k += args->stride) {
      if (args->max_frames > 0 && static_cast<int64_t>(gt.size()) >= args->max_frames) break;
      gt.Append(full.timestamps[k], full.world_from_cam[k]);
    }
    std::vector<std::string> stream_sets, sim_sets = {"seed=" + std::to_string(args->seed)};
    for (const std::string& s : args->sets) {
      if (s.rfind("sim.", 0) == 0) sim_sets.push_back(s.substr(4));
      else stream_sets.push_back(s);
    }
    const StreamOptions stream = ResolveStreamOptions(args->preset, stream_sets);
    SimulatorOptions sim;
    ApplyOverrides(VisitOf(sim), sim_sets, "--set sim.");
    sim.Check();
    const SimulationResult r = SimulateStream(gt, stream, sim);

    // Poses pair by timestamp (KITTI files get 0, 1, 2, ...), so rejected frames simply drop out.
    TrajectoryMetricsOptions metrics;
    const TrajectoryMetrics est = EvaluateTrajectory(r.ground_truth, r.estimate, metrics, args->gt, "aggregated");
    const TrajectoryMetrics chain = EvaluateTrajectory(r.ground_truth, r.chain, metrics, args->gt, "chain");
    nlohmann::json j;
    j["ate_rmse"] = est.ate.rmse;
    j["ate_rmse_chain"] = chain.ate.rmse;
    j["rpe_trans_rmse"] = est.rpe_trans.rmse;
    j["rpe_trans_rmse_chain"] = chain.rpe_trans.rmse;
    j["peak_context"] = r.peak_context;
    j["max_keyframes"] = stream.keyframes.max_keyframes;
    j["keyframes"] = r.keyframe_admissions;
    j["final_bank_size"] = r.final_bank_size;
    j["resets"] = r.resets;
    j["real_frames"] = r.real_frames;
    j["accepted_real_frames"] = r.accepted_real;
    j["distractors"] = r.distractors;
    j["rejected_distractors"] = r.rejected_distractors;
    j["distractor_reject_rate"] = r.distractors > 0 ? static_cast<double>(r.rejected_distractors) / r.distractors : 1.0;
    j["clean_accept_rate"] = static_cast<double>(r.accepted_real) / r.real_frames;
    j["backend_seconds"] = r.seconds;
    j["preset"] = args->preset;
    j["seed"] = sim.seed;
    if (!args->out.empty()) {
      CreateDirectories(args->out);
      StreamOptions resolved = stream;
      std::string sim_yaml = "sim:\n";
      std::string line;
      for (char c : ToYaml(sim)) {
        line += c;
        if (c == '\n') sim_yaml += "  " + line, line.clear();
      }
      WriteFileAtomic(args->out + "/options.yaml", ToYaml(resolved) + sim_yaml);
      WriteTumTrajectory(args->out + "/estimate.tum", r.estimate);
      WriteTumTrajectory(args->out + "/chain.tum", r.chain);
    }
    if (args->json) {
      std::cout << j.dump() << std::endl;
    } else {
      std::cout << "frames " << r.real_frames << " real + " << r.distractors << " distractors\n"
                << "ATE aggregated " << est.ate.rmse << "  chaining " << chain.ate.rmse << "\n"
                << "peak context " << r.peak_context << "  keyframes " << r.keyframe_admissions << "  resets "
                << r.resets << "\n"
                << "distractor reject rate " << j["distractor_reject_rate"].get<double>() << "  clean accept rate "
                << j["clean_accept_rate"].get<double>() << std::endl;
    }
  });
}

}  // namespace rrr::cli
