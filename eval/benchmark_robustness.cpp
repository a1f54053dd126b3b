// eval/benchmark_robustness: distractor-robustness runner (see the header).
#include "eval/benchmark_robustness.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "data_loaders/registry.h"
#include "eval/benchmark_common.h"
#include "eval/benchmark_pose.h"
#include "eval/trajectory_metrics.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {

void RobustnessBenchmarkOptions::Visit(OptionVisitor& v) {
  v.Field("dataset", dataset, "reader registry name (eth3d, robustnerf)");
  v.Field("dataset_params", dataset_params, "reader params");
  v.Field("sequences", sequences, "scenes (empty = all the reader lists)");
  v.Field("num_clean", num_clean, "N_c: clean frames per stream");
  v.Field("num_distractors", num_distractors, "N_n of each setting");
  v.Field("calibration_prefix", calibration_prefix,
          "first stream frames that are always clean: frame 0 + the gate's N_cal calibration frames");
  v.Field("trials", trials, "trials per setting; trial t uses seed base_seed + t");
  v.Field("base_seed", base_seed, "seed of trial 0");
}

void RobustnessBenchmarkOptions::Check() const {
  RequireOption(!dataset.empty(), "dataset", "is empty", "a reader registry name");
  RequireOption(num_clean > 0, "num_clean", "must be positive", "> 0");
  RequireOption(!num_distractors.empty(), "num_distractors", "is empty", "at least one setting");
  for (int n : num_distractors) RequireOption(n > 0, "num_distractors", "must be positive", "> 0");
  RequireOption(calibration_prefix >= 0 && calibration_prefix <= num_clean, "calibration_prefix", "out of range",
                "0 <= prefix <= num_clean");
  RequireOption(trials > 0, "trials", "must be positive", "> 0");
  RequireOption(base_seed >= 0, "base_seed", "must be non-negative", ">= 0");
}

std::vector<std::string> RobustnessBenchmarkNames() { return {"eth3d_robustness", "robustnerf_robustness"}; }

RobustnessBenchmarkOptions RobustnessBenchmarkPreset(const std::string& benchmark) {
  RobustnessBenchmarkOptions o;
  if (benchmark == "eth3d_robustness") {
    o.dataset = "eth3d";
    o.num_clean = 14;
    o.num_distractors = {5, 14, 30};
  } else if (benchmark == "robustnerf_robustness") {
    o.dataset = "robustnerf";
    o.num_clean = 30;
    o.num_distractors = {10, 30, 50};
  } else {
    throw InputError("option", "benchmark", "unknown robustness benchmark '" + benchmark + "'",
                     "eth3d_robustness, robustnerf_robustness");
  }
  return o;
}

std::string PlannedStream::RelativeDir() const {
  return scene + "/n" + std::to_string(num_distractors) + "/trial_" + std::to_string(trial);
}

