// tests/fuzz/dataset_text_fuzzer: the dataset readers' text (and CSV) metadata parsers
// (data_loaders/readers, data_loaders/eval_readers), each through its real reader on a scratch
// dataset (tests/fuzz/dataset_fixture.h): ARKitScenes lowres_wide.traj and .pincam, ASE
// trajectory.csv, HyperSim's three metadata CSVs, Map-free poses.txt / intrinsics.txt, the 4x4
// matrix files of ScanNet (pose, intrinsic_depth) and 7-Scenes (pose), Spring intrinsics.txt /
// extrinsics.txt, TartanAir pose_left.txt, Virtual KITTI 2 intrinsic.txt / extrinsic.txt,
// WildRGB-D cam_poses.txt, TUM rgb.txt / depth.txt / groundtruth.txt, 7-Scenes TestSplit.txt,
// NRGBD poses.txt, Sintel's binary .cam (the one camera file that is not text), and ETH3D's COLMAP
// text calibration turned into records (colmap_scene, shared with RobustNeRF; the COLMAP parsers
// themselves are the colmap_text target's). The first byte of the input picks the file (kParsers,
// 'a' first).
#include <vector>

#include "data_loaders/conversions.h"
#include "data_loaders/eval_readers/eth3d.h"
#include "data_loaders/eval_readers/nrgbd.h"
#include "data_loaders/eval_readers/seven_scenes.h"
#include "data_loaders/eval_readers/sintel.h"
#include "data_loaders/eval_readers/tum_rgbd.h"
#include "data_loaders/readers/arkitscenes.h"
#include "data_loaders/readers/ase.h"
#include "data_loaders/readers/hypersim.h"
#include "data_loaders/readers/mapfree.h"
#include "data_loaders/readers/scannet.h"
#include "data_loaders/readers/spring.h"
#include "data_loaders/readers/tartanair.h"
#include "data_loaders/readers/vkitti2.h"
#include "data_loaders/readers/wildrgbd.h"
#include "tests/fuzz/dataset_fixture.h"

