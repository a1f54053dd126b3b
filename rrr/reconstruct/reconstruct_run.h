// rrr/reconstruct/reconstruct_run: one whole reconstruction as `rrr reconstruct` runs it -- open the
// frame source, load the network, stream (or full-context) the frames through the
// reconstructor and write every output incrementally (docs/outputs.md).
//
// All settings live in one options tree, written to options.yaml and addressable by --set:
//   input.*          FrameSourceOptions (size, frame_stride, max_frames, input_key)
//   reconstructor.*  ReconstructorOptions (device, intrinsics)
//   output.*         WriterOptions (which files, point filtering, voxel size, stats interval)
//   stream.*         StreamOptions, starting from the preset (context, keyframes, gate, ...)
#pragma once

#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/reconstruct/frame_source.h"
#include "rrr/reconstruct/reconstruction_mode.h"
#include "rrr/reconstruct/reconstruction_writer.h"
#include "rrr/reconstruct/reconstructor.h"
#include "rrr/stream/stream_options.h"

namespace rrr {

struct ReconstructRunOptions {
  std::string input;         // image folder, video file or .safetensors file
  std::string checkpoint;    // R^3 safetensors checkpoint
  std::string model_config;  // model config (YAML / JSON); empty = R^3-Large
  std::string out_dir;       // output folder
  ReconstructionMode mode = ReconstructionMode::kStream;
  std::string preset = "paper";  // stream preset name or YAML file the stream.* options start from
  FrameSourceOptions input_options;
  ReconstructorOptions reconstructor;
  WriterOptions output;
  StreamOptions stream;
  // Not an option of options.yaml: continue the interrupted stream-mode run in out_dir from its
  // last resume snapshot (docs/reliability.md); the options must be those of that run.
  bool resume = false;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Loads the preset into options.stream, then applies the dotted `overrides` to the whole tree
// ("stream.keyframes.novelty_threshold=0.99", "output.voxel_size=0.05"), then Check().
void ResolveReconstructOptions(ReconstructRunOptions& options, const std::vector<std::string>& overrides);

struct ReconstructRunReport {
  int64_t frames = 0, written = 0, rejected = 0, skipped = 0, points = 0;
  int64_t keyframes = 0, resets = 0;
  double seconds = 0.0;       // the whole run: opening the source, loading the network, writing
  double load_seconds = 0.0;  // of which loading the network (so frames / (seconds - load_seconds)
                              // is the throughput of the reconstruction itself)
  std::string device;
  std::string units;          // keyframes.json's: metres (every segment anchored), model or mixed
  std::vector<WrittenSegment> segments;  // keyframes.json's segments
  int64_t resumed_from = -1;  // --resume: the frames the interrupted run had done (its snapshot's)
  int stop_signal = 0;        // stream mode: the SIGINT / SIGTERM that stopped the run after its current
                              // frame (rrr/core/stop_signal.h; the outputs are those of the frames done)
};

// input_options.size == 0 becomes the checkpoint's training input size (its long edge, metadata
// rrr_input_size) when the checkpoint stores one, else 504 (the official default); other sizes are
// kept. Returns where the size came from, for the log.
std::string ResolveInputSize(ReconstructRunOptions& options);

// Resolves the input size (ResolveInputSize), opens options.input and runs.
ReconstructRunReport RunReconstruction(const ReconstructRunOptions& options);

// The same on an already opened frame source (e.g. a dataset sequence, eval/sequence_frame_source.h);
// options.input only names it in options.yaml and messages, options.input_options is not re-applied.
ReconstructRunReport RunReconstruction(const ReconstructRunOptions& options, std::unique_ptr<FrameSource> source);

}  // namespace rrr
