// tests/model/heads_test: DualDPT, the absolute and relative camera decoders and the pose
// encodings against the official code's outputs on the parity fixtures (tests/data/parity,
// copied from data/parity), at the strict tolerance |ours - ref| <= 2e-5 + 2e-5 |ref|, plus
// analytic checks of the pose-encoding algebra.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/camera_decoder.h"
#include "rrr/model/camera_decoder_relative.h"
#include "rrr/model/dual_dpt_head.h"
#include "rrr/model/pose_encoding.h"
#include "rrr/model/tensor_io.h"
#include "rrr/model/uv_position_embedding.h"

namespace rrr {
namespace {

std::string ParityPath(const std::string& rel) { return std::string(RRR_TEST_DATA_DIR) + "/parity/" + rel; }

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in);
}

// Copies every parameter of `module` from `reader` under `prefix`; the tied aux LayerNorm
// copies .1.2. / .2.2. / .3.2. fall back to the stored .0.2. tensor, as in the DA3 files.
void LoadParameters(torch::nn::Module& module, const SafetensorsReader& reader, const std::string& prefix) {
  torch::NoGradGuard no_grad;
  for (auto& item : module.named_parameters(/*recurse=*/true)) {
    std::string key = prefix + item.key();
    if (reader.Find(key) == nullptr) {
      for (const char* level : {".1.2.", ".2.2.", ".3.2."}) {
        const size_t pos = key.find(std::string("output_conv2_aux") + level);
        if (pos != std::string::npos) key.replace(pos + std::string("output_conv2_aux").size(), 5, ".0.2.");
      }
    }
    const torch::Tensor value = LoadTensorF32(reader, key);
    ASSERT_EQ(value.sizes(), item.value().sizes()) << key;
    item.value().copy_(value);
  }
}

// The strict parity criterion of data/parity/README.md, for every element.
void ExpectClose(const torch::Tensor& ours_in, const torch::Tensor& ref, const std::string& what) {
  ASSERT_TRUE(ours_in.defined()) << what;
  const torch::Tensor ours = ours_in.to(torch::kFloat32);
  ASSERT_EQ(ours.sizes(), ref.sizes()) << what;
  ASSERT_TRUE(torch::isfinite(ours).all().item<bool>()) << what << " has non-finite values";
  const torch::Tensor diff = (ours - ref).abs();
  const torch::Tensor bad = diff > (2e-5 + 2e-5 * ref.abs());
  EXPECT_EQ(bad.sum().item<int64_t>(), 0) << what << ": max |ours - ref| = " << diff.max().item<double>()
                                          << ", |ref| up to " << ref.abs().max().item<double>();
}

DualDptOptions HeadOptionsFromModelJson(const nlohmann::json& model) {
  DualDptOptions o;
  o.features = model["head"]["features"];
  o.out_channels = model["head"]["out_channels"].get<std::vector<int>>();
  o.last_features = model["head"]["last_features"];
  o.ray_branch = model["head"]["ray_branch"];
  o.dim_in = 2 * model["backbone"]["embed_dim"].get<int>();
  o.patch_size = model["backbone"]["patch_size"];
  return o;
}

