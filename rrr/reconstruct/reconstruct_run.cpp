// rrr/reconstruct/reconstruct_run: the whole `rrr reconstruct` job as one library function.
#include "rrr/reconstruct/reconstruct_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/core/stop_signal.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/stream/backend_journal.h"

namespace rrr {

void ReconstructRunOptions::Visit(OptionVisitor& v) {
  v.Field("input", input, "image folder, video file or .safetensors file");
  v.Field("checkpoint", checkpoint, "R^3 safetensors checkpoint");
  v.Field("model_config", model_config, "model config file (empty = the checkpoint's stored config, else R^3-Large)");
  v.Field("out_dir", out_dir, "output folder");
  v.EnumField("mode", mode, ReconstructionModeNames(), "stream or full");
  v.Field("preset", preset, "stream preset (or YAML file) the stream.* options started from");
  v.Section("input", input_options);
  v.Section("reconstructor", reconstructor);
  v.Section("output", output);
  v.Section("stream", stream);
}

void ReconstructRunOptions::Check() const {
  RequireOption(!input.empty(), "input", "missing", "an image folder, a video or a .safetensors file");
  RequireOption(!checkpoint.empty(), "checkpoint", "missing", "a safetensors checkpoint");
  RequireOption(!out_dir.empty(), "out_dir", "missing", "an output folder");
  input_options.Check();
  reconstructor.Check();
  output.Check();
  stream.Check();
}

void ResolveReconstructOptions(ReconstructRunOptions& options, const std::vector<std::string>& overrides) {
  options.stream = ResolveStreamOptions(options.preset, {});
  ApplyOverrides(VisitOf(options), overrides);
  options.Check();
}

std::string ResolveInputSize(ReconstructRunOptions& options) {
  if (options.input_options.size > 0) return "as given";
  int width = 0, height = 0;
  if (CheckpointInputSize(options.checkpoint, &width, &height)) {
    options.input_options.size = std::max(width, height);
    return "the checkpoint's training size " + std::to_string(width) + "x" + std::to_string(height);
  }
  options.input_options.size = 504;
  return "the default (the checkpoint stores no training size)";
}

namespace {
namespace fs = std::filesystem;

constexpr const char* kStateFile = "state.safetensors";
constexpr const char* kJournalFile = "backend_journal.bin";

// The lines of an options.yaml text without those a resume may change (output.progress,
// output.resume_interval_s), each with its section.
std::vector<std::string> ComparableOptionLines(const std::string& yaml) {
  std::vector<std::string> lines;
  std::istringstream in(yaml);
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != ' ') section = line.substr(0, line.find(':'));
    if (section == "output" && (line.rfind("  progress:", 0) == 0 || line.rfind("  resume_interval_s:", 0) == 0))
      continue;
    lines.push_back(section + ": " + line);
  }
  return lines;
}

// "" when the interrupted run's options (`yaml`) equal `current` but for what a resume may change,
// else the first line that differs.
std::string FirstOptionDifference(const ReconstructRunOptions& current, const std::string& yaml) {
  ReconstructRunOptions now = current;
  const std::vector<std::string> before = ComparableOptionLines(yaml), after = ComparableOptionLines(ToYaml(now));
  for (size_t k = 0; k < std::max(before.size(), after.size()); ++k) {
    const std::string a = k < before.size() ? before[k] : "", b = k < after.size() ? after[k] : "";
    if (a != b) return "interrupted run '" + a + "', now '" + b + "'";
  }
  return "";
}

// What --resume needs of out_dir; InputError saying why a run cannot be resumed.
std::unique_ptr<SafetensorsReader> OpenResumeState(const ReconstructRunOptions& options) {
  if (options.mode != ReconstructionMode::kStream) {
    throw InputError("--resume", "mode",
                     "full-context mode runs the whole clip in one forward and keeps no partial state",
                     "a stream-mode run");
  }
  const fs::path state = fs::path(ResumeDirectory(options.out_dir)) / kStateFile;
  if (!fs::exists(state)) {
    throw InputError(options.out_dir, "resume/state.safetensors", "missing",
                     "the snapshot of an interrupted run; the run in this folder kept none: it finished (nothing to "
                     "resume), or it ran with output.resume_interval_s < 0, or it was killed before its first snapshot "
                     "(run it again without --resume)");
  }
  auto reader = std::make_unique<SafetensorsReader>(state.string());
  const auto run = reader->metadata().find("run");
  if (run == reader->metadata().end())
    throw InputError(state.string(), "__metadata__.run", "missing", "a resume state");
  const nlohmann::json meta = nlohmann::json::parse(run->second, nullptr, false);
  if (!meta.is_object() || !meta.contains("options_yaml") || !meta["options_yaml"].is_string()) {
    throw InputError(state.string(), "__metadata__.run", "not the run record rrr writes", "a resume state");
  }
  const std::string difference = FirstOptionDifference(options, meta["options_yaml"].get<std::string>());
  if (!difference.empty()) {
    throw InputError(state.string(), "options", difference,
                     "the options of the interrupted run (give the same command and --set values, plus --resume)");
  }
  return reader;
}

}  // namespace

