// tests/reconstruct/reconstruct_resume_test: a stream saved after any frame (Reconstructor::SaveState +
// the back-end call journal) and restored into a fresh reconstructor goes on exactly as the
// uninterrupted stream, across a forced segment reset with the official depth-RANSAC bridge fusion;
// the journal's reader refuses torn and foreign records.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "rrr/core/error.h"
#include "rrr/io/npy.h"
#include "rrr/io/safetensors.h"
#include "rrr/stream/backend_journal.h"
#include "rrr/reconstruct/reconstructor.h"
#include "rrr/stream/stream_options.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
const std::string kData = RRR_TEST_DATA_DIR;

struct Clip {
  std::shared_ptr<Da3NetworkImpl> network;
  std::vector<SourceFrame> frames;
  StreamOptions stream;
};

// The official fallback_small run's setting: a forced reset after frame 5, bridge [3, 4, 5].
const Clip& TinyClipWithAReset() {
  static const Clip clip = [] {
    Clip c;
    c.network = LoadReconstructionNetwork(kData + "/parity/r3_tiny_a/weights.safetensors",
                                          kData + "/parity/r3_tiny_a/model.json", "cpu");
    FrameSourceOptions input;
    input.input_key = "stream_images";
    auto source = OpenFrameSource(kData + "/reconstruct/r3_tiny_a/inputs.safetensors", input);
    while (auto f = source->Next()) c.frames.push_back(std::move(*f));
    c.stream = ResolveStreamOptions("official-strided", {"segment.max_segment_frames=6", "segment.min_segment_frames=4",
                                                         "segment.num_bridge_frames=3"});
    return c;
  }();
  return clip;
}

void ExpectSameFrame(const ReconstructedFrame& a, const ReconstructedFrame& b) {
  SCOPED_TRACE("frame " + std::to_string(a.frame));
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_TRUE(a.cam_from_world.rotation() == b.cam_from_world.rotation());
  EXPECT_TRUE(a.cam_from_world.translation() == b.cam_from_world.translation());
  EXPECT_TRUE(a.depth == b.depth);
  EXPECT_TRUE(a.confidence == b.confidence);
  EXPECT_EQ(a.keyframe, b.keyframe);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.scale_factor, b.scale_factor);
  EXPECT_EQ(a.cache, b.cache);
  EXPECT_EQ(a.reset, b.reset);
  EXPECT_EQ(a.replay.accepted, b.replay.accepted);
  EXPECT_EQ(a.replay.scale, b.replay.scale);
  EXPECT_EQ(a.metric, b.metric);
  EXPECT_EQ(a.aligned_edges, b.aligned_edges);
}

