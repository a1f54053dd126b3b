// Tests of the frame / sequence / dataset / registry layer (data_loaders/{frame,sequence,dataset,registry}).
#include <atomic>

#include <gtest/gtest.h>

#include "data_loaders/registry.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

Sequence MakeSequence(std::atomic<int>* loads) {
  std::vector<FrameRecord> records(3);
  for (int i = 0; i < 3; ++i) {
    records[i].name = "f" + std::to_string(i);
    records[i].timestamp = 0.5 * i;
    records[i].has_pose = true;
    records[i].world_from_cam = Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i, 0, 0));
    records[i].has_intrinsics = true;
    records[i].intrinsics = PinholeIntrinsics{10, 10, 2, 1.5};
  }
  SequenceInfo info{"toy", "seq", true, false, true, true};
  return Sequence(info, records, [loads](const FrameRecord& r) {
    ++*loads;
    Frame f;
    f.image = cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
    f.depth = cv::Mat(3, 4, CV_32FC1, cv::Scalar(2.0f + r.index));
    f.depth.at<float>(0, 0) = NAN;
    f.depth.at<float>(0, 1) = -1.0f;
    return f;
  });
}

TEST(Sequence, LoadsLazilyAndFillsRecordFields) {
  std::atomic<int> loads{0};
  const Sequence seq = MakeSequence(&loads);
  EXPECT_EQ(loads, 0);  // opening reads no pixels
  ASSERT_EQ(seq.size(), 3u);
  EXPECT_EQ(seq.record(2).index, 2);
  const Frame f = seq.LoadFrame(2);
  EXPECT_EQ(loads, 1);
  EXPECT_EQ(f.name, "f2");
  EXPECT_DOUBLE_EQ(f.timestamp, 1.0);
  EXPECT_TRUE(f.has_pose);
  EXPECT_DOUBLE_EQ(f.world_from_cam.translation().x(), 2.0);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 10.0);
  EXPECT_TRUE(f.metric);
  // Invalid depth (NaN, negative) is 0 and masked out.
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);
  EXPECT_EQ(f.depth.at<float>(0, 1), 0.0f);
  EXPECT_EQ(f.valid_mask.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(f.valid_mask.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(f.valid_mask.at<uint8_t>(1, 1), 255);
  EXPECT_FLOAT_EQ(f.depth.at<float>(1, 1), 4.0f);
}

TEST(Frame, FinalizeRejectsMismatchedDepth) {
  Frame f;
  f.image = cv::Mat(3, 4, CV_8UC3);
  f.depth = cv::Mat(2, 4, CV_32FC1, cv::Scalar(1.0f));
  f.intrinsics = PinholeIntrinsics{1, 1, 0, 0};
  EXPECT_THROW(FinalizeFrame(f, "x.png"), InputError);
  f.depth = cv::Mat(3, 4, CV_32FC1, cv::Scalar(1.0f));
  f.intrinsics.fx = -1;
  EXPECT_THROW(FinalizeFrame(f, "x.png"), InputError);
}

class ToyDataset : public Dataset {
 public:
  explicit ToyDataset(const DatasetOptions& o) : options_(o) { o.RequireKnownParams({"camera"}); }
  DatasetInfo Info() const override { return {"toy", "a toy", true, false, true, true}; }
  std::vector<std::string> ListSequences() const override { return FilterSequences({"a", "b", "c"}, options_); }
  SequencePtr OpenSequence(const std::string& name) const override {
    return std::make_shared<Sequence>(SequenceInfo{"toy", name}, std::vector<FrameRecord>{},
                                      [](const FrameRecord&) { return Frame(); });
  }

 private:
  DatasetOptions options_;
};

TEST(Registry, OpensByNameAndRejectsUnknownNamesAndParams) {
  DatasetRegistry registry;
  registry.Register("toy", "a toy", [](const DatasetOptions& o) { return std::make_unique<ToyDataset>(o); });
  EXPECT_EQ(registry.Names(), std::vector<std::string>{"toy"});
  DatasetOptions o;
  o.name = "toy";
  o.root = "/nonexistent";
  o.sequences = {"c", "a"};
  o.params = {"camera=left"};
  EXPECT_EQ(o.Param("camera"), "left");
  EXPECT_EQ(o.Param("cam", "x"), "x");
  const DatasetPtr d = registry.Open(o);
  EXPECT_EQ(d->ListSequences(), (std::vector<std::string>{"a", "c"}));  // dataset order kept
  o.sequences = {"zzz"};
  EXPECT_THROW(registry.Open(o)->ListSequences(), InputError);
  o.sequences.clear();
  o.params = {"colour=red"};
  EXPECT_THROW(registry.Open(o), InputError);
  o.params = {"novalue"};
  EXPECT_THROW(registry.Open(o), InputError);
  o.params.clear();
  o.name = "tom";
  try {
    registry.Open(o);
    FAIL() << "unknown name accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("toy"), std::string::npos);  // lists the known names
  }
  EXPECT_THROW(registry.Register("toy", "", [](const DatasetOptions& o) { return std::make_unique<ToyDataset>(o); }),
               Error);
}

TEST(Options, DatasetOptionsFromYaml) {
  DatasetOptions o;
  ApplyYamlText(VisitOf(o), "name: tum_rgbd\nroot: /data/tum\nsplit: test\nparams: [subset=90]\n", "cfg.yaml");
  EXPECT_EQ(o.name, "tum_rgbd");
  EXPECT_EQ(o.root, "/data/tum");
  EXPECT_EQ(o.Param("subset"), "90");
  EXPECT_EQ(o.IntParam("subset", 0), 90);
  EXPECT_THROW(ApplyYamlText(VisitOf(o), "rooot: /x\n", "cfg.yaml"), InputError);
  o.params = {"stride=abc"};
  EXPECT_THROW(o.IntParam("stride", 1), InputError);
  o.params = {"stride=0"};
  EXPECT_THROW(o.IntParam("stride", 1, 1), InputError);
}

}  // namespace
}  // namespace rrr