ReconstructRunReport RunReconstruction(const ReconstructRunOptions& options_in) {
  ReconstructRunOptions options = options_in;
  options.Check();
  const std::string from = ResolveInputSize(options);
  RRR_LOG(kInfo) << "input size: long edge " << options.input_options.size << " (" << from << ")";
  return RunReconstruction(options, OpenFrameSource(options.input, options.input_options));
}

ReconstructRunReport RunReconstruction(const ReconstructRunOptions& options_in, std::unique_ptr<FrameSource> source) {
  ReconstructRunOptions options = options_in;
  options.Check();
  RRR_CHECK(source != nullptr);
  const auto start = std::chrono::steady_clock::now();
  RRR_LOG(kInfo) << "input: " << source->Describe();
  // A live source cannot be read again: no resume state; its trajectory.tum is written in place and
  // flushed after every frame, so that another program can follow the run.
  const bool live = source->IsLive();
  if (live && options.resume) {
    throw InputError(options.input, "--resume", "a live source cannot be resumed",
                     "a video file, an image folder or a tensor file (its frames can be read again)");
  }
  // Resume state: the interrupted run's snapshot, checked before anything is loaded or written.
  std::unique_ptr<SafetensorsReader> resume_state;
  nlohmann::json resumed;
  if (options.resume) {
    resume_state = OpenResumeState(options);
    try {
      resumed = nlohmann::json::parse(resume_state->metadata().at("run"));
      resumed.at("frames").get<int64_t>();
      resumed.at("source_frames").get<int64_t>();
      resumed.at("skipped").get<int64_t>();
      resumed.at("journal_bytes").get<int64_t>();
      resumed.at("elapsed_s").get<double>();
      resumed.at("last_name").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(resume_state->path(), "__metadata__.run", e.what(), "the run record rrr writes");
    }
  }
  auto network = LoadReconstructionNetwork(options.checkpoint, options.model_config, options.reconstructor.device);
  const double load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string resume_dir = ResumeDirectory(options.out_dir);
  const bool resumable =
      options.mode == ReconstructionMode::kStream && options.output.resume_interval_s >= 0.0 && !live;
  if (!options.resume) {
    // A fresh run: a resume state left in the folder by an earlier run is not this run's.
    std::error_code ignored;
    fs::remove(fs::path(resume_dir) / kStateFile, ignored);
    if (!resumable) fs::remove_all(resume_dir, ignored);
  }
  WriterOptions writer_options = options.output;
  if (!resumable) writer_options.resume_interval_s = -1.0;
  if (live) writer_options.live = true;
  ReconstructionWriter writer(options.out_dir, writer_options, ToYaml(options), source->ExpectedFrames(),
                              resume_state.get());
  ReconstructRunReport report;
  std::size_t skipped_reported = 0;
  auto flush_skipped = [&] {
    for (; skipped_reported < source->skipped().size(); ++skipped_reported) {
      writer.RecordSkipped(source->skipped()[skipped_reported]);
    }
  };
  std::vector<int64_t> final_keyframes;
  StreamSummary summary;
  bool keep_resume_state = false;
  if (options.mode == ReconstructionMode::kStream) {
    Reconstructor reconstructor(network, options.stream, options.reconstructor);
    report.device = reconstructor.DeviceName();
    RunStats stats(options.output.stats_every, report.device);
    using Clock = std::chrono::steady_clock;
    auto seconds_since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
    std::unique_ptr<BackendJournalWriter> journal;
    int64_t source_frames = 0;
    std::string last_name;
    if (resumable) {
      const int64_t journal_at = options.resume ? resumed["journal_bytes"].get<int64_t>() : -1;
      journal = std::make_unique<BackendJournalWriter>((fs::path(resume_dir) / kJournalFile).string(), journal_at);
    }
    if (options.resume) {
      // The back-end from its call journal, the network's state from the snapshot, the source moved on
      // past the frames done (and checked to be the same input).
      const auto replay_start = Clock::now();
      const std::vector<BackendCall> calls =
          ReadBackendJournal((fs::path(resume_dir) / kJournalFile).string(), resumed["journal_bytes"].get<int64_t>());
      reconstructor.RestoreState(*resume_state, calls);
      report.frames = resumed["frames"].get<int64_t>();
      report.resumed_from = report.frames;
      const int64_t to_skip = resumed["source_frames"].get<int64_t>();
      for (; source_frames < to_skip; ++source_frames) {
        std::optional<SourceFrame> frame = source->Next();
        if (!frame) {
          throw InputError(options.input, "frames", "ends after " + std::to_string(source_frames) + " frames",
                           "the " + std::to_string(to_skip) + " frames the interrupted run had read (the same input)");
        }
        last_name = frame->name;
      }
      if (to_skip > 0 && last_name != resumed["last_name"].get<std::string>()) {
        throw InputError(
            options.input, "frame " + std::to_string(to_skip - 1),
            "is '" + last_name + "', the interrupted run's was '" + resumed["last_name"].get<std::string>() + "'",
            "the same input as the interrupted run");
      }
      skipped_reported = source->skipped().size();
      if (static_cast<int64_t>(skipped_reported) != resumed["skipped"].get<int64_t>()) {
        throw InputError(options.input, "skipped frames",
                         std::to_string(skipped_reported) + " unreadable in the frames done, the interrupted run had " +
                             std::to_string(resumed["skipped"].get<int64_t>()),
                         "the same input as the interrupted run");
      }
      stats.Resume(report.frames, resumed["elapsed_s"].get<double>());
      RRR_LOG(kInfo) << "resuming " << options.out_dir << " after frame " << report.frames << " (" << calls.size()
                     << " back-end calls replayed, " << source_frames << " input frames passed, "
                     << seconds_since(replay_start) << " s)";
    }
    reconstructor.SetBackendJournal(journal.get());
    auto snapshot = [&] {
      SafetensorsWriter state;
      reconstructor.SaveState(state);
      writer.SaveState(state);
      nlohmann::json run;
      run["options_yaml"] = ToYaml(options);
      run["frames"] = report.frames;
      run["source_frames"] = source_frames;
      run["last_name"] = last_name;
      run["skipped"] = static_cast<int64_t>(skipped_reported);
      run["journal_bytes"] = journal->Flush();
      run["elapsed_s"] = stats.elapsed_s();
      state.SetMetadata("run", run.dump());
      state.Write((fs::path(resume_dir) / kStateFile).string());
    };
    auto last_snapshot = Clock::now();
    for (;;) {
      // A stop request (rrr/core/stop_signal.h) ends the stream between frames; everything below
      // then writes the aggregate files of the frames done (and a resume snapshot).
      if (StopRequested()) {
        report.stop_signal = StopSignal();
        RRR_LOG(kWarning) << StopSignalName(report.stop_signal) << ": stopping after frame " << report.frames
                          << "; writing the outputs of the frames done";
        if (resumable) {
          snapshot();
          keep_resume_state = true;
        }
        break;
      }
      const auto read_start = Clock::now();
      std::optional<SourceFrame> frame = source->Next();
      if (!frame) break;
      ++source_frames;
      last_name = frame->name;
      FrameTiming timing;
      timing.read_s = seconds_since(read_start);
      flush_skipped();
      const auto push_start = Clock::now();
      const ReconstructedFrame r = reconstructor.Push(*frame);
      const double latency = seconds_since(push_start);
      timing.network_s = r.network_seconds;
      timing.back_end_s = std::max(0.0, latency - r.network_seconds);
      const auto write_start = Clock::now();
      writer.Write(r);
      timing.write_s = seconds_since(write_start);
      ++report.frames;
      if (stats.FrameDone(latency, timing)) {
        RunStatsSample sample =
            stats.Sample(reconstructor.KvCacheBytes(), static_cast<int64_t>(reconstructor.CacheFrameIds().size()));
        sample.units = r.metric ? "metres" : "model";
        writer.WriteStats(sample);
      }
      if (resumable && seconds_since(last_snapshot) >= options.output.resume_interval_s) {
        snapshot();
        last_snapshot = Clock::now();
      }
    }
    summary = reconstructor.Finish();
    final_keyframes = reconstructor.KeyframeIds();
  } else {
    std::vector<SourceFrame> frames;
    while (std::optional<SourceFrame> frame = source->Next()) frames.push_back(std::move(*frame));
    flush_skipped();
    if (frames.empty()) throw InputError(options.input, "", "no readable frame", "at least one readable frame");
    report.device = options.reconstructor.device;
    const FullContextResult full = ReconstructFullContext(network, frames, options.stream, options.reconstructor);
    RRR_LOG(kInfo) << "pose graph: cost " << full.refine_report.initial_cost << " -> " << full.refine_report.final_cost
                   << " (" << full.refine_report.termination << ")";
    for (const ReconstructedFrame& r : full.frames) writer.Write(r);
    report.frames = static_cast<int64_t>(frames.size());
  }
  flush_skipped();
  if (report.frames == 0) throw InputError(options.input, "", "no readable frame", "at least one readable frame");
  if (resumable && !keep_resume_state) {
    // The run is complete: the snapshot goes before the working files are committed (renamed out of
    // resume/), so that no snapshot ever names working files that are gone.
    std::error_code ignored;
    fs::remove(fs::path(resume_dir) / kStateFile, ignored);
  }
  const WriterSummary ws = writer.Finish(final_keyframes, &summary, keep_resume_state);
  if (resumable && !keep_resume_state) {
    std::error_code ignored;
    fs::remove_all(resume_dir, ignored);
  }
  report.written = ws.frames_written;
  report.rejected = ws.rejected;
  report.skipped = ws.skipped;
  report.points = ws.points;
  report.units = ws.units;
  report.segments = ws.segments;
  report.keyframes = summary.keyframe_admissions;
  report.resets = summary.resets;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.load_seconds = load_seconds;
  return report;
}

}  // namespace rrr
