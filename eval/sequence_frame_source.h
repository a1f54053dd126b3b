// eval/sequence_frame_source: a dataset sequence (data_loaders/sequence.h) as a FrameSource
// (rrr/reconstruct/frame_source.h), so a benchmark runner streams a dataset's evaluation subset through
// RunReconstruction directly -- no temporary image files, and exactly the frames the ground truth
// of the runner holds, in the same order.
//
// Each frame's RGB image (Frame::image, as the reader decoded it) goes through MakeSourceFrame: the
// official R^3 resize to `size` on the long edge, the crop to multiples of the patch size and the
// ImageNet normalisation, as for an image folder. frame_stride / max_frames apply on top of the
// sequence (benchmarks select their frames through the reader's params and keep 1 / 0 here).
// A frame that cannot be loaded is an InputError (unlike an image folder, where it is skipped):
// skipping it would shift every later prediction against its ground truth.
//
// Also an explicit image list (the robustness benchmarks' planned streams, whose frames come from
// several scenes): each file read with OpenCV as an image folder reads it (EXIF orientation
// applied), unreadable files skipped and recorded like an image folder's, so the run's
// keyframes.json says which stream positions were skipped. A stream holds one frame size, but
// distractors come from other scenes and cameras: an image whose size differs from the first
// readable image's is first resized to cover that size (aspect kept; INTER_AREA when shrinking,
// INTER_CUBIC when enlarging) and centre-cropped to it, so every frame reaches the network at the
// first frame's size.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data_loaders/sequence.h"
#include "rrr/reconstruct/frame_source.h"

namespace rrr {

// `description` names the sequence in logs (e.g. "tum_rgbd DIR/rgbd_dataset_freiburg3_walking_xyz").
std::unique_ptr<FrameSource> OpenSequenceFrameSource(SequencePtr sequence, const FrameSourceOptions& options,
                                                     const std::string& description);

// `files` in stream order; frame_stride / max_frames apply as for an image folder.
std::unique_ptr<FrameSource> OpenImageListFrameSource(std::vector<std::string> files, const FrameSourceOptions& options,
                                                      const std::string& description);

}  // namespace rrr