class Da3TinyHeads : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = ReadJson(ParityPath("da3_tiny_a/model.json"));
    weights_ = std::make_unique<SafetensorsReader>(ParityPath("da3_tiny_a/weights.safetensors"));
    head_ = DualDptHead(HeadOptionsFromModelJson(model_));
    LoadParameters(*head_, *weights_, "model.head.");
    CameraDecoderOptions cam;
    cam.dim_in = 2 * model_["backbone"]["embed_dim"].get<int>();
    cam_dec_ = CameraDecoder(cam);
    LoadParameters(*cam_dec_, *weights_, "model.cam_dec.");
  }

  // Runs the head on one reference file's `<prefix>feat_*` and compares its four outputs.
  void CheckHead(const std::string& file, const std::string& prefix) {
    torch::NoGradGuard no_grad;
    SafetensorsReader ref(ParityPath("da3_tiny_a/" + file));
    std::vector<torch::Tensor> feats;
    for (int layer : model_["backbone"]["out_layers"].get<std::vector<int>>()) {
      feats.push_back(LoadTensorF32(ref, prefix + "feat_" + std::to_string(layer)));
    }
    const torch::Tensor depth_ref = LoadTensorF32(ref, prefix + "depth");
    const int64_t H = depth_ref.size(2), W = depth_ref.size(3);
    const DualDptOutput out = head_->forward(feats, H, W, /*compute_ray=*/true);
    ExpectClose(out.depth, depth_ref, file + " " + prefix + "depth");
    ExpectClose(out.depth_conf, LoadTensorF32(ref, prefix + "depth_conf"), file + " " + prefix + "depth_conf");
    ExpectClose(out.ray, LoadTensorF32(ref, prefix + "ray"), file + " " + prefix + "ray");
    ExpectClose(out.ray_conf, LoadTensorF32(ref, prefix + "ray_conf"), file + " " + prefix + "ray_conf");
  }

  void CheckCameraDecoder(const std::string& file, const std::string& prefix) {
    torch::NoGradGuard no_grad;
    SafetensorsReader ref(ParityPath("da3_tiny_a/" + file));
    const torch::Tensor depth_ref = LoadTensorF32(ref, prefix + "depth");
    const int64_t H = depth_ref.size(2), W = depth_ref.size(3);
    const CameraDecoderOutput out = cam_dec_->forward(LoadTensorF32(ref, prefix + "camera_token"));
    ExpectClose(out.pose_enc, LoadTensorF32(ref, prefix + "pose_enc"), file + " " + prefix + "pose_enc");
    const DecodedCameras cams = DecodeCameraPoseEncoding(out.pose_enc, H, W);
    ExpectClose(cams.cam_from_world, LoadTensorF32(ref, prefix + "extrinsics"), file + " " + prefix + "extrinsics");
    ExpectClose(cams.intrinsics, LoadTensorF32(ref, prefix + "intrinsics"), file + " " + prefix + "intrinsics");
  }

  nlohmann::json model_;
  std::unique_ptr<SafetensorsReader> weights_;
  DualDptHead head_{nullptr};
  CameraDecoder cam_dec_{nullptr};
};

TEST_F(Da3TinyHeads, DualDptMatchesBidirectionalRun) { CheckHead("outputs.safetensors", ""); }
TEST_F(Da3TinyHeads, DualDptMatchesCausalRun) { CheckHead("outputs_causal.safetensors", ""); }
TEST_F(Da3TinyHeads, DualDptMatchesCausalPrefixRuns) {
  CheckHead("outputs_causal.safetensors", "prefix1/");
  CheckHead("outputs_causal.safetensors", "prefix2/");
}

TEST_F(Da3TinyHeads, DualDptWithoutRayBranchGivesTheSameDepth) {
  torch::NoGradGuard no_grad;
  SafetensorsReader ref(ParityPath("da3_tiny_a/outputs.safetensors"));
  std::vector<torch::Tensor> feats;
  for (int layer : model_["backbone"]["out_layers"].get<std::vector<int>>()) {
    feats.push_back(LoadTensorF32(ref, "feat_" + std::to_string(layer)));
  }
  const DualDptOutput with_ray = head_->forward(feats, 56, 70, true);
  const DualDptOutput depth_only = head_->forward(feats, 56, 70, false);
  EXPECT_FALSE(depth_only.ray.defined());
  EXPECT_FALSE(depth_only.ray_conf.defined());
  EXPECT_TRUE(torch::equal(with_ray.depth, depth_only.depth));
  EXPECT_TRUE(torch::equal(with_ray.depth_conf, depth_only.depth_conf));
  // Frame chunking has no numeric effect: one frame per chunk gives the same values.
  DualDptOptions one = head_->options();
  one.frame_chunk = 1;
  DualDptHead chunked(one);
  LoadParameters(*chunked, *weights_, "model.head.");
  const DualDptOutput c = chunked->forward(feats, 56, 70, true);
  ExpectClose(c.depth, with_ray.depth, "frame_chunk 1 depth");
  ExpectClose(c.ray, with_ray.ray, "frame_chunk 1 ray");
}

TEST_F(Da3TinyHeads, StateDictNamesAreTheCheckpointNames) {
  std::set<std::string> ours, theirs;
  for (const auto& item : head_->named_parameters(true)) ours.insert("model.head." + item.key());
  for (const auto& item : cam_dec_->named_parameters(true)) ours.insert("model.cam_dec." + item.key());
  for (const SafetensorsTensorInfo& t : weights_->tensors()) {
    if (t.name.rfind("model.head.", 0) == 0 || t.name.rfind("model.cam_dec.", 0) == 0) theirs.insert(t.name);
  }
  // The weight file stores the tied aux LayerNorm once (.0.2.); the module exposes all four names.
  const nlohmann::json tied = nlohmann::json::parse(weights_->metadata().at("tied"));
  for (auto it = tied.begin(); it != tied.end(); ++it) theirs.insert(it.key());
  EXPECT_EQ(ours, theirs);
  // The four names share one tensor.
  const auto params = head_->named_parameters(true);
  EXPECT_EQ(params["scratch.output_conv2_aux.0.2.weight"].data_ptr(),
            params["scratch.output_conv2_aux.3.2.weight"].data_ptr());
}