std::vector<PlannedStream> PlanRobustnessStreams(const RobustnessBenchmarkOptions& options, const std::string& root) {
  options.Check();
  // All scenes, whatever options.sequences says: distractors come from the other scenes.
  const DatasetPtr dataset = OpenBenchmarkDataset(options.dataset, root, options.dataset_params, {});
  std::vector<std::string> scenes = dataset->ListSequences();
  std::vector<std::vector<PlannedFrame>> clean(scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const SequencePtr seq = dataset->OpenSequence(scenes[s]);
    for (const FrameRecord& r : seq->records()) {
      if (r.distractor) continue;
      const auto it = r.files.find("image");
      PlannedFrame f;
      f.scene = scenes[s];
      f.name = r.name;
      f.image = it == r.files.end() ? "" : it->second;
      f.has_pose = r.has_pose;
      f.world_from_cam = r.world_from_cam;
      clean[s].push_back(f);
    }
  }
  std::vector<PlannedStream> streams;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    if (!options.sequences.empty() &&
        std::find(options.sequences.begin(), options.sequences.end(), scenes[s]) == options.sequences.end()) {
      continue;
    }
    std::vector<PlannedFrame> pool;
    for (std::size_t o = 0; o < scenes.size(); ++o) {
      if (o != s) pool.insert(pool.end(), clean[o].begin(), clean[o].end());
    }
    for (int n : options.num_distractors) {
      for (int t = 0; t < options.trials; ++t) {
        DistractorSamplerOptions so;
        so.num_clean = options.num_clean;
        so.num_distractors = n;
        so.calibration_prefix = options.calibration_prefix;
        so.seed = static_cast<uint64_t>(options.base_seed) + static_cast<uint64_t>(t);
        PlannedStream ps;
        ps.scene = scenes[s];
        ps.num_distractors = n;
        ps.trial = t;
        ps.seed = so.seed;
        for (const StreamFrame& f :
             SampleDistractorStream(static_cast<int>(clean[s].size()), static_cast<int>(pool.size()), so)) {
          PlannedFrame p = f.is_distractor ? pool[f.index] : clean[s][f.index];
          p.is_distractor = f.is_distractor;
          ps.frames.push_back(p);
        }
        streams.push_back(std::move(ps));
      }
    }
  }
  if (streams.empty()) throw InputError(root, "", "no scenes selected", "the dataset's layout");
  return streams;
}

void WriteRobustnessStreams(const std::vector<PlannedStream>& streams, const std::string& out_dir) {
  for (const PlannedStream& s : streams) {
    std::string text = "# scene " + s.scene + ", N_n " + std::to_string(s.num_distractors) + ", trial " +
                       std::to_string(s.trial) + ", seed " + std::to_string(s.seed) + "\n";
    for (const PlannedFrame& f : s.frames)
      text += std::string(f.is_distractor ? "distractor" : "clean") + "\t" + f.image + "\n";
    const std::string path = out_dir + "/streams/" + s.RelativeDir() + ".txt";
    CreateDirectories(out_dir + "/streams/" + s.scene + "/n" + std::to_string(s.num_distractors));
    WriteFileAtomic(path, text);
  }
}

std::vector<bool> ReadDecisions(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot be opened", "decisions.txt of the method's run on the stream");
  std::vector<bool> accepted;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto a = line.find_first_not_of(" \t\r");
    if (a == std::string::npos || line[a] == '#') continue;
    const std::string word = line.substr(a, line.find_last_not_of(" \t\r") - a + 1);
    if (word == "1" || word == "accept") {
      accepted.push_back(true);
    } else if (word == "0" || word == "reject") {
      accepted.push_back(false);
    } else {
      throw InputError(path, LineLocation(number), "'" + word + "' is not a decision", "1 / accept or 0 / reject");
    }
  }
  return accepted;
}

