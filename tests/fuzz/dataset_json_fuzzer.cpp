// tests/fuzz/dataset_json_fuzzer: the dataset readers' JSON metadata parsers (data_loaders/readers,
// data_loaders/eval_readers), each through its real reader on a scratch dataset
// (tests/fuzz/dataset_fixture.h): nerfstudio transforms.json (dl3dv, dl3dv_benchmark), the
// CO3Dv2 / Dynamic Replica frame annotations (ReadPyTorch3DFrameAnnotations, gzipped as the
// release ships them) and CO3Dv2 set lists, MVS-Synth poses/NNNN.json, OmniWorld-Game
// split_info.json and camera/split_<k>.json, ScanNet++ pose_intrinsic_imu.json, WildRGB-D metadata
// and scene lists. The first byte of the input picks the file (kParsers, 'a' first).
#include <opencv2/core.hpp>

#include "data_loaders/eval_readers/dl3dv_benchmark.h"
#include "data_loaders/readers/co3d.h"
#include "data_loaders/readers/dl3dv.h"
#include "data_loaders/readers/dynamic_replica.h"
#include "data_loaders/readers/mvs_synth.h"
#include "data_loaders/readers/omniworld.h"
#include "data_loaders/readers/reader_util.h"
#include "data_loaders/readers/scannetpp.h"
#include "data_loaders/readers/wildrgbd.h"
#include "tests/fuzz/dataset_fixture.h"

namespace {

using rrr::fuzz::FixtureRoot;
using rrr::fuzz::OpenAndCheck;
using rrr::fuzz::Options;
using rrr::fuzz::WriteFile;

const rrr::DatasetRegistry& Readers() {
  static const rrr::DatasetRegistry registry = rrr::fuzz::RegistryOf(
      {rrr::RegisterDl3dv, rrr::RegisterDl3dvBenchmark, rrr::RegisterCo3dV2, rrr::RegisterDynamicReplica,
       rrr::RegisterMvsSynth, rrr::RegisterOmniWorldGame, rrr::RegisterScanNetPP, rrr::RegisterWildRgbd});
  return registry;
}

// One valid CO3Dv2 frame annotation, for the set-list fixture.
constexpr char kCo3dAnnotation[] = R"([{"sequence_name": "110_13051_23361", "frame_number": 1,
  "frame_timestamp": 0.0,
  "image": {"path": "apple/110_13051_23361/images/frame000001.jpg", "size": [900, 600]},
  "depth": {"path": "apple/110_13051_23361/depths/frame000001.jpg.geometric.png", "scale_adjustment": 1.0,
            "mask_path": "apple/110_13051_23361/depth_masks/frame000001.png"},
  "viewpoint": {"R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "T": [0, 0, 5], "focal_length": [3.5, 3.5],
                "principal_point": [0, 0], "intrinsics_format": "ndc_isotropic"}}])";

// Three frames of one OmniWorld-Game split / one WildRGB-D scene, for the fixtures of the other file.
constexpr char kOmniWorldSplitInfo[] = R"({"split": [[0, 1, 2]]})";
constexpr char kOmniWorldCamera[] = R"({"focals": [400.0, 401.0, 402.0], "cx": 320.5, "cy": 180.5,
  "quats": [[1, 0, 0, 0], [0.9998, 0.0175, 0, 0], [0.9992, 0.0349, 0, 0]],
  "trans": [[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0.01]]})";
constexpr char kWildRgbdMetadata[] = R"({"K": [180.0, 0, 0, 0, 180.0, 0, 95.5, 127.5, 1], "w": 192, "h": 256})";
constexpr char kWildRgbdCamPoses[] =
    "0 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
    "1 1 0 0 0.01 0 1 0 0 0 0 1 0 0 0 0 1\n";

// transforms.json: DL3DV-10K reads the scene's first image for its size, so the fixture holds
// images under the names the seeds use.
void TransformsJson(const std::string& bytes) {
  static const std::string root = FixtureRoot("transforms", [](const std::string& r) {
    for (const char* stem : {"frame_00001", "frame_00002", "frame_00003"}) {
      rrr::WriteRgbImage(r + "/0a1b2c3d/images/" + stem + ".png", cv::Mat(9, 16, CV_8UC3, cv::Scalar(90, 160, 30)));
    }
  });
  WriteFile(root + "/0a1b2c3d/transforms.json", bytes);
  OpenAndCheck(Readers(), Options("dl3dv", root, "train"));
  OpenAndCheck(Readers(), Options("dl3dv_benchmark", root, "test"));
}

// frame_annotations.jgz of CO3Dv2 (a category folder) and Dynamic Replica (a split folder): the
// input is the JSON, gzipped here as the release ships it.
void FrameAnnotations(const std::string& bytes) {
  static const std::string root = FixtureRoot("frame_annotations", [](const std::string&) {});
  rrr::WriteGzipFile(root + "/co3d/apple/frame_annotations.jgz", bytes);
  rrr::WriteGzipFile(root + "/dynamic_replica/test/frame_annotations_test.jgz", bytes);
  OpenAndCheck(Readers(), Options("co3dv2", root + "/co3d", "all"));
  OpenAndCheck(Readers(), Options("dynamic_replica", root + "/dynamic_replica", "test"));
}