TEST_F(Da3TinyHeads, CameraDecoderMatchesAllRuns) {
  CheckCameraDecoder("outputs.safetensors", "");
  CheckCameraDecoder("outputs.safetensors", "posecond/");
  CheckCameraDecoder("outputs_causal.safetensors", "");
  CheckCameraDecoder("outputs_causal.safetensors", "prefix1/");
  CheckCameraDecoder("outputs_causal.safetensors", "prefix2/");
}

// The official embedding, element by element over the (ph, pw) meshgrid (DA3 head_utils), as the
// reference for the separable form the head uses.
torch::Tensor OfficialUvEmbedding(int64_t c, int64_t ph, int64_t pw, int64_t image_w, int64_t image_h) {
  const double aspect = double(image_w) / double(image_h), diag = std::pow(aspect * aspect + 1.0, 0.5);
  const double rx = aspect / diag * double(pw - 1) / double(pw), by = 1.0 / diag * double(ph - 1) / double(ph);
  const torch::Tensor xs = torch::linspace(-rx, rx, pw), ys = torch::linspace(-by, by, ph);
  const std::vector<torch::Tensor> grid = torch::meshgrid({xs, ys}, "xy");  // (ph, pw) each
  auto sincos = [](int64_t d, const torch::Tensor& pos) {
    torch::Tensor omega = torch::arange(d / 2, torch::kFloat32) / (double(d) / 2.0);
    omega = torch::reciprocal(torch::pow(torch::scalar_tensor(100.0), omega));
    const torch::Tensor out = torch::outer(pos.reshape({-1}), omega);
    return torch::cat({torch::sin(out), torch::cos(out)}, 1);
  };
  const torch::Tensor emb = torch::cat({sincos(c / 2, grid[0]), sincos(c / 2, grid[1])}, -1).view({ph, pw, c}) * 0.1;
  return emb.permute({2, 0, 1});
}

TEST(UvPositionEmbedding, SeparableAdditionEqualsTheOfficialMeshgridBitForBit) {
  torch::manual_seed(3);
  for (const auto& [c, ph, pw, w, h] :
       std::vector<std::array<int64_t, 5>>{{8, 3, 4, 56, 42}, {64, 27, 36, 504, 378}, {32, 10, 7, 98, 140}}) {
    const torch::Tensor reference = OfficialUvEmbedding(c, ph, pw, w, h);
    EXPECT_TRUE(torch::equal(UvPositionEmbedding(c, ph, pw, w, h, torch::TensorOptions()), reference))
        << c << " " << ph;
    const torch::Tensor x = torch::randn({2, c, ph, pw});
    EXPECT_TRUE(torch::equal(AddUvPositionEmbedding(x, w, h), x + reference.unsqueeze(0))) << c << " " << ph;
    // A non-contiguous input, and the autograd path (same values, the gradient of an addition).
    const torch::Tensor xt = torch::randn({2, c, pw, ph}).transpose(2, 3);
    EXPECT_TRUE(torch::equal(AddUvPositionEmbedding(xt, w, h), xt + reference.unsqueeze(0)));
    const torch::Tensor xg = x.clone().requires_grad_(true);
    const torch::Tensor yg = AddUvPositionEmbedding(xg, w, h);
    EXPECT_TRUE(torch::equal(yg.detach(), x + reference.unsqueeze(0)));
    const torch::Tensor weights = torch::randn_like(x);
    (yg * weights).sum().backward();
    EXPECT_TRUE(torch::equal(xg.grad(), weights));
  }
}

TEST(DualDptOptions, CheckNamesTheBadField) {
  DualDptOptions o;
  o.out_channels = {256, 512, 1024};
  try {
    o.Check();
    FAIL() << "Check accepted three out_channels";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("head.out_channels"), std::string::npos) << e.what();
  }
}

