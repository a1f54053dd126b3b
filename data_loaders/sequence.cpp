// data_loaders/sequence: lazily loaded frame sequences.
#include "data_loaders/sequence.h"

#include <utility>

#include "rrr/core/error.h"

namespace rrr {

Sequence::Sequence(SequenceInfo info, std::vector<FrameRecord> records, FrameLoader loader)
    : info_(std::move(info)), records_(std::move(records)), loader_(std::move(loader)) {
  RRR_CHECK(loader_ != nullptr) << "sequence " << info_.name << " has no frame loader";
  for (std::size_t i = 0; i < records_.size(); ++i) records_[i].index = static_cast<int64_t>(i);
}

const FrameRecord& Sequence::record(std::size_t i) const {
  RRR_CHECK(i < records_.size()) << "frame " << i << " of " << records_.size() << " in " << info_.name;
  return records_[i];
}

Frame Sequence::LoadFrame(std::size_t i) const {
  const FrameRecord& rec = record(i);
  Frame frame = loader_(rec);
  frame.index = rec.index;
  if (frame.name.empty()) frame.name = rec.name;
  frame.timestamp = rec.timestamp;
  if (rec.has_pose) {  // the record is authoritative; otherwise the loader's pose (if any) stays
    frame.world_from_cam = rec.world_from_cam;
    frame.has_pose = true;
  }
  if (rec.has_intrinsics) {
    frame.intrinsics = rec.intrinsics;
    frame.has_intrinsics = true;
  }
  frame.metric = info_.metric;
  frame.dynamic = info_.dynamic;
  frame.distractor = rec.distractor;
  const auto image_file = rec.files.find("image");
  const std::string source =
      image_file != rec.files.end() ? image_file->second : info_.dataset + "/" + info_.name + "/" + rec.name;
  FinalizeFrame(frame, source);
  return frame;
}

SequencePtr SubsetSequence(const SequencePtr& sequence, std::size_t first, std::size_t stride, std::size_t max_frames) {
  RRR_CHECK(sequence != nullptr && stride >= 1) << "SubsetSequence needs a sequence and stride >= 1";
  std::vector<FrameRecord> records;
  std::vector<std::size_t> original;
  for (std::size_t i = first; i < sequence->size(); i += stride) {
    if (max_frames > 0 && records.size() == max_frames) break;
    records.push_back(sequence->record(i));
    original.push_back(i);
  }
  // Pose and intrinsics stay in the records; the loader of the original sequence reads pixels.
  auto loader = [sequence, original](const FrameRecord& rec) {
    Frame f = sequence->LoadFrame(original.at(static_cast<std::size_t>(rec.index)));
    return f;
  };
  return std::make_shared<Sequence>(sequence->info(), std::move(records), loader);
}

}  // namespace rrr