// A CO3Dv2 set list, read for every split but "all".
void Co3dSetList(const std::string& bytes) {
  static const std::string root = FixtureRoot("co3d_set_list", [](const std::string& r) {
    rrr::WriteGzipFile(r + "/apple/frame_annotations.jgz", kCo3dAnnotation);
  });
  WriteFile(root + "/apple/set_lists/set_lists_fewview_dev.json", bytes);
  for (const char* split : {"train", "val", "test"}) {
    OpenAndCheck(Readers(), Options("co3dv2", root, split, {"set_list=set_lists_fewview_dev.json"}));
  }
}

void MvsSynthPose(const std::string& bytes) {
  static const std::string root = FixtureRoot("mvs_synth", [](const std::string&) {});
  WriteFile(root + "/GTAV_720/0000/poses/0000.json", bytes);
  OpenAndCheck(Readers(), Options("mvs_synth", root, "train"));
}

void OmniWorldSplitInfo(const std::string& bytes) {
  static const std::string root = FixtureRoot("omniworld_split_info", [](const std::string& r) {
    WriteFile(r + "/b04f88d1f85a/camera/split_0.json", kOmniWorldCamera);
    WriteFile(r + "/b04f88d1f85a/camera/split_1.json", kOmniWorldCamera);
  });
  WriteFile(root + "/b04f88d1f85a/split_info.json", bytes);
  OpenAndCheck(Readers(), Options("omniworld_game", root, "train"));
}

void OmniWorldCamera(const std::string& bytes) {
  static const std::string root = FixtureRoot("omniworld_camera", [](const std::string& r) {
    WriteFile(r + "/b04f88d1f85a/split_info.json", kOmniWorldSplitInfo);
  });
  WriteFile(root + "/b04f88d1f85a/camera/split_0.json", bytes);
  OpenAndCheck(Readers(), Options("omniworld_game", root, "train"));
}

// pose_intrinsic_imu.json: entries count only when their rgb and depth files exist, and the first
// one's sizes give the RGB-to-depth scale, so the fixture holds small real images.
void ScanNetPPPoses(const std::string& bytes) {
  static const std::string root = FixtureRoot("scannetpp", [](const std::string& r) {
    for (const char* key : {"frame_000000", "frame_000001", "frame_000002"}) {
      const std::string dir = r + "/data/0a5c013435/iphone/";
      rrr::WriteRgbImage(dir + "rgb/" + key + ".jpg", cv::Mat(12, 16, CV_8UC3, cv::Scalar(90, 160, 30)));
      rrr::WriteSingleChannelImage(dir + "depth/" + key + ".png", cv::Mat(6, 8, CV_16UC1, cv::Scalar(1500)));
    }
  });
  WriteFile(root + "/data/0a5c013435/iphone/pose_intrinsic_imu.json", bytes);
  OpenAndCheck(Readers(), Options("scannetpp", root, "train"));
}

void WildRgbdMetadata(const std::string& bytes) {
  static const std::string root = FixtureRoot("wildrgbd_metadata", [](const std::string& r) {
    WriteFile(r + "/apple/scenes/scene_000/cam_poses.txt", kWildRgbdCamPoses);
  });
  WriteFile(root + "/apple/scenes/scene_000/metadata", bytes);
  OpenAndCheck(Readers(), Options("wildrgbd", root, "all"));
}

// camera_eval_list.json / nvs_list.json (the train split is the scenes in both): the input is
// written as both.
void WildRgbdSceneLists(const std::string& bytes) {
  static const std::string root = FixtureRoot("wildrgbd_lists", [](const std::string& r) {
    for (const char* scene : {"scene_000", "scene_001"}) {
      WriteFile(r + "/apple/scenes/" + scene + "/cam_poses.txt", kWildRgbdCamPoses);
      WriteFile(r + "/apple/scenes/" + scene + "/metadata", kWildRgbdMetadata);
    }
  });
  WriteFile(root + "/apple/camera_eval_list.json", bytes);
  WriteFile(root + "/apple/nvs_list.json", bytes);
  OpenAndCheck(Readers(), Options("wildrgbd", root, "train"));
  OpenAndCheck(Readers(), Options("wildrgbd", root, "test"));
}

// The first byte of an input picks one: 'a' the first (seeds in tests/fuzz/corpus/dataset_json/).
constexpr rrr::fuzz::MetadataParser kParsers[] = {
    {"transforms.json (dl3dv, dl3dv_benchmark)", TransformsJson},            // a
    {"frame_annotations (co3dv2, dynamic_replica)", FrameAnnotations},       // b
    {"co3dv2 set_lists/*.json", Co3dSetList},                                // c
    {"mvs_synth poses/NNNN.json", MvsSynthPose},                             // d
    {"omniworld_game split_info.json", OmniWorldSplitInfo},                  // e
    {"omniworld_game camera/split_<k>.json", OmniWorldCamera},               // f
    {"scannetpp pose_intrinsic_imu.json", ScanNetPPPoses},                   // g
    {"wildrgbd metadata", WildRgbdMetadata},                                 // h
    {"wildrgbd camera_eval_list.json / nvs_list.json", WildRgbdSceneLists},  // i
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  rrr::fuzz::RunSelected(kParsers, data, size);
  return 0;
}