class R3TinyCameraDecoder : public ::testing::Test {
 protected:
  void SetUp() override {
    const nlohmann::json model = ReadJson(ParityPath("r3_tiny_a/model.json"));
    weights_ = std::make_unique<SafetensorsReader>(ParityPath("r3_tiny_a/weights.safetensors"));
    CameraDecoderOptions cam;
    cam.dim_in = 2 * model["backbone"]["embed_dim"].get<int>();
    dec_ = CameraDecoderRelative(cam);
    LoadParameters(*dec_, *weights_, model["weights_prefix"].get<std::string>() + "cam_dec.");
    ref_ = std::make_unique<SafetensorsReader>(ParityPath("r3_tiny_a/outputs.safetensors"));
  }

  torch::Tensor Ref(const std::string& name) const { return LoadTensorF32(*ref_, name); }

  // Every ordered pair i != j, as the fixture was produced (prefix "" causal run, "full." full run).
  void CheckAllPairs(const std::string& prefix) {
    torch::NoGradGuard no_grad;
    const torch::Tensor depth = Ref(prefix + "depth");
    const int64_t H = depth.size(2), W = depth.size(3);
    const RelativeCameraOutput out = dec_->forward(Ref(prefix + "cam_token"), RelativePairSet::kAll);
    ExpectClose(out.projected, Ref(prefix + "cam_token_projected"), prefix + "cam_token_projected");
    ExpectClose(out.abs_pose_enc, Ref(prefix + "abs_pose_enc"), prefix + "abs_pose_enc");
    ExpectClose(out.fov_hw, Ref(prefix + "fov_hw"), prefix + "fov_hw");
    ExpectClose(FovToFocal(out.fov_hw, H, W), Ref(prefix + "focal_xy"), prefix + "focal_xy");
    ExpectClose(out.rel_t, Ref(prefix + "rel_t"), prefix + "rel_t");
    ExpectClose(out.rel_q, Ref(prefix + "rel_q"), prefix + "rel_q");
    ExpectClose(out.rel_fov, Ref(prefix + "rel_fov"), prefix + "rel_fov");
    ExpectClose(out.rel_conf_r, Ref(prefix + "rel_conf_r"), prefix + "rel_conf_r");
    ExpectClose(out.rel_conf_t, Ref(prefix + "rel_conf_t"), prefix + "rel_conf_t");
    ExpectClose(out.rel_conf, Ref(prefix + "rel_conf"), prefix + "rel_conf");
    ExpectClose(out.rel_mask.to(torch::kFloat32), Ref(prefix + "rel_mask"), prefix + "rel_mask");
  }

  std::unique_ptr<SafetensorsReader> weights_, ref_;
  CameraDecoderRelative dec_{nullptr};
};

TEST_F(R3TinyCameraDecoder, AllOrderedPairsOfTheCausalRun) { CheckAllPairs(""); }
TEST_F(R3TinyCameraDecoder, AllOrderedPairsOfTheFullRun) { CheckAllPairs("full."); }

TEST_F(R3TinyCameraDecoder, CausalPairSetIsTheUpperTriangle) {
  torch::NoGradGuard no_grad;
  const RelativeCameraOutput out = dec_->forward(Ref("cam_token"), RelativePairSet::kCausal);
  const int64_t S = out.projected.size(1);
  const torch::Tensor upper = torch::triu(torch::ones({S, S}, torch::kBool), 1);
  EXPECT_TRUE(torch::equal(out.rel_mask[0], upper));
  const torch::Tensor keep = upper.to(torch::kFloat32);
  ExpectClose(out.rel_t, Ref("rel_t") * keep.unsqueeze(-1), "causal rel_t");
  ExpectClose(out.rel_conf, Ref("rel_conf") * keep, "causal rel_conf");
  // The diagonal of rel_fov still holds each frame's own fov.
  ExpectClose(out.rel_fov.diagonal(0, 1, 2).transpose(1, 2), Ref("fov_hw"), "causal rel_fov diagonal");
}

