// data_loaders/eval_readers/kitti_depth: KITTI annotated depth, gathered evaluation layout.
#include "data_loaders/eval_readers/kitti_depth.h"

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

SequencePtr OpenKittiSequence(const DatasetOptions& o, const std::string& name) {
  const std::string depth_dir = JoinPath(o.root, "groundtruth_depth_gathered/" + name);
  const std::string image_dir = JoinPath(o.root, "image_gathered/" + name);
  std::vector<FrameRecord> records;
  for (const std::string& file : ListFiles(depth_dir, ".png")) {
    FrameRecord rec;
    rec.name = FileStem(file);
    rec.timestamp = static_cast<double>(records.size());
    rec.files["image"] = JoinPath(image_dir, file);
    rec.files["depth"] = JoinPath(depth_dir, file);
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw InputError(depth_dir, "", "no depth PNGs", "NNNNNNNNNN.png ground-truth depth");
  SequenceInfo info{"kitti_depth", name, true, true, true, false};
  auto full = std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    f.depth = DepthFromUint16(ReadUint16Image(rec.files.at("depth")), kKittiDepthUnit, {}, rec.files.at("depth"));
    f.has_intrinsics = false;
    return f;
  });
  return SubsetSequence(full, o.IntParam("first", 0, 0), o.IntParam("stride", 1, 1), o.IntParam("max_frames", 110, 0));
}

}  // namespace

void RegisterKittiDepth(DatasetRegistry& registry) {
  registry.Register("kitti_depth", "KITTI depth, MonST3R's gathered val_selection_cropped subset (no poses)",
                    [](const DatasetOptions& o) -> DatasetPtr {
                      o.RequireKnownParams({"first", "stride", "max_frames"});
                      RequireDirectory(JoinPath(o.root, "groundtruth_depth_gathered"), "KITTI gathered depth folder");
                      DatasetInfo info{"kitti_depth", "KITTI depth", true, true, true, false};
                      return std::make_unique<ListedDataset>(
                          info, o, ListSubdirectories(JoinPath(o.root, "groundtruth_depth_gathered")),
                          [o](const std::string& name) { return OpenKittiSequence(o, name); });
                    });
}

}  // namespace rrr
