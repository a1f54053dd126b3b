// data_loaders/sequence: an ordered sequence of frames whose pixels are loaded lazily.
//
// A reader parses the cheap per-sequence files (pose lists, calibration, file listings) when it
// opens a sequence and stores one FrameRecord per frame; images and depth maps are read only when
// LoadFrame(i) is called. Clip sampling works on the records alone (poses, intrinsics, times), so
// choosing clips never touches the image files. LoadFrame is const and must be thread-safe: the
// prefetcher calls it from several threads at once.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "data_loaders/frame.h"

namespace rrr {

// What is known about a frame without reading its pixels.
struct FrameRecord {
  int64_t index = 0;       // position in the sequence (0-based, temporal order)
  std::string name;        // file stem or id
  double timestamp = 0.0;  // seconds, or the frame index where the dataset has no times
  bool has_pose = false;
  Rigid3 world_from_cam;  // camera-to-world, OpenCV axes (valid when has_pose)
  bool has_intrinsics = false;
  PinholeIntrinsics intrinsics;  // at the native image resolution (valid when has_intrinsics)
  int width = 0, height = 0;     // native image size, 0 when unknown before loading
  bool distractor = false;       // off-scene view (RobustNeRF clutter, synthetic distractors)
  // Files the frame is made of, by role ("image", "depth", "mask", ...), for data-check and errors.
  std::map<std::string, std::string> files;
};

struct SequenceInfo {
  std::string dataset;    // registry name of the dataset, e.g. "tum_rgbd"
  std::string name;       // sequence id, e.g. "rgbd_dataset_freiburg3_walking_xyz"
  bool metric = false;    // depth / translations in metres
  bool dynamic = false;   // moving content
  bool has_depth = true;  // frames carry ground-truth depth
  bool has_poses = true;  // frames carry ground-truth poses
};

class Sequence {
 public:
  // Reads the pixels of one record into a Frame (must be thread-safe).
  using FrameLoader = std::function<Frame(const FrameRecord& record)>;

  Sequence(SequenceInfo info, std::vector<FrameRecord> records, FrameLoader loader);

  const SequenceInfo& info() const { return info_; }
  const std::string& name() const { return info_.name; }
  std::size_t size() const { return records_.size(); }
  bool empty() const { return records_.empty(); }
  const FrameRecord& record(std::size_t i) const;
  const std::vector<FrameRecord>& records() const { return records_; }

  // Loads frame i, fills the fields the record already knows (index, name, timestamp, pose,
  // flags) where the loader left them unset, and checks the representation (FinalizeFrame).
  Frame LoadFrame(std::size_t i) const;

 private:
  SequenceInfo info_;
  std::vector<FrameRecord> records_;
  FrameLoader loader_;
};

using SequencePtr = std::shared_ptr<const Sequence>;

// The evaluation subsets of the peers (MonST3R / CUT3R): frames first, first + stride, ... of
// `sequence`, at most max_frames of them (0 = no limit). Records are re-indexed from 0; frames are
// loaded by the original sequence. E.g. TUM / ScanNet eval: stride 3, 90 frames; Bonn: first 30,
// 110 frames.
SequencePtr SubsetSequence(const SequencePtr& sequence, std::size_t first, std::size_t stride, std::size_t max_frames);

}  // namespace rrr