std::vector<bool> ReadKeyframesDecisions(const std::string& path, std::size_t num_frames) {
  const nlohmann::json events = ReadKeyframesEvents(path);
  // Readable source frames take the stream ids 0, 1, ... in order; skipped ones take none.
  std::vector<bool> skipped(num_frames, false);
  for (const nlohmann::json& e : events) {
    if (e.is_object() && e.value("type", "") == "skipped") {
      const int64_t source = e.value("source_index", int64_t{-1});
      if (source < 0 || source >= static_cast<int64_t>(num_frames)) {
        throw InputError(path, "events", "skipped frame with source_index " + std::to_string(source),
                         "a source index below " + std::to_string(num_frames));
      }
      skipped[static_cast<std::size_t>(source)] = true;
    }
  }
  std::vector<std::size_t> source_of_id;
  for (std::size_t i = 0; i < num_frames; ++i) {
    if (!skipped[i]) source_of_id.push_back(i);
  }
  std::vector<int> decided(num_frames, 0);  // 0 none, 1 accepted, 2 rejected
  for (const nlohmann::json& e : events) {
    if (!e.is_object())
      throw InputError(path, "events", "an event is not an object", "{\"frame\": ..., \"type\": ...}");
    const std::string type = e.value("type", "");
    if (type != "frame" && type != "rejection") continue;
    if (!e.contains("frame") || !e["frame"].is_number_integer()) {
      throw InputError(path, "events", "a " + type + " event without an integer 'frame'", "docs/outputs.md");
    }
    const int64_t id = e["frame"].get<int64_t>();
    if (id < 0 || id >= static_cast<int64_t>(source_of_id.size())) {
      throw InputError(path, "events", "stream frame " + std::to_string(id) + " is outside the stream",
                       std::to_string(source_of_id.size()) + " readable frames of " + std::to_string(num_frames));
    }
    const std::size_t source = source_of_id[static_cast<std::size_t>(id)];
    if (type == "frame" && e.contains("source_index") &&
        e["source_index"].get<int64_t>() != static_cast<int64_t>(source)) {
      throw InputError(
          path, "events",
          "frame " + std::to_string(id) + " has source_index " + std::to_string(e["source_index"].get<int64_t>()),
          "source index " + std::to_string(source) + " (a run on this stream, without --frame-stride)");
    }
    const int d = type == "frame" ? 1 : 2;
    if (decided[source] != 0 && decided[source] != d) {
      throw InputError(path, "events", "frame " + std::to_string(id) + " is both accepted and rejected",
                       "one decision");
    }
    decided[source] = d;
  }
  std::vector<bool> accepted(num_frames, false);
  for (std::size_t i = 0; i < num_frames; ++i) {
    if (!skipped[i] && decided[i] == 0) {
      throw InputError(path, "events", "no decision for stream frame " + std::to_string(i),
                       "a frame or rejection event for each of the " + std::to_string(num_frames) + " frames");
    }
    accepted[i] = decided[i] == 1;
  }
  return accepted;
}

std::vector<bool> ReadTrialDecisions(const std::string& trial_dir, std::size_t num_frames) {
  const std::string decisions = trial_dir + "/decisions.txt";
  const std::string keyframes = trial_dir + "/keyframes.json";
  if (std::filesystem::exists(decisions)) return ReadDecisions(decisions);
  if (std::filesystem::exists(keyframes)) return ReadKeyframesDecisions(keyframes, num_frames);
  throw InputError(trial_dir, "", "has neither decisions.txt nor keyframes.json",
                   "the method's decisions on the stream (docs/benchmarks.md)");
}

std::vector<std::pair<std::size_t, Rigid3>> ReadTrialPoses(const std::string& trial_dir, std::size_t num_frames) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::size_t, Rigid3>> poses;
  const std::string cameras = trial_dir + "/camera";
  if (!fs::is_directory(cameras)) return poses;
  auto camera_file = [&](std::size_t index) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%06zu.npz", index);
    return cameras + name;
  };
  const std::string keyframes = trial_dir + "/keyframes.json";
  if (!fs::exists(trial_dir + "/decisions.txt") && fs::exists(keyframes)) {
    std::size_t output = 0;
    for (const nlohmann::json& e : ReadKeyframesEvents(keyframes)) {
      if (!e.is_object() || e.value("type", "") != "frame") continue;
      const int64_t source = e.value("source_index", int64_t{-1});
      if (source < 0 || source >= static_cast<int64_t>(num_frames)) {
        throw InputError(keyframes, "events",
                         "output " + std::to_string(output) + " has source_index " + std::to_string(source),
                         "a source index below " + std::to_string(num_frames));
      }
      const int64_t written = e.value("output", static_cast<int64_t>(output));
      if (written != static_cast<int64_t>(output)) {
        throw InputError(keyframes, "events",
                         "output " + std::to_string(written) + " where " + std::to_string(output) + " was next",
                         "outputs numbered 0, 1, 2, ... in stream order");
      }
      poses.emplace_back(static_cast<std::size_t>(source), ReadPredictedCameraPose(camera_file(output)));
      ++output;
    }
    return poses;
  }
  for (std::size_t i = 0; i < num_frames; ++i) {
    if (fs::exists(camera_file(i))) poses.emplace_back(i, ReadPredictedCameraPose(camera_file(i)));
  }
  return poses;
}