TEST_F(R3TinyCameraDecoder, StreamingEdgesFromMemoryEqualTheClipTable) {
  torch::NoGradGuard no_grad;
  const torch::Tensor cam_token = Ref("cam_token");
  const torch::Tensor z_all = Ref("cam_token_projected");
  const int64_t S = cam_token.size(1);
  for (int64_t j = 0; j < S; ++j) {
    // Memory = frames 0..j-1 (their cached z), current = frame j.
    const StreamingCameraOutput out = dec_->ForwardAgainstMemory(cam_token.slice(1, j, j + 1), z_all.slice(1, 0, j));
    const std::string tag = "frame " + std::to_string(j);
    ExpectClose(out.projected, z_all.slice(1, j, j + 1), tag + " z");
    ExpectClose(out.abs_pose_enc, Ref("abs_pose_enc").slice(1, j, j + 1), tag + " abs_pose_enc");
    ASSERT_EQ(out.rel_t.size(1), j);
    if (j == 0) continue;
    using torch::indexing::Slice;
    ExpectClose(out.rel_t.select(2, 0), Ref("rel_t").index({Slice(), Slice(0, j), j}), tag + " rel_t");
    ExpectClose(out.rel_q.select(2, 0), Ref("rel_q").index({Slice(), Slice(0, j), j}), tag + " rel_q");
    ExpectClose(out.rel_conf_r.select(2, 0), Ref("rel_conf_r").index({Slice(), Slice(0, j), j}), tag + " conf_r");
    ExpectClose(out.rel_conf_t.select(2, 0), Ref("rel_conf_t").index({Slice(), Slice(0, j), j}), tag + " conf_t");
    ExpectClose(out.rel_conf.select(2, 0), Ref("rel_conf").index({Slice(), Slice(0, j), j}), tag + " conf");
    ExpectClose(out.rel_fov.select(2, 0), Ref("rel_fov").index({Slice(), Slice(0, j), j}), tag + " rel_fov");
  }
}

TEST_F(R3TinyCameraDecoder, StateDictNamesAreTheCheckpointNames) {
  std::set<std::string> ours, theirs;
  for (const auto& item : dec_->named_parameters(true)) ours.insert("da3.cam_dec." + item.key());
  for (const SafetensorsTensorInfo& t : weights_->tensors()) {
    if (t.name.rfind("da3.cam_dec.", 0) == 0) theirs.insert(t.name);
  }
  EXPECT_EQ(ours, theirs);
}

// ---- pose encoding algebra (analytic) ----

torch::Tensor QuatTensor(double x, double y, double z, double w) {
  return torch::tensor({x, y, z, w}, torch::kFloat64);
}

TEST(PoseEncoding, QuaternionToMatrixMatchesEigenAndIgnoresScale) {
  const Eigen::Quaterniond q = QuaternionFromXyzw(0.1, -0.4, 0.3, 0.8).normalized();
  const Eigen::Matrix3d expected = MatrixFromQuaternion(q);
  for (double scale : {1.0, 2.5, 0.3}) {
    const torch::Tensor R = QuaternionXyzwToMatrix(QuatTensor(q.x(), q.y(), q.z(), q.w()) * scale);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(R[r][c].item<double>(), expected(r, c), 1e-12) << scale;
    }
  }
}

TEST(PoseEncoding, MatrixToQuaternionRoundTripsWithNonNegativeW) {
  // Cover all four branches of the robust conversion: rotations by large angles about each axis.
  const std::vector<Eigen::Vector4d> quats = {
      {0.1, 0.2, 0.3, 0.9}, {0.9, 0.1, -0.2, 0.1}, {-0.1, 0.95, 0.2, -0.1}, {0.2, -0.1, 0.96, 0.05}};
  for (const Eigen::Vector4d& v : quats) {
    const Eigen::Vector4d n = v.normalized() * (v.normalized()(3) < 0 ? -1.0 : 1.0);
    const torch::Tensor R = QuaternionXyzwToMatrix(QuatTensor(v(0), v(1), v(2), v(3)));
    const torch::Tensor q = MatrixToQuaternionXyzw(R);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(q[k].item<double>(), n(k), 1e-12) << v.transpose();
  }
}

