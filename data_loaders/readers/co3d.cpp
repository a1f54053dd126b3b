// data_loaders/readers/co3d: CO3Dv2 categories and sequences -> frames.
#include "data_loaders/readers/co3d.h"

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/pytorch3d_annotations.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

// ---- CO3Dv2 ----

constexpr char kCo3d[] = "co3dv2";

std::set<std::string> SequencesInSetList(const std::string& path, const std::string& split) {
  const nlohmann::json j = ReadJsonFile(path);
  if (!j.is_object() || !j.contains(split) || !j[split].is_array()) {
    throw InputError(path, split, "split missing from the set list",
                     "a list \"" + split + "\": [[seq, frame, path], ...]");
  }
  std::set<std::string> names;
  for (const auto& entry : j[split]) {
    if (!entry.is_array() || entry.empty() || !entry[0].is_string()) {
      throw InputError(path, split, "malformed entry", "[sequence_name, frame_number, image_path]");
    }
    names.insert(entry[0].get<std::string>());
  }
  return names;
}

DatasetPtr OpenCo3d(const DatasetOptions& options) {
  options.RequireKnownParams({"set_list"});
  RequireDirectory(options.root, "CO3Dv2 root");
  const std::string set_list = options.Param("set_list");
  if (options.split != "all" && set_list.empty()) {
    throw InputError("option", "params set_list", "split '" + options.split + "' needs a set list",
                     "set_list=<file in <category>/set_lists/>, or split all");
  }
  // Sequence names come from the annotation files, which are parsed once here (they also hold
  // the cameras) and shared by the openers.
  auto by_sequence = std::make_shared<std::map<std::string, std::vector<PyTorch3DFrameAnnotation>>>();
  std::vector<std::string> names;
  for (const std::string& category : ListSubdirectories(options.root)) {
    const std::string ann = JoinPath(options.root, category + "/frame_annotations.jgz");
    if (!IsFile(ann)) continue;
    std::set<std::string> keep;
    if (options.split != "all")
      keep = SequencesInSetList(JoinPath(options.root, category + "/set_lists/" + set_list), options.split);
    for (PyTorch3DFrameAnnotation& a : ReadPyTorch3DFrameAnnotations(ann)) {
      if (options.split != "all" && !keep.count(a.sequence_name)) continue;
      (*by_sequence)[category + "/" + a.sequence_name].push_back(std::move(a));
    }
  }
  for (const auto& entry : *by_sequence) names.push_back(entry.first);
  const std::string root = options.root;
  return std::make_unique<ListedDataset>(
      DatasetInfo{kCo3d, "CO3Dv2 object-centric videos (split " + options.split + ")", false, false, true, true},
      options, names, [root, by_sequence](const std::string& name) {
        const std::string category = name.substr(0, name.find('/'));
        return MakePyTorch3DSequence(kCo3d, name, root, by_sequence->at(name), false, false,
                                     JoinPath(root, category + "/frame_annotations.jgz"));
      });
}

}  // namespace

void RegisterCo3dV2(DatasetRegistry& registry) {
  registry.Register(kCo3d, "CO3Dv2: float16-bit depth PNGs, PyTorch3D R/T and NDC intrinsics", OpenCo3d);
}

}  // namespace rrr
