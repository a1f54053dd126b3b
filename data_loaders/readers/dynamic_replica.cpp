// data_loaders/readers/dynamic_replica: Dynamic Replica splits and cameras -> frames.
#include "data_loaders/readers/dynamic_replica.h"

#include <map>
#include <memory>

#include "data_loaders/readers/pytorch3d_annotations.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr char kDynamicReplica[] = "dynamic_replica";

DatasetPtr OpenDynamicReplica(const DatasetOptions& options) {
  options.RequireKnownParams({"camera"});
  const std::string camera = options.Param("camera", "both");
  if (camera != "left" && camera != "right" && camera != "both") {
    throw InputError("option", "params camera", "unknown camera '" + camera + "'", "left, right or both");
  }
  const std::string base = JoinPath(options.root, options.split);
  const std::string ann = JoinPath(base, "frame_annotations_" + options.split + ".jgz");
  RequireFile(ann, "Dynamic Replica annotations for split " + options.split);
  auto by_sequence = std::make_shared<std::map<std::string, std::vector<PyTorch3DFrameAnnotation>>>();
  for (PyTorch3DFrameAnnotation& a : ReadPyTorch3DFrameAnnotations(ann)) {
    if (camera != "both" && a.camera_name != camera) continue;
    const std::string name = a.camera_name.empty() ? a.sequence_name : a.sequence_name + "/" + a.camera_name;
    (*by_sequence)[name].push_back(std::move(a));
  }
  std::vector<std::string> names;
  for (const auto& entry : *by_sequence) names.push_back(entry.first);
  return std::make_unique<ListedDataset>(
      DatasetInfo{kDynamicReplica, "Dynamic Replica (split " + options.split + ", camera " + camera + ")", true, true,
                  true, true},
      options, names, [base, ann, by_sequence](const std::string& name) {
        return MakePyTorch3DSequence(kDynamicReplica, name, base, by_sequence->at(name), true, true, ann);
      });
}

}  // namespace

void RegisterDynamicReplica(DatasetRegistry& registry) {
  registry.Register(kDynamicReplica, "Dynamic Replica: CO3D-style annotations, left/right cameras, metric",
                    OpenDynamicReplica);
}

}  // namespace rrr
