// rrr/reconstruct/reconstruction_writer: the output folder of `rrr reconstruct`, written frame by frame
// (nothing of the stream is held in memory except the voxel grid when voxel_size > 0, which is
// bounded by the scene's extent, not by the stream's length). docs/outputs.md documents every
// file; in short:
//   color/NNNNNN.png, depth/NNNNNN.npy, conf/NNNNNN.npy, camera/NNNNNN.npz (pose = world_from_cam
//   4x4 float32, intrinsics 3x3 float32), trajectory.tum, points.ply, colmap/{cameras,images,
//   points3D}.txt (points with tracks), transforms.json, keyframes.json, run_stats.jsonl, options.yaml.
// NNNNNN is the output index (accepted frames numbered 0, 1, ... in stream order, as the official
// demo compacts it); keyframes.json maps output indices to stream frames and source names.
// Per-frame files are written atomically as they come; trajectory.tum, points.ply and keyframes.json
// are streamed into temporary files and renamed into place by Finish(), so an interrupted run leaves
// complete per-frame files and no torn aggregate file. Finish() then makes the COLMAP model and
// transforms.json from the per-frame files on disk (rrr/export), atomically too.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/export/exporters.h"
#include "rrr/export/gltf_scene.h"
#include "rrr/export/track_fusion.h"
#include "rrr/reconstruct/frame_source.h"
#include "rrr/reconstruct/reconstructor.h"
#include "rrr/reconstruct/run_stats.h"

namespace rrr {

struct WriterOptions {
  bool color = true;       // color/NNNNNN.png
  bool depth = true;       // depth/NNNNNN.npy and conf/NNNNNN.npy
  bool cameras = true;     // camera/NNNNNN.npz
  bool points = true;      // points.ply
  bool colmap = true;      // colmap/ model with tracks, made at the end from the per-frame files
  bool nerfstudio = true;  // transforms.json (nerfstudio / gsplat cameras)
  bool pictures = true;    // depth_vis/ and conf_vis/NNNNNN.png, trajectory.png
  bool glb = true;         // scene.glb: points, camera frustums, trajectory (glTF)
  // How points.ply, colmap/ and scene.glb are made (output.colmap_format, output.colmap_tracks.*,
  // output.point_*, output.glb_scene.*; `rrr convert` takes the same names).
  HandOffOptions hand_off;
  double voxel_size = 0.0;  // > 0: average points per voxel of this size (model units) before writing
  int stats_every = 10;     // a run_stats.jsonl line every N frames (0 = none)
  bool progress = true;     // a progress bar on stderr when it is a terminal
  // Resume snapshots (`rrr reconstruct --resume`): at most this many seconds of run time between
  // two (0 = after every frame; negative = none, and the run cannot be resumed). The aggregate
  // files are then streamed into resume/*.part instead of pid-named temporaries.
  double resume_interval_s = 300.0;
  // Set by the run for a live source, not an option: trajectory.tum is written in place and flushed
  // after every frame (another program can follow it), and the progress line shows no total.
  bool live = false;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// One segment of the output (keyframes.json "segments"): first / last stream frame, accepted frames,
// the scale factor of its depths and translations and whether it is metric (those of the segment's
// last accepted frame).
struct WrittenSegment {
  int id = 0;
  int64_t first = 0, last = 0, frames = 0;
  double scale = 1.0;
  bool metric = false;
};

struct WriterSummary {
  int64_t frames_written = 0, rejected = 0, skipped = 0, points = 0;
  std::string units = "model";  // metres, model or mixed (keyframes.json "units")
  std::vector<WrittenSegment> segments;  // as in keyframes.json, set by Finish()
};

class SafetensorsReader;
class SafetensorsWriter;

class ReconstructionWriter {
 public:
  // Creates `out_dir` and its sub-folders and writes options.yaml (`options_yaml`) at once.
  // `expected_frames` (or -1) sizes the progress bar. `resume` (a state SaveState wrote, or nullptr)
  // continues the aggregate files of an interrupted run from that state; otherwise a resumable
  // writer (options.resume_interval_s >= 0) starts its working files afresh.
  ReconstructionWriter(const std::string& out_dir, const WriterOptions& options, const std::string& options_yaml,
                       int64_t expected_frames = -1, const SafetensorsReader* resume = nullptr);
  ~ReconstructionWriter();
  ReconstructionWriter(const ReconstructionWriter&) = delete;
  ReconstructionWriter& operator=(const ReconstructionWriter&) = delete;

  // One frame's result: accepted frames get their files; rejected ones an event in keyframes.json.
  void Write(const ReconstructedFrame& frame);
  // A frame the source could not read.
  void RecordSkipped(const SkippedFrame& skipped);
  void WriteStats(const RunStatsSample& sample);
  // Commits the aggregate files. `final_keyframes`: the bank at the end; `refined`: when the
  // back-end refined poses at the end, trajectory_refined.tum is written from them.
  // `keep_working_files`: a resumable run stopping before its end commits copies and keeps its
  // working files, so that `--resume` can go on appending to them.
  WriterSummary Finish(const std::vector<int64_t>& final_keyframes, const StreamSummary* refined = nullptr,
                       bool keep_working_files = false);

  // Resumable writers: flushes the working files to the disk and records where each ends and the
  // counters (tensors "writer.*", metadata key "writer"); a writer built from it goes on from there.
  void SaveState(SafetensorsWriter& out) const;
  const WriterSummary& summary() const;

  const std::string& out_dir() const { return out_dir_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string out_dir_;
};

// "NNNNNN" (six digits, zero-padded).
std::string OutputIndexName(int64_t index);

// The folder of a reconstruction's resume state (working files, back-end journal, snapshot).
std::string ResumeDirectory(const std::string& out_dir);

}  // namespace rrr