// Stops the stream after every frame, restores it into a fresh reconstructor and compares the rest.
void ExpectResumesAfterEveryFrame(const ReconstructorOptions& options, const std::string& tag,
                                  const StreamOptions* stream_options = nullptr) {
  const Clip& clip = TinyClipWithAReset();
  const StreamOptions& stream = stream_options != nullptr ? *stream_options : clip.stream;
  ASSERT_EQ(clip.frames.size(), 10u);
  std::vector<ReconstructedFrame> whole;
  {
    Reconstructor r(clip.network, stream, options);
    for (const SourceFrame& f : clip.frames) whole.push_back(r.Push(f));
  }
  bool reset_seen = false;
  for (const auto& f : whole) reset_seen |= f.reset != ResetReason::kNone;
  ASSERT_TRUE(reset_seen) << "the clip should cross a segment reset";
  const fs::path dir = fs::temp_directory_path() / ("rrr_resume_" + tag + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (size_t stop = 1; stop < clip.frames.size(); ++stop) {
    SCOPED_TRACE("stopped after " + std::to_string(stop) + " frames");
    const std::string journal_path = (dir / "journal.bin").string(), state_path = (dir / "state.safetensors").string();
    int64_t journal_bytes = 0;
    {
      BackendJournalWriter journal(journal_path, -1);
      Reconstructor r(clip.network, stream, options);
      r.SetBackendJournal(&journal);
      for (size_t k = 0; k < stop; ++k) r.Push(clip.frames[k]);
      SafetensorsWriter state;
      r.SaveState(state);
      journal_bytes = journal.Flush();
      state.Write(state_path);
      // Pushed after the snapshot: the journal's tail past journal_bytes is not part of the state.
      r.Push(clip.frames[stop]);
    }
    Reconstructor resumed(clip.network, stream, options);
    resumed.RestoreState(SafetensorsReader(state_path), ReadBackendJournal(journal_path, journal_bytes));
    for (size_t k = stop; k < clip.frames.size(); ++k) ExpectSameFrame(whole[k], resumed.Push(clip.frames[k]));
  }
  fs::remove_all(dir);
}

TEST(ReconstructResume, RestoredAfterEveryFrameGoesOnAsTheUninterruptedStream) {
  ExpectResumesAfterEveryFrame(ReconstructorOptions(), "plain");
}

// With metric anchoring the journal holds the anchors (frame 0, the reset's bridge) and the state
// the kept frames' geometry, so a resumed stream anchors its later reset as the whole one does.
TEST(ReconstructResume, MetricAnchoredStreamResumesExactly) {
  const Clip& clip = TinyClipWithAReset();
  const fs::path maps = fs::temp_directory_path() / ("rrr_resume_maps_" + std::to_string(::getpid()));
  fs::create_directories(maps);
  for (const SourceFrame& f : clip.frames) {
    std::vector<float> depth(static_cast<size_t>(f.width) * f.height);
    for (size_t k = 0; k < depth.size(); ++k) depth[k] = 1.5f + 0.01f * static_cast<float>(k % 97) + 0.1f * f.index;
    char name[32];
    std::snprintf(name, sizeof(name), "%06lld.npy", static_cast<long long>(f.source_index));
    WriteNpy((maps / name).string(), MakeNpyFloat32({f.height, f.width}, depth.data()));
  }
  ReconstructorOptions options;
  options.metric_depth = maps.string();
  {
    Reconstructor r(clip.network, clip.stream, options);
    int anchored = 0;
    for (const SourceFrame& f : clip.frames) {
      const ReconstructedFrame out = r.Push(f);
      if (out.metric_anchor && out.metric_anchor->scale) ++anchored;
    }
    ASSERT_EQ(anchored, 2) << "frame 0 and the reset should both be anchored";
  }
  ExpectResumesAfterEveryFrame(options, "metric");
  fs::remove_all(maps);
}

// Metric depth maps of the clip's frames (metres, by source index), a smooth pattern per frame.
fs::path WriteClipDepthMaps(const std::string& tag, float step_per_frame) {
  const Clip& clip = TinyClipWithAReset();
  const fs::path maps = fs::temp_directory_path() / ("rrr_resume_" + tag + "_" + std::to_string(::getpid()));
  fs::create_directories(maps);
  for (const SourceFrame& f : clip.frames) {
    std::vector<float> depth(static_cast<size_t>(f.width) * f.height);
    for (size_t k = 0; k < depth.size(); ++k) {
      depth[k] = 1.5f + 0.01f * static_cast<float>(k % 97) + step_per_frame * static_cast<float>(f.index);
    }
    char name[32];
    std::snprintf(name, sizeof(name), "%06lld.npy", static_cast<long long>(f.source_index));
    WriteNpy((maps / name).string(), MakeNpyFloat32({f.height, f.width}, depth.data()));
  }
  return maps;
}

// With stream.metric.align_edges the state also holds the cached frames' grey levels and depth, and
// a resumed stream aligns its edges as the whole one does. The gates are opened so that every edge
// is replaced by its alignment (the clip's maps are made up, not the scene's).
TEST(ReconstructResume, StreamWithAlignedEdgesResumesExactly) {
  const Clip& clip = TinyClipWithAReset();
  const fs::path maps = WriteClipDepthMaps("align", 0.0f);
  ReconstructorOptions options;
  options.metric_depth = maps.string();
  StreamOptions stream = clip.stream;
  stream.metric.align_edges = true;
  stream.metric.align_min_overlap = 0.0;
  stream.metric.align_max_gray_rmse = 1e9;
  stream.metric.align_max_disagreement = 1e9;
  {
    Reconstructor r(clip.network, stream, options);
    int aligned = 0;
    for (const SourceFrame& f : clip.frames) {
      const ReconstructedFrame out = r.Push(f);
      EXPECT_GE(out.aligned_edges, 0);
      aligned += out.aligned_edges;
    }
    ASSERT_GT(aligned, 0) << "edges should have been aligned";
  }
  ExpectResumesAfterEveryFrame(options, "aligned", &stream);
  // Without metric depth maps there is nothing to align to.
  EXPECT_THROW(Reconstructor(clip.network, stream, ReconstructorOptions()), InputError);
  fs::remove_all(maps);
}

TEST(ReconstructResume, StateOfAnotherJournalIsRefused) {
  const Clip& clip = TinyClipWithAReset();
  Reconstructor r(clip.network, clip.stream, ReconstructorOptions());
  for (size_t k = 0; k < 4; ++k) r.Push(clip.frames[k]);
  SafetensorsWriter state;
  r.SaveState(state);
  const fs::path path = fs::temp_directory_path() / ("rrr_resume_state_" + std::to_string(::getpid()) + ".safetensors");
  state.Write(path.string());
  Reconstructor other(clip.network, clip.stream, ReconstructorOptions());
  // An empty journal replays to an empty context, not the saved cache of four frames.
  EXPECT_THROW(other.RestoreState(SafetensorsReader(path.string()), {}), InputError);
  fs::remove(path);
}

TEST(BackendJournal, RecordsRoundTripAndTornOrForeignRecordsAreInputErrors) {
  BackendCall push;
  push.frame = 7;
  push.token = {0.25, -1.5, 3.0};
  PairEdge e;
  e.reference = 3;
  e.target_from_reference = Rigid3(Eigen::Quaterniond(0.9, 0.1, 0.3, -0.2).normalized(), Eigen::Vector3d(1, 2, 3));
  e.rotation_logit = 0.7;
  e.translation_logit = -0.4;
  e.quaternion_norm = 1.25;
  push.edges = {e, e};
  BackendCall fuse;
  fuse.kind = BackendCall::Kind::kCompleteReset;
  fuse.bridge_edges = {{5, e}};
  fuse.depth_scale = 0.875;
  const std::string data = EncodeBackendCall(push) + EncodeBackendCall(fuse);
  const std::vector<BackendCall> calls = ParseBackendJournal(data, "journal");
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[0].frame, 7);
  EXPECT_EQ(calls[0].token, push.token);
  ASSERT_EQ(calls[0].edges.size(), 2u);
  EXPECT_TRUE(calls[0].edges[1].target_from_reference.rotation() == e.target_from_reference.rotation());
  EXPECT_EQ(calls[0].edges[1].quaternion_norm, 1.25);
  EXPECT_EQ(calls[1].kind, BackendCall::Kind::kCompleteReset);
  EXPECT_EQ(calls[1].bridge_edges.at(0).target, 5);
  EXPECT_EQ(calls[1].depth_scale, 0.875);
  for (size_t cut = 1; cut < data.size(); ++cut) {
    if (cut == EncodeBackendCall(push).size()) continue;  // a whole first record
    EXPECT_THROW(ParseBackendJournal(data.substr(0, cut), "journal"), InputError) << "cut at " << cut;
  }
  std::string foreign = data;
  foreign[4] = 9;  // record kind
  EXPECT_THROW(ParseBackendJournal(foreign, "journal"), InputError);
}

}  // namespace
}  // namespace rrr