TrialPoseError EvaluateTrialPoses(const std::vector<PlannedFrame>& frames, const std::vector<bool>& accepted,
                                  const std::vector<std::pair<std::size_t, Rigid3>>& poses) {
  TrialPoseError r;
  if (poses.empty()) {
    r.reason = "no camera poses in the trial folder";
    return r;
  }
  Trajectory gt, est;
  for (const auto& [position, pose] : poses) {
    const PlannedFrame& f = frames.at(position);
    if (f.is_distractor || !accepted.at(position) || !f.has_pose) continue;
    gt.Append(static_cast<double>(gt.size()), f.world_from_cam);
    est.Append(static_cast<double>(est.size()), pose);
  }
  r.num_poses = gt.size();
  if (gt.size() < 3) {
    r.reason = std::to_string(gt.size()) + " accepted clean frames with poses (Sim(3) needs 3)";
    return r;
  }
  TrajectoryMetricsOptions o;
  o.align = AlignmentMode::kSim3;
  o.associate_by_timestamp = false;
  try {
    r.ate = EvaluateTrajectory(gt, est, o).ate.rmse;
    r.evaluated = true;
  } catch (const InputError& e) {
    r.reason = e.what();  // a degenerate alignment (e.g. the accepted cameras are collinear)
  }
  return r;
}

RobustnessBenchmarkResult RunRobustnessBenchmark(const std::string& benchmark,
                                                 const RobustnessBenchmarkOptions& options, const std::string& root,
                                                 const std::string& predictions_dir) {
  const std::vector<PlannedStream> streams = PlanRobustnessStreams(options, root);
  RobustnessBenchmarkResult result;
  result.benchmark = benchmark;
  result.options = options;
  for (int n : options.num_distractors) {
    RobustnessSetting setting;
    setting.num_distractors = n;
    std::vector<FilteringScore> trials;
    std::vector<double> trial_ates;
    std::string scene;
    auto flush = [&] {
      if (trials.empty()) return;
      setting.scenes.push_back(scene);
      setting.per_scene.push_back(AverageFilteringScores(trials));
      double sum = 0.0;
      for (double a : trial_ates) sum += a;
      setting.per_scene_ate.push_back(trial_ates.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                         : sum / static_cast<double>(trial_ates.size()));
      setting.per_scene_ate_trials.push_back(static_cast<int>(trial_ates.size()));
      trials.clear();
      trial_ates.clear();
    };
    for (const PlannedStream& s : streams) {
      if (s.num_distractors != n) continue;
      if (s.scene != scene) flush();
      scene = s.scene;
      const std::string path = predictions_dir + "/" + s.RelativeDir();
      const std::vector<bool> accepted = ReadTrialDecisions(path, s.frames.size());
      if (accepted.size() != s.frames.size()) {
        throw InputError(path + "/decisions.txt", "", std::to_string(accepted.size()) + " decisions",
                         std::to_string(s.frames.size()) + ", one per stream frame");
      }
      std::vector<bool> is_distractor;
      for (const PlannedFrame& f : s.frames) is_distractor.push_back(f.is_distractor);
      trials.push_back(ScoreFiltering(is_distractor, accepted));
      const TrialPoseError pose = EvaluateTrialPoses(s.frames, accepted, ReadTrialPoses(path, s.frames.size()));
      if (pose.evaluated) trial_ates.push_back(pose.ate);
    }
    flush();
    setting.mean = AverageFilteringScores(setting.per_scene);
    double sum = 0.0;
    int scenes_with_ate = 0;
    for (double a : setting.per_scene_ate) {
      if (std::isnan(a)) continue;
      sum += a;
      ++scenes_with_ate;
    }
    setting.mean_ate = scenes_with_ate > 0 ? sum / scenes_with_ate : std::numeric_limits<double>::quiet_NaN();
    result.settings.push_back(std::move(setting));
  }
  return result;
}

