// data_loaders/eval_readers/sintel: Sintel .dpt depth and .cam cameras.
#include "data_loaders/eval_readers/sintel.h"

#include <algorithm>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

const std::vector<std::string> kEvalSequences = {"alley_2",    "ambush_4",   "ambush_5", "ambush_6", "cave_2",
                                                 "cave_4",     "market_2",   "market_5", "market_6", "shaman_3",
                                                 "sleeping_1", "sleeping_2", "temple_2", "temple_3"};

SequencePtr OpenSintelSequence(const DatasetOptions& o, const std::string& name) {
  const std::string pass = o.Param("pass", "final");
  const std::string depth_dir = JoinPath(o.root, "depth/" + name);
  std::vector<FrameRecord> records;
  for (const std::string& file : ListFiles(depth_dir, ".dpt")) {
    const std::string stem = FileStem(file);
    FrameRecord rec;
    rec.name = stem;
    rec.timestamp = static_cast<double>(records.size());
    rec.files["image"] = JoinPath(o.root, pass + "/" + name + "/" + stem + ".png");
    rec.files["depth"] = JoinPath(depth_dir, file);
    rec.files["camera"] = JoinPath(o.root, "camdata_left/" + name + "/" + stem + ".cam");
    RequireFile(rec.files["camera"], "Sintel camera of " + stem);
    const SintelCamera cam = ReadSintelCamera(rec.files["camera"]);
    rec.has_pose = true;
    rec.world_from_cam = WorldFromCamFromExtrinsic(cam.cam_from_world);
    RequireFinitePose(rec.world_from_cam, rec.files["camera"], "extrinsic");
    rec.has_intrinsics = true;
    rec.intrinsics = PinholeIntrinsics{cam.K(0, 0), cam.K(1, 1), cam.K(0, 2), cam.K(1, 2)};
    rec.intrinsics.Check(rec.files["camera"]);
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw InputError(depth_dir, "", "no .dpt files", "frame_NNNN.dpt depth files");
  SequenceInfo info{"sintel", name, false, true, true, true};
  auto full = std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    f.depth = ReadSintelDepth(rec.files.at("depth"));
    return f;
  });
  return SubsetSequence(full, o.IntParam("first", 0, 0), o.IntParam("stride", 1, 1), o.IntParam("max_frames", 0, 0));
}

}  // namespace

void RegisterSintel(DatasetRegistry& registry) {
  registry.Register(
      "sintel", "MPI Sintel training (.dpt depth, .cam cameras; 14 eval sequences by default)",
      [](const DatasetOptions& o) -> DatasetPtr {
        o.RequireKnownParams({"pass", "set", "first", "stride", "max_frames"});
        const std::string pass = o.Param("pass", "final"), set = o.Param("set", "eval");
        if (pass != "final" && pass != "clean") {
          throw InputError("option", "params.pass", "unknown pass '" + pass + "'", "final or clean");
        }
        if (set != "eval" && set != "all") {
          throw InputError("option", "params.set", "unknown set '" + set + "'", "eval or all");
        }
        RequireDirectory(JoinPath(o.root, "depth"), "Sintel depth folder");
        std::vector<std::string> names;
        for (const std::string& seq : ListSubdirectories(JoinPath(o.root, "depth"))) {
          if (set == "all" || std::find(kEvalSequences.begin(), kEvalSequences.end(), seq) != kEvalSequences.end())
            names.push_back(seq);
        }
        DatasetInfo info{"sintel", "MPI Sintel", false, true, true, true};
        return std::make_unique<ListedDataset>(info, o, names,
                                               [o](const std::string& name) { return OpenSintelSequence(o, name); });
      });
}

}  // namespace rrr
