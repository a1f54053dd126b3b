// data_loaders/eval_readers/seven_scenes: 7-Scenes RGB-D sequences.
#include "data_loaders/eval_readers/seven_scenes.h"

#include <sstream>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

constexpr char kColorSuffix[] = ".color.png";

// "sequence2" lines -> "seq-02".
std::vector<std::string> ReadSplit(const std::string& path) {
  std::istringstream lines(ReadFileToString(path));
  std::string line;
  long number = 0;
  std::vector<std::string> seqs;
  while (std::getline(lines, line)) {
    ++number;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) continue;
    const long long n = TrailingNumber(line);
    if (line.rfind("sequence", 0) != 0 || n < 0)
      throw InputError(path, LineLocation(number), "malformed split line", "sequenceN");
    seqs.push_back("seq-" + ZeroPad(n, 2));
  }
  return seqs;
}

SequencePtr OpenSevenScenesSequence(const DatasetOptions& o, const std::string& name) {
  const std::string dir = JoinPath(o.root, name);
  const bool proj = o.Param("depth", "proj") == "proj";
  const PinholeIntrinsics k = proj ? PinholeIntrinsics{525, 525, 320, 240} : PinholeIntrinsics{585, 585, 320, 240};
  std::vector<FrameRecord> records;
  for (const std::string& file : ListFiles(dir, kColorSuffix)) {
    const std::string stem = file.substr(0, file.size() - sizeof(kColorSuffix) + 1);  // "frame-000000"
    FrameRecord rec;
    rec.name = stem;
    rec.timestamp = static_cast<double>(records.size());
    rec.files["image"] = JoinPath(dir, file);
    rec.files["depth"] = JoinPath(dir, stem + (proj ? ".depth.proj.png" : ".depth.png"));
    rec.files["pose"] = JoinPath(dir, stem + ".pose.txt");
    RequireFile(rec.files["pose"], "7-Scenes pose of " + stem);
    rec.world_from_cam = Rigid3::FromMatrix(ReadMatrix4Text(rec.files["pose"]));
    rec.has_pose = true;
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw InputError(dir, "", "no frame-NNNNNN.color.png files", "7-Scenes frames");
  SequenceInfo info{"7scenes", name, true, false, true, true};
  auto full = std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    f.depth = DepthFromUint16(ReadUint16Image(rec.files.at("depth")), kMillimetre, {65535}, rec.files.at("depth"));
    ZeroDepthOutsideRange(f.depth, 1e-3, 10.0);
    return f;
  });
  return SubsetSequence(full, o.IntParam("first", 0, 0), o.IntParam("stride", 1, 1), o.IntParam("max_frames", 0, 0));
}

}  // namespace

void RegisterSevenScenes(DatasetRegistry& registry) {
  registry.Register("7scenes", "Microsoft 7-Scenes (TestSplit sequences; re-projected depth)",
                    [](const DatasetOptions& o) -> DatasetPtr {
                      o.RequireKnownParams({"depth", "first", "stride", "max_frames"});
                      const std::string depth = o.Param("depth", "proj");
                      if (depth != "proj" && depth != "raw") {
                        throw InputError("option", "params.depth", "unknown value '" + depth + "'", "proj or raw");
                      }
                      if (o.split != "test" && o.split != "train" && o.split != "all") {
                        throw InputError("option", "split", "unknown split '" + o.split + "'", "test, train or all");
                      }
                      RequireDirectory(o.root, "7-Scenes root");
                      std::vector<std::string> names;
                      for (const std::string& scene : ListSubdirectories(o.root)) {
                        const std::string scene_dir = JoinPath(o.root, scene);
                        std::vector<std::string> seqs;
                        if (o.split == "all") {
                          for (const std::string& s : ListSubdirectories(scene_dir))
                            if (s.rfind("seq-", 0) == 0) seqs.push_back(s);
                        } else {
                          const std::string split_file =
                              JoinPath(scene_dir, o.split == "test" ? "TestSplit.txt" : "TrainSplit.txt");
                          if (!IsFile(split_file)) continue;
                          seqs = ReadSplit(split_file);
                        }
                        for (const std::string& s : seqs) names.push_back(scene + "/" + s);
                      }
                      DatasetInfo info{"7scenes", "Microsoft 7-Scenes", true, false, true, true};
                      return std::make_unique<ListedDataset>(
                          info, o, names, [o](const std::string& name) { return OpenSevenScenesSequence(o, name); });
                    });
}

}  // namespace rrr