namespace {

using rrr::fuzz::CheckSequences;
using rrr::fuzz::FixtureRoot;
using rrr::fuzz::OpenAndCheck;
using rrr::fuzz::Options;
using rrr::fuzz::WriteFile;

const rrr::DatasetRegistry& Readers() {
  static const rrr::DatasetRegistry registry = rrr::fuzz::RegistryOf(
      {rrr::RegisterArkitScenes, rrr::RegisterAse, rrr::RegisterHyperSim, rrr::RegisterMapFree, rrr::RegisterScanNet,
       rrr::RegisterSpring, rrr::RegisterTartanAir, rrr::RegisterVirtualKitti2, rrr::RegisterWildRgbd,
       rrr::RegisterTumRgbd, rrr::RegisterSevenScenes, rrr::RegisterNrgbd, rrr::RegisterSintel, rrr::RegisterEth3d});
  return registry;
}

// Most of these files are read when a sequence is opened, not when the dataset is: such a dataset
// is opened once on its valid fixture, and each input only reopens the sequences.
rrr::DatasetPtr OpenFixture(const rrr::DatasetOptions& options) { return Readers().Open(options); }

// Valid versions of the files a parser's fixture needs besides the one under test.
constexpr char kArkitVideo[] = "41069025";
constexpr char kArkitTraj[] =
    "6845.70000000 0.0 0.0 0.0 0.0 0.0 0.0\n"
    "6846.10000000 0.01 0.02 0.0 0.1 0.0 0.0\n";
constexpr char kArkitPincam[] = "256 192 211.949 211.949 127.933 95.9333\n";
constexpr char kAseTrajectory[] =
    "graph_uid,tracking_timestamp_us,utc_timestamp_ns,tx_world_device,ty_world_device,tz_world_device,"
    "qx_world_device,qy_world_device,qz_world_device,qw_world_device\n"
    "g,0,0,0.0,0.0,1.5,0.0,0.0,0.0,1.0\n";
// The columns of metadata_camera_parameters.csv the reader uses, values of scene ai_037_002.
constexpr char kHyperSimCameraCsv[] =
    "scene_name,settings_output_img_height,settings_output_img_width,settings_units_info_meters_scale,"
    "M_proj_00,M_proj_01,M_proj_02,M_proj_03,M_proj_10,M_proj_11,M_proj_12,M_proj_13,M_proj_20,M_proj_21,"
    "M_proj_22,M_proj_23,M_proj_30,M_proj_31,M_proj_32,M_proj_33\n"
    "ai_037_002,768.0,1024.0,0.009999999776482582,1.7253062268275619,0.001113868662274642,"
    "-0.11942983282195321,0.0,0.0,2.2985281393428907,0.21231970279458348,0.0,0.0,0.009300822120943601,"
    "-0.9972411188430887,-2.002002002002002,0.0,0.009282239059762895,-0.9952486290951505,0.0\n";
constexpr char kMapFreePoses[] =
    "# format: image_path qw qx qy qz tx ty tz\n"
    "seq0/frame_00000.jpg 1 0 0 0 0 0 0\n"
    "seq0/frame_00001.jpg 0.9998 0.0175 0 0 0.05 0 0\n"
    "seq1/frame_00000.jpg 0.9962 0 0.0872 0 0.5 0 0.1\n";
constexpr char kMapFreeIntrinsics[] =
    "# format: image_path fx fy cx cy width height\n"
    "seq0/frame_00000.jpg 590.8 590.8 269.3 356.4 540 720\n"
    "seq0/frame_00001.jpg 590.8 590.8 269.3 356.4 540 720\n"
    "seq1/frame_00000.jpg 591.2 591.2 269.5 356.0 540 720\n";
constexpr char kIdentity4[] = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
constexpr char kScanNetIntrinsicDepth[] =
    "577.590698 0.000000 318.905426 0.000000\n0.000000 578.729797 242.683609 0.000000\n"
    "0.000000 0.000000 1.000000 0.000000\n0.000000 0.000000 0.000000 1.000000\n";
constexpr int kSpringFrames = 3;
constexpr char kSpringIntrinsics[] =
    "1120.0 1120.0 959.5 539.5\n1120.0 1120.0 959.5 539.5\n1120.0 1120.0 959.5 539.5\n";
constexpr char kSpringExtrinsics[] =
    "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n1 0 0 -0.01 0 1 0 0 0 0 1 0 0 0 0 1\n1 0 0 -0.02 0 1 0 0 0 0 1 0 0 0 0 1\n";
constexpr int kTartanAirFrames = 4;
constexpr char kTartanAirPoses[] =  // the first 4 lines of tests/data/samples/tartanair/pose_gt.txt
    "8.257375717163085938e+00 -2.730143547058105469e+01 -3.229445695877075195e+00 -0.000000000000000000e+00 "
    "-0.000000000000000000e+00 1.324519515037536621e-01 9.911894202232360840e-01\n"
    "8.150029182434082031e+00 -2.726499938964843750e+01 -3.124113798141479492e+00 1.005725376307964325e-02 "
    "1.408183714374899864e-03 1.519933491945266724e-01 9.883292913436889648e-01\n"
    "8.035955429077148438e+00 -2.722590827941894531e+01 -3.013025999069213867e+00 2.116696164011955261e-02 "
    "2.910247072577476501e-03 1.725988239049911499e-01 9.847604036331176758e-01\n"
    "7.914939880371093750e+00 -2.718400382995605469e+01 -2.896314620971679688e+00 3.313439339399337769e-02 "
    "4.488728940486907959e-03 1.940394788980484009e-01 9.804237484931945801e-01\n";
constexpr char kVkittiIntrinsic[] =
    "frame cameraID K[0,0] K[1,1] K[0,2] K[1,2]\n"
    "0 0 725.0087 725.0087 620.5 187\n0 1 725.0087 725.0087 620.5 187\n"
    "1 0 725.0087 725.0087 620.5 187\n1 1 725.0087 725.0087 620.5 187\n";
constexpr char kVkittiExtrinsic[] =
    "frame cameraID r1,1 r1,2 r1,3 t1 r2,1 r2,2 r2,3 t2 r3,1 r3,2 r3,3 t3 0 0 0 1\n"
    "0 0 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n0 1 1 0 0 -0.532725 0 1 0 0 0 0 1 0 0 0 0 1\n"
    "1 0 1 0 0 0 0 1 0 0 0 0 1 -0.8 0 0 0 1\n1 1 1 0 0 -0.532725 0 1 0 0 0 0 1 -0.8 0 0 0 1\n";
constexpr char kWildRgbdMetadata[] = R"({"K": [180.0, 0, 0, 0, 180.0, 0, 95.5, 127.5, 1], "w": 192, "h": 256})";
constexpr char kWildRgbdCamPoses[] = "0 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n1 1 0 0 0.01 0 1 0 0 0 0 1 0 0 0 0 1\n";
constexpr char kTumSequence[] = "rgbd_dataset_freiburg1_xyz";
constexpr char kTumRgb[] =
    "# color images\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n"
    "1305031102.175304 rgb/1305031102.175304.png\n1305031102.211214 rgb/1305031102.211214.png\n"
    "1305031102.243211 rgb/1305031102.243211.png\n1305031102.275326 rgb/1305031102.275326.png\n";
constexpr char kTumDepth[] =
    "# depth maps\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n"
    "1305031102.160407 depth/1305031102.160407.png\n1305031102.226738 depth/1305031102.226738.png\n"
    "1305031102.262886 depth/1305031102.262886.png\n";
constexpr char kTumGroundTruth[] =  // lines 353..366 of tests/data/trajectories/freiburg1_xyz-groundtruth.txt
    "# ground truth trajectory\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp tx ty tz qx qy qz qw\n"
    "1305031102.1558 1.3452 0.6273 1.6627 0.6582 0.6109 -0.2950 -0.3265\n"
    "1305031102.1658 1.3434 0.6271 1.6606 0.6583 0.6112 -0.2938 -0.3266\n"
    "1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
    "1305031102.2058 1.3329 0.6258 1.6493 0.6576 0.6151 -0.2940 -0.3207\n"
    "1305031102.2159 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n"
    "1305031102.2458 1.3230 0.6252 1.6384 0.6590 0.6186 -0.2912 -0.3135\n"
    "1305031102.2758 1.3160 0.6254 1.6302 0.6609 0.6199 -0.2893 -0.3086\n"
    "1305031102.2859 1.3131 0.6254 1.6274 0.6602 0.6206 -0.2903 -0.3078\n";
constexpr int kNrgbdFrames = 3;
// An ETH3D DSLR calibration (COLMAP text): one THIN_PRISM_FISHEYE camera, two images, no points.
constexpr char kEth3dCameras[] =
    "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
    "0 THIN_PRISM_FISHEYE 6048 4032 3411.42 3410.02 3041.29 2014.07 0.21047 0.21102 -5.36231e-06 0.00051541 "
    "-0.00109143 -0.000124436 0.000101113 0.000109581\n";
constexpr char kEth3dImages[] =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
    "1 0.996 0.0312 -0.0814 0.0105 -0.871 0.164 1.243 0 dslr_images/DSC_0286.JPG\n\n"
    "2 0.991 0.0402 -0.1264 0.0121 -0.653 0.171 1.198 0 dslr_images/DSC_0287.JPG\n\n";
constexpr char kEth3dPoints[] =
    "# 3D point list with one line of data per point:\n"
    "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";

// lowres_wide.traj: images of the fixture lie inside the seeds' time span, each with its .pincam.
void ArkitTraj(const std::string& bytes) {
  static const std::string root = FixtureRoot("arkit_traj", [](const std::string& r) {
    const std::string dir = r + "/raw/Training/" + kArkitVideo;
    for (const char* ts : {"6845.806", "6845.906", "6846.006"}) {
      WriteFile(dir + "/lowres_wide/" + kArkitVideo + "_" + ts + ".png", "");  // listed, not read
      WriteFile(dir + "/lowres_wide_intrinsics/" + kArkitVideo + "_" + ts + ".pincam", kArkitPincam);
    }
    WriteFile(dir + "/lowres_wide.traj", kArkitTraj);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("arkitscenes", root, "train"));
  WriteFile(root + "/raw/Training/" + std::string(kArkitVideo) + "/lowres_wide.traj", bytes);
  CheckSequences(*dataset, root);
}

// .pincam: the input is the intrinsics of two images, one found at its own timestamp and one a
// millisecond off (the reader's search).
void ArkitPincam(const std::string& bytes) {
  static const std::string root = FixtureRoot("arkit_pincam", [](const std::string& r) {
    const std::string dir = r + "/raw/Training/" + kArkitVideo;
    WriteFile(dir + "/lowres_wide.traj", kArkitTraj);
    WriteFile(dir + "/lowres_wide/" + kArkitVideo + "_6845.806.png", "");
    WriteFile(dir + "/lowres_wide/" + kArkitVideo + "_6845.906.png", "");
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("arkitscenes", root, "train"));
  const std::string dir = root + "/raw/Training/" + kArkitVideo + "/lowres_wide_intrinsics/" + kArkitVideo;
  WriteFile(dir + "_6845.806.pincam", bytes);
  WriteFile(dir + "_6845.907.pincam", bytes);
  CheckSequences(*dataset, root);
}

void AseTrajectory(const std::string& bytes) {
  static const std::string root =
      FixtureRoot("ase", [](const std::string& r) { WriteFile(r + "/0/trajectory.csv", kAseTrajectory); });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("ase", root, "train"));  // builds the fisheye maps once
  WriteFile(root + "/0/trajectory.csv", bytes);
  CheckSequences(*dataset, root);
}

// HyperSim scene ai_037_002 with one keyframe and one depth file (listed, not read).
void MakeHyperSimScene(const std::string& r) {
  const std::string cam = r + "/ai_037_002/_detail/cam_00";
  std::filesystem::create_directories(cam);
  rrr::WriteHdf5Dataset(cam + "/camera_keyframe_orientations.hdf5", "dataset", {1, 3, 3}, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  rrr::WriteHdf5Dataset(cam + "/camera_keyframe_positions.hdf5", "dataset", {1, 3}, {10.0, -20.0, 150.0});
  WriteFile(r + "/ai_037_002/images/scene_cam_00_geometry_hdf5/frame.0000.depth_meters.hdf5", "");
}

void HyperSimCameraCsv(const std::string& bytes) {
  static const std::string root = FixtureRoot("hypersim_camera", [](const std::string& r) {
    MakeHyperSimScene(r);
    WriteFile(r + "/metadata_camera_parameters.csv", kHyperSimCameraCsv);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("hypersim", root, "all"));
  WriteFile(root + "/metadata_camera_parameters.csv", bytes);
  CheckSequences(*dataset, root);
}

void HyperSimSceneCsv(const std::string& bytes) {
  static const std::string root = FixtureRoot("hypersim_scene", [](const std::string& r) {
    MakeHyperSimScene(r);
    WriteFile(r + "/metadata_camera_parameters.csv", kHyperSimCameraCsv);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("hypersim", root, "all"));
  WriteFile(root + "/ai_037_002/_detail/metadata_scene.csv", bytes);
  CheckSequences(*dataset, root);
}

// metadata_images_split_scene_v1.csv is read when the dataset is opened with a split.
void HyperSimSplitCsv(const std::string& bytes) {
  static const std::string root = FixtureRoot("hypersim_split", [](const std::string& r) {
    MakeHyperSimScene(r);
    WriteFile(r + "/metadata_camera_parameters.csv", kHyperSimCameraCsv);
  });
  WriteFile(root + "/metadata_images_split_scene_v1.csv", bytes);
  for (const char* split : {"train", "val", "test"}) OpenAndCheck(Readers(), Options("hypersim", root, split));
}

void MakeMapFreeImages(const std::string& scene) {
  for (const char* image : {"seq0/frame_00000.jpg", "seq0/frame_00001.jpg", "seq1/frame_00000.jpg"}) {
    WriteFile(scene + "/" + image, "");  // listed, not read
  }
}

void MapFreePoses(const std::string& bytes) {
  static const std::string root = FixtureRoot("mapfree_poses", [](const std::string& r) {
    MakeMapFreeImages(r + "/train/s00000");
    WriteFile(r + "/train/s00000/poses.txt", kMapFreePoses);
    WriteFile(r + "/train/s00000/intrinsics.txt", kMapFreeIntrinsics);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("mapfree", root, "train"));
  WriteFile(root + "/train/s00000/poses.txt", bytes);
  CheckSequences(*dataset, root);
}

void MapFreeIntrinsics(const std::string& bytes) {
  static const std::string root = FixtureRoot("mapfree_intrinsics", [](const std::string& r) {
    MakeMapFreeImages(r + "/train/s00000");
    WriteFile(r + "/train/s00000/poses.txt", kMapFreePoses);
    WriteFile(r + "/train/s00000/intrinsics.txt", kMapFreeIntrinsics);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("mapfree", root, "train"));
  WriteFile(root + "/train/s00000/intrinsics.txt", bytes);
  CheckSequences(*dataset, root);
}

// A 4x4 matrix as text (ReadMatrix4Text): a ScanNet pose/<i>.txt (where -inf / nan marks a frame
// to skip), ScanNet's intrinsic_depth.txt, and a 7-Scenes frame-NNNNNN.pose.txt.
void Matrix4Text(const std::string& bytes) {
  static const std::string root = FixtureRoot("matrix4", [](const std::string& r) {
    WriteFile(r + "/scannet_pose/scans/scene0000_00/intrinsic/intrinsic_depth.txt", kScanNetIntrinsicDepth);
    WriteFile(r + "/scannet_pose/scans/scene0000_00/pose/0.txt", kIdentity4);
    WriteFile(r + "/scannet_intrinsic/scans/scene0000_00/intrinsic/intrinsic_depth.txt", kScanNetIntrinsicDepth);
    WriteFile(r + "/scannet_intrinsic/scans/scene0000_00/pose/0.txt", kIdentity4);
    WriteFile(r + "/7scenes/chess/seq-01/frame-000000.color.png", "");  // listed, not read
    WriteFile(r + "/7scenes/chess/seq-01/frame-000000.pose.txt", kIdentity4);
  });
  static const rrr::DatasetPtr scannet_pose = OpenFixture(Options("scannet", root + "/scannet_pose", "train"));
  static const rrr::DatasetPtr scannet_intrinsic =
      OpenFixture(Options("scannet", root + "/scannet_intrinsic", "train"));
  static const rrr::DatasetPtr seven_scenes = OpenFixture(Options("7scenes", root + "/7scenes", "all"));
  WriteFile(root + "/scannet_pose/scans/scene0000_00/pose/0.txt", bytes);
  CheckSequences(*scannet_pose, root);
  WriteFile(root + "/scannet_intrinsic/scans/scene0000_00/intrinsic/intrinsic_depth.txt", bytes);
  CheckSequences(*scannet_intrinsic, root);
  WriteFile(root + "/7scenes/chess/seq-01/frame-000000.pose.txt", bytes);
  CheckSequences(*seven_scenes, root);
}

// Spring wants one intrinsics and one extrinsics line per image: the fixture has kSpringFrames.
void MakeSpringSequence(const std::string& r) {
  for (int i = 1; i <= kSpringFrames; ++i) {
    WriteFile(r + "/train/0001/frame_left/frame_left_000" + std::to_string(i) + ".png", "");  // listed, not read
  }
  WriteFile(r + "/train/0001/cam_data/intrinsics.txt", kSpringIntrinsics);
  WriteFile(r + "/train/0001/cam_data/extrinsics.txt", kSpringExtrinsics);
}

void SpringIntrinsics(const std::string& bytes) {
  static const std::string root = FixtureRoot("spring_intrinsics", MakeSpringSequence);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("spring", root, "train"));
  WriteFile(root + "/train/0001/cam_data/intrinsics.txt", bytes);
  CheckSequences(*dataset, root);
}

void SpringExtrinsics(const std::string& bytes) {
  static const std::string root = FixtureRoot("spring_extrinsics", MakeSpringSequence);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("spring", root, "train"));
  WriteFile(root + "/train/0001/cam_data/extrinsics.txt", bytes);
  CheckSequences(*dataset, root);
}

// pose_left.txt: one line per image, and the fixture has kTartanAirFrames images.
void TartanAirPoses(const std::string& bytes) {
  static const std::string root = FixtureRoot("tartanair", [](const std::string& r) {
    const std::string dir = r + "/abandonedfactory/Easy/P000";
    for (int i = 0; i < kTartanAirFrames; ++i) {
      WriteFile(dir + "/image_left/00000" + std::to_string(i) + "_left.png", "");  // listed, not read
    }
    WriteFile(dir + "/pose_left.txt", kTartanAirPoses);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("tartanair", root, "train"));
  WriteFile(root + "/abandonedfactory/Easy/P000/pose_left.txt", bytes);
  CheckSequences(*dataset, root);
}

void MakeVkittiScene(const std::string& r) {
  WriteFile(r + "/Scene01/clone/intrinsic.txt", kVkittiIntrinsic);
  WriteFile(r + "/Scene01/clone/extrinsic.txt", kVkittiExtrinsic);
}

void VkittiIntrinsic(const std::string& bytes) {
  static const std::string root = FixtureRoot("vkitti2_intrinsic", MakeVkittiScene);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("vkitti2", root, "all"));
  WriteFile(root + "/Scene01/clone/intrinsic.txt", bytes);
  CheckSequences(*dataset, root);
}

void VkittiExtrinsic(const std::string& bytes) {
  static const std::string root = FixtureRoot("vkitti2_extrinsic", MakeVkittiScene);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("vkitti2", root, "all"));
  WriteFile(root + "/Scene01/clone/extrinsic.txt", bytes);
  CheckSequences(*dataset, root);
}

void WildRgbdCamPoses(const std::string& bytes) {
  static const std::string root = FixtureRoot("wildrgbd_cam_poses", [](const std::string& r) {
    WriteFile(r + "/apple/scenes/scene_000/metadata", kWildRgbdMetadata);
    WriteFile(r + "/apple/scenes/scene_000/cam_poses.txt", kWildRgbdCamPoses);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("wildrgbd", root, "all"));
  WriteFile(root + "/apple/scenes/scene_000/cam_poses.txt", bytes);
  CheckSequences(*dataset, root);
}

void MakeTumSequence(const std::string& r) {
  const std::string dir = r + "/" + kTumSequence;
  WriteFile(dir + "/rgb.txt", kTumRgb);
  WriteFile(dir + "/depth.txt", kTumDepth);
  WriteFile(dir + "/groundtruth.txt", kTumGroundTruth);
}

// rgb.txt and depth.txt share their format ("timestamp path"): the input is read as each.
void TumFileList(const std::string& bytes) {
  static const std::string root = FixtureRoot("tum_lists", [](const std::string& r) {
    MakeTumSequence(r + "/rgb");
    MakeTumSequence(r + "/depth");
  });
  static const rrr::DatasetPtr rgb = OpenFixture(Options("tum_rgbd", root + "/rgb", "test"));
  static const rrr::DatasetPtr depth = OpenFixture(Options("tum_rgbd", root + "/depth", "test"));
  WriteFile(root + "/rgb/" + kTumSequence + "/rgb.txt", bytes);
  CheckSequences(*rgb, root);
  WriteFile(root + "/depth/" + kTumSequence + "/depth.txt", bytes);
  CheckSequences(*depth, root);
}

// groundtruth.txt through the TUM reader: parsed by ReadTumTrajectory (also the trajectory
// target's), then associated with the rgb and depth timestamps.
void TumGroundTruth(const std::string& bytes) {
  static const std::string root = FixtureRoot("tum_groundtruth", MakeTumSequence);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("tum_rgbd", root, "test"));
  WriteFile(root + "/" + kTumSequence + "/groundtruth.txt", bytes);
  CheckSequences(*dataset, root);
}

// TestSplit.txt ("sequenceN" lines) is read when the dataset is opened.
void SevenScenesSplit(const std::string& bytes) {
  static const std::string root = FixtureRoot("7scenes_split", [](const std::string& r) {
    for (const char* seq : {"seq-01", "seq-03"}) {
      WriteFile(r + "/chess/" + seq + "/frame-000000.color.png", "");  // listed, not read
      WriteFile(r + "/chess/" + seq + "/frame-000000.pose.txt", kIdentity4);
    }
  });
  WriteFile(root + "/chess/TestSplit.txt", bytes);
  OpenAndCheck(Readers(), Options("7scenes", root, "test"));
}

// poses.txt: one 4x4 block per image, and the fixture has kNrgbdFrames images.
void NrgbdPoses(const std::string& bytes) {
  static const std::string root = FixtureRoot("nrgbd", [](const std::string& r) {
    std::string poses;
    for (int i = 0; i < kNrgbdFrames; ++i) {
      WriteFile(r + "/breakfast_room/images/img" + std::to_string(i) + ".png", "");  // listed, not read
      poses += kIdentity4;
    }
    WriteFile(r + "/breakfast_room/poses.txt", poses);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("nrgbd", root, "test"));
  WriteFile(root + "/breakfast_room/poses.txt", bytes);
  CheckSequences(*dataset, root);
}

// Sintel .cam (ReadSintelCamera): float32 tag, 9 + 12 float64.
void SintelCam(const std::string& bytes) {
  static const std::string root = FixtureRoot("sintel", [](const std::string& r) {
    WriteFile(r + "/depth/alley_2/frame_0001.dpt", "");  // listed, not read
    rrr::SintelCamera camera;
    camera.K << 1120.0, 0.0, 511.5, 0.0, 1120.0, 217.5, 0.0, 0.0, 1.0;
    std::filesystem::create_directories(r + "/camdata_left/alley_2");
    rrr::WriteSintelCamera(r + "/camdata_left/alley_2/frame_0001.cam", camera);
  });
  static const rrr::DatasetPtr dataset = OpenFixture(Options("sintel", root, "test"));
  WriteFile(root + "/camdata_left/alley_2/frame_0001.cam", bytes);
  CheckSequences(*dataset, root);
}

// ETH3D's calibration is read when a scene is opened; its records are built by colmap_scene.
void MakeEth3dScene(const std::string& r) {
  const std::string dir = r + "/courtyard/dslr_calibration_jpg";
  WriteFile(dir + "/cameras.txt", kEth3dCameras);
  WriteFile(dir + "/images.txt", kEth3dImages);
  WriteFile(dir + "/points3D.txt", kEth3dPoints);
}

void Eth3dImages(const std::string& bytes) {
  static const std::string root = FixtureRoot("eth3d_images", MakeEth3dScene);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("eth3d", root, "test"));
  WriteFile(root + "/courtyard/dslr_calibration_jpg/images.txt", bytes);
  CheckSequences(*dataset, root);
}

void Eth3dCameras(const std::string& bytes) {
  static const std::string root = FixtureRoot("eth3d_cameras", MakeEth3dScene);
  static const rrr::DatasetPtr dataset = OpenFixture(Options("eth3d", root, "test"));
  WriteFile(root + "/courtyard/dslr_calibration_jpg/cameras.txt", bytes);
  CheckSequences(*dataset, root);
}

// The first byte of an input picks one: 'a' the first (seeds in tests/fuzz/corpus/dataset_text/).
constexpr rrr::fuzz::MetadataParser kParsers[] = {
    {"arkitscenes lowres_wide.traj", ArkitTraj},                                     // a
    {"arkitscenes .pincam", ArkitPincam},                                            // b
    {"ase trajectory.csv", AseTrajectory},                                           // c
    {"hypersim metadata_camera_parameters.csv", HyperSimCameraCsv},                  // d
    {"hypersim _detail/metadata_scene.csv", HyperSimSceneCsv},                       // e
    {"hypersim metadata_images_split_scene_v1.csv", HyperSimSplitCsv},               // f
    {"mapfree poses.txt", MapFreePoses},                                             // g
    {"mapfree intrinsics.txt", MapFreeIntrinsics},                                   // h
    {"4x4 matrix text (scannet pose, intrinsic_depth; 7scenes pose)", Matrix4Text},  // i
    {"spring intrinsics.txt", SpringIntrinsics},                                     // j
    {"spring extrinsics.txt", SpringExtrinsics},                                     // k
    {"tartanair pose_left.txt", TartanAirPoses},                                     // l
    {"vkitti2 intrinsic.txt", VkittiIntrinsic},                                      // m
    {"vkitti2 extrinsic.txt", VkittiExtrinsic},                                      // n
    {"wildrgbd cam_poses.txt", WildRgbdCamPoses},                                    // o
    {"tum_rgbd rgb.txt / depth.txt", TumFileList},                                   // p
    {"tum_rgbd groundtruth.txt", TumGroundTruth},                                    // q
    {"7scenes TestSplit.txt", SevenScenesSplit},                                     // r
    {"nrgbd poses.txt", NrgbdPoses},                                                 // s
    {"sintel .cam", SintelCam},                                                      // t
    {"eth3d dslr_calibration_jpg/images.txt", Eth3dImages},                          // u
    {"eth3d dslr_calibration_jpg/cameras.txt", Eth3dCameras},                        // v
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  rrr::fuzz::RunSelected(kParsers, data, size);
  return 0;
}