std::string RobustnessBenchmarkMarkdown(const RobustnessBenchmarkResult& r) {
  auto ate_cell = [](double ate) { return std::isnan(ate) ? std::string("n/a") : FormatFixed(ate, 4); };
  std::ostringstream md;
  md << "## " << r.benchmark << " (" << r.options.dataset << ", N_c " << r.options.num_clean << ", " << r.options.trials
     << " trials)\n\n| scene |";
  for (const auto& s : r.settings) {
    md << " SR N_n=" << s.num_distractors << " | BFS N_n=" << s.num_distractors << " | ATE N_n=" << s.num_distractors
       << " |";
  }
  md << "\n|---|";
  for (std::size_t i = 0; i < r.settings.size(); ++i) md << "---:|---:|---:|";
  md << "\n";
  for (std::size_t k = 0; !r.settings.empty() && k < r.settings[0].scenes.size(); ++k) {
    md << "| " << r.settings[0].scenes[k] << " |";
    for (const auto& s : r.settings) {
      md << " " << FormatFixed(s.per_scene[k].success_rate, 3) << " | " << FormatFixed(s.per_scene[k].bfs, 3) << " | "
         << ate_cell(s.per_scene_ate[k]) << " |";
    }
    md << "\n";
  }
  md << "| **mean** |";
  for (const auto& s : r.settings) {
    md << " **" << FormatFixed(s.mean.success_rate, 3) << "** | **" << FormatFixed(s.mean.bfs, 3) << "** | **"
       << ate_cell(s.mean_ate) << "** |";
  }
  md << "\n";
  return md.str();
}

void WriteRobustnessBenchmarkResult(const RobustnessBenchmarkResult& r, const std::string& out_dir) {
  CreateDirectories(out_dir);
  nlohmann::json j;
  j["benchmark"] = r.benchmark;
  j["dataset"] = r.options.dataset;
  j["num_clean"] = r.options.num_clean;
  j["trials"] = r.options.trials;
  j["base_seed"] = r.options.base_seed;
  j["settings"] = nlohmann::json::array();
  auto score = [](const FilteringScore& f) {
    return nlohmann::json{{"success_rate", f.success_rate},
                          {"clean_accept", f.clean_accept},
                          {"bfs", f.bfs},
                          {"distractors_rejected", f.distractors_rejected},
                          {"num_distractors", f.num_distractors},
                          {"clean_accepted", f.clean_accepted},
                          {"num_clean", f.num_clean}};
  };
  for (const auto& s : r.settings) {
    auto ate_json = [](double ate) { return std::isnan(ate) ? nlohmann::json(nullptr) : nlohmann::json(ate); };
    nlohmann::json js = score(s.mean);
    js["ate"] = ate_json(s.mean_ate);
    js["num_distractors_per_stream"] = s.num_distractors;
    js["scenes"] = nlohmann::json::array();
    for (std::size_t k = 0; k < s.scenes.size(); ++k) {
      nlohmann::json sc = score(s.per_scene[k]);
      sc["name"] = s.scenes[k];
      sc["ate"] = ate_json(s.per_scene_ate[k]);
      sc["ate_trials"] = s.per_scene_ate_trials[k];
      js["scenes"].push_back(sc);
    }
    j["settings"].push_back(js);
  }
  WriteFileAtomic(out_dir + "/results.json", j.dump(2) + "\n");
  WriteFileAtomic(out_dir + "/results.md", RobustnessBenchmarkMarkdown(r));
}

}  // namespace rrr
