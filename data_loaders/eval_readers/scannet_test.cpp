// data_loaders/eval_readers/scannet_test: the 90-frame stride-3 ScanNet test subsets.
#include "data_loaders/eval_readers/scannet_test.h"

#include "rrr/core/error.h"

namespace rrr {
namespace {

class ScanNetTestDataset : public Dataset {
 public:
  explicit ScanNetTestDataset(const DatasetOptions& o) : options_(o) {
    o.RequireKnownParams({"first", "stride", "max_frames"});
    DatasetOptions inner = o;
    inner.name = "scannet";
    inner.split = "test";
    inner.params.clear();
    scannet_ = DatasetRegistry::Builtin().Open(inner);
  }
  DatasetInfo Info() const override {
    return {"scannet_test", "ScanNet scans_test, 90 frames at stride 3 per scene", true, false, true, true};
  }
  std::vector<std::string> ListSequences() const override { return scannet_->ListSequences(); }
  SequencePtr OpenSequence(const std::string& name) const override {
    SequencePtr full = scannet_->OpenSequence(name);
    return SubsetSequence(full, options_.IntParam("first", 0, 0), options_.IntParam("stride", 3, 1),
                          options_.IntParam("max_frames", 90, 0));
  }

 private:
  DatasetOptions options_;
  DatasetPtr scannet_;
};

}  // namespace

void RegisterScanNetTest(DatasetRegistry& registry) {
  registry.Register("scannet_test", "ScanNet test scenes, 90-frame stride-3 evaluation subsets",
                    [](const DatasetOptions& o) { return std::make_unique<ScanNetTestDataset>(o); });
}

}  // namespace rrr