TEST(PoseEncoding, FovToFocalAndIntrinsics) {
  // fov_w = 2 atan(1/2) gives fx = W; fov_h = 2 atan(1) gives fy = H/2.
  const torch::Tensor fov = torch::tensor({2 * std::atan(1.0), 2 * std::atan(0.5)}, torch::kFloat64);
  const torch::Tensor f = FovToFocal(fov, 100, 60);
  EXPECT_NEAR(f[0].item<double>(), 60.0, 1e-9);
  EXPECT_NEAR(f[1].item<double>(), 50.0, 1e-9);
  // tan clamped at 1e-6: a zero fov gives a finite, huge focal length.
  const torch::Tensor f0 = FovToFocal(torch::zeros({2}, torch::kFloat64), 100, 60);
  EXPECT_NEAR(f0[0].item<double>(), 30.0 / 1e-6, 1e-3);
  torch::Tensor enc = torch::zeros({1, 1, 9}, torch::kFloat64);
  enc[0][0][6] = 1.0;  // identity rotation
  enc[0][0][7] = fov[0];
  enc[0][0][8] = fov[1];
  const PoseEncodingCameras cams = PoseEncodingToCameras(enc, 100, 60);
  const torch::Tensor K = cams.intrinsics[0][0];
  EXPECT_NEAR(K[0][0].item<double>(), 60.0, 1e-9);
  EXPECT_NEAR(K[1][1].item<double>(), 50.0, 1e-9);
  EXPECT_NEAR(K[0][2].item<double>(), 30.0, 1e-12);
  EXPECT_NEAR(K[1][2].item<double>(), 50.0, 1e-12);
  EXPECT_EQ(K[2][2].item<double>(), 1.0);
  // Round trip through the encoder's inverse formula.
  const torch::Tensor back = CamerasToPoseEncoding(cams.rigid, cams.intrinsics, 100, 60).to(torch::kFloat64);
  EXPECT_NEAR(back[0][0][7].item<double>(), fov[0].item<double>(), 1e-6);
  EXPECT_NEAR(back[0][0][8].item<double>(), fov[1].item<double>(), 1e-6);
}

TEST(PoseEncoding, DecodedExtrinsicsInvertTheDecoderPose) {
  torch::Tensor enc = torch::tensor({0.5, -1.0, 2.0, 0.2, -0.3, 0.1, 0.9, 1.0, 1.2}, torch::kFloat64).view({1, 1, 9});
  const DecodedCameras d = DecodeCameraPoseEncoding(enc, 28, 42);
  const PoseEncodingCameras c2w = PoseEncodingToCameras(enc, 28, 42);
  auto hom = [](const torch::Tensor& T) {
    return torch::cat({T, torch::tensor({0.0, 0.0, 0.0, 1.0}, torch::kFloat64).view({1, 1, 1, 4})}, -2);
  };
  const torch::Tensor product = torch::matmul(hom(d.cam_from_world), hom(c2w.rigid));
  EXPECT_TRUE(torch::allclose(product, torch::eye(4, torch::kFloat64).view({1, 1, 4, 4}), 0, 1e-12));
}

TEST(PoseEncoding, ComposeUndoesRelativePose) {
  // w2c poses of frames i and j; the edge i -> j composed onto i gives j back.
  const torch::Tensor pose_i =
      torch::tensor({0.3, 0.1, -0.2, 0.1, 0.2, -0.1, 0.97, 0.9, 1.1}, torch::kFloat64).view({1, 9});
  const torch::Tensor pose_j =
      torch::tensor({-0.5, 0.4, 1.0, -0.3, 0.1, 0.2, 0.92, 0.8, 1.0}, torch::kFloat64).view({1, 9});
  const torch::Tensor rel = RelativePoseFromAbsolute(pose_i, pose_j);
  const torch::Tensor j_again = ComposeRelativePose(rel, pose_i);
  const torch::Tensor q_j = pose_j.slice(-1, 3, 7) / pose_j.slice(-1, 3, 7).norm(2, -1, true);
  EXPECT_TRUE(torch::allclose(j_again.slice(-1, 0, 3), pose_j.slice(-1, 0, 3), 0, 1e-12));
  EXPECT_TRUE(torch::allclose(j_again.slice(-1, 3, 7), q_j, 0, 1e-12));
  EXPECT_TRUE(torch::allclose(j_again.slice(-1, 7, 9), pose_j.slice(-1, 7, 9), 0, 0));
  // T_rel = w2c_j * c2w_i: a point in camera i maps to the same world point seen from camera j.
  const torch::Tensor Ri = QuaternionXyzwToMatrix(pose_i.slice(-1, 3, 7))[0];
  const torch::Tensor Rj = QuaternionXyzwToMatrix(pose_j.slice(-1, 3, 7))[0];
  const torch::Tensor Rr = QuaternionXyzwToMatrix(rel.slice(-1, 3, 7))[0];
  const torch::Tensor p_cam_i = torch::tensor({0.2, -0.7, 3.0}, torch::kFloat64);
  const torch::Tensor p_world = torch::matmul(Ri.t(), p_cam_i - pose_i[0].slice(0, 0, 3));
  const torch::Tensor p_cam_j = torch::matmul(Rj, p_world) + pose_j[0].slice(0, 0, 3);
  EXPECT_TRUE(torch::allclose(torch::matmul(Rr, p_cam_i) + rel[0].slice(0, 0, 3), p_cam_j, 0, 1e-12));
}

}  // namespace
}  // namespace rrr
