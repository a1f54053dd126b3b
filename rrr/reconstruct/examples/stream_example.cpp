// stream_example: the smallest complete use of the streaming reconstructor API
// (docs/streaming.md, "Reconstructor API"): open a frame source, load an R^3 checkpoint, push
// frames one at a time and use each result as it arrives; nothing is written to disk.
//
//   stream_example INPUT CHECKPOINT [MODEL_CONFIG] [PRESET]
//
// INPUT is an image folder, a video or a .safetensors file with an `images` tensor.
#include <cstdio>
#include <exception>

#include "rrr/reconstruct/frame_source.h"
#include "rrr/reconstruct/reconstructor.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s INPUT CHECKPOINT [MODEL_CONFIG] [PRESET]\n", argv[0]);
    return 1;
  }
  try {
    const std::string model_config = argc > 3 ? argv[3] : "";
    const std::string preset = argc > 4 ? argv[4] : "paper";
    rrr::FrameSourceOptions input;  // official resize to 504, every frame
    std::unique_ptr<rrr::FrameSource> source = rrr::OpenFrameSource(argv[1], input);
    auto network = rrr::LoadReconstructionNetwork(argv[2], model_config, "cpu");
    rrr::Reconstructor reconstructor(network, rrr::ResolveStreamOptions(preset, {}), {});
    while (std::optional<rrr::SourceFrame> frame = source->Next()) {
      const rrr::ReconstructedFrame r = reconstructor.Push(*frame);
      if (!r.accepted) {
        std::printf("frame %lld rejected (score %.3f)\n", static_cast<long long>(r.frame), r.score);
        continue;
      }
      const Eigen::Vector3d c = r.world_from_cam.translation();  // camera centre in the world
      std::printf("frame %lld  centre %+.4f %+.4f %+.4f  fx %.1f  %s  context %zu  segment %d\n",
                  static_cast<long long>(r.frame), c.x(), c.y(), c.z(), r.intrinsics.fx,
                  r.keyframe ? "keyframe" : "        ", r.cache.size(), r.segment);
    }
    const rrr::StreamSummary summary = reconstructor.Finish();
    std::printf("%lld frames, %lld accepted, %lld keyframe admissions, %lld resets\n",
                static_cast<long long>(summary.frames), static_cast<long long>(summary.accepted),
                static_cast<long long>(summary.keyframe_admissions), static_cast<long long>(summary.resets));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
