// Frame sources: image folders (official sorted listing, corrupt files skipped and recorded, empty
// folders rejected), videos (the official JPEG round trip, real clip from opencv-doc, unopenable
// files rejected) and safetensors image tensors (shape, dtype and range validated, values used as is).
#include "rrr/reconstruct/frame_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "rrr/core/error.h"
#include "rrr/io/image_preprocess.h"
#include "rrr/io/safetensors.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& tag) {
  const fs::path p =
      fs::temp_directory_path() /
      ("rrr_reconstruct_" + tag + "_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(p);
  return p;
}

// A 640 x 480 BGR image with a pattern that depends on `seed`.
cv::Mat Pattern(int seed, int w = 640, int h = 480) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b((x + seed * 7) % 256, (y * 3) % 256, (x ^ y) % 256);
  return m;
}

Image8 BgrToRgbImage(const cv::Mat& bgr) {
  Image8 out(bgr.cols, bgr.rows, 3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      uint8_t* d = out.Row(y) + 3 * x;
      d[0] = p[2];
      d[1] = p[1];
      d[2] = p[0];
    }
  return out;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ReconstructSource, EmptyFolderIsAnError) {
  const fs::path dir = TempDir("empty");
  std::ofstream(dir / "notes.txt") << "not an image";
  const std::string msg = ErrorOf([&] { OpenFrameSource(dir.string(), {}); });
  EXPECT_NE(msg.find("no .jpg, .jpeg or .png"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dir.string()), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(ReconstructSource, FolderIsSortedAndCorruptImageIsSkippedAndRecorded) {
  const fs::path dir = TempDir("folder");
  cv::imwrite((dir / "frame_10.png").string(), Pattern(2));
  cv::imwrite((dir / "frame_02.png").string(), Pattern(1));
  cv::imwrite((dir / "Frame_00.JPG").string(), Pattern(0));  // upper case sorts first (byte order)
  std::ofstream(dir / "frame_05.jpg", std::ios::binary) << "\xff\xd8 this is not a jpeg";
  FrameSourceOptions o;
  auto source = OpenFrameSource(dir.string(), o);
  EXPECT_EQ(source->ExpectedFrames(), 4);
  std::vector<std::string> names;
  std::vector<int64_t> indices, source_indices;
  while (auto f = source->Next()) {
    names.push_back(f->name);
    indices.push_back(f->index);
    source_indices.push_back(f->source_index);
    // 640 x 480 -> long edge 504: 504 x 378 (36 x 27 patches), no crop needed.
    EXPECT_EQ(f->width, 504);
    EXPECT_EQ(f->height, 378);
    EXPECT_EQ(f->network_input.size(), 3u * 504 * 378);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"Frame_00.JPG", "frame_02.png", "frame_10.png"}));
  EXPECT_EQ(indices, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(source_indices, (std::vector<int64_t>{0, 1, 3}));
  ASSERT_EQ(source->skipped().size(), 1u);
  EXPECT_EQ(source->skipped()[0].name, "frame_05.jpg");
  EXPECT_EQ(source->skipped()[0].source_index, 2);

  // The PNG frame's network input is the official transform of the decoded pixels.
  FrameSourceOptions strided;
  strided.frame_stride = 2;
  strided.max_frames = 1;
  auto s2 = OpenFrameSource(dir.string(), strided);
  auto f0 = s2->Next();
  ASSERT_TRUE(f0.has_value());
  EXPECT_FALSE(s2->Next().has_value());  // max_frames
  const cv::Mat decoded = cv::imread((dir / "Frame_00.JPG").string());
  const PreprocessedImage p = PreprocessLikeR3(BgrToRgbImage(decoded));
  EXPECT_EQ(f0->network_input, NormalizeForNetwork(p.rgb));
  EXPECT_EQ(f0->color.pixels, p.rgb.pixels);
  // Intrinsics of the original image map through the resize (504 / 640).
  const PinholeIntrinsics k = f0->TransformIntrinsics({600, 600, 320, 240});
  EXPECT_NEAR(k.fx, 600 * 504.0 / 640, 1e-9);
  EXPECT_NEAR(k.cx, 320 * 504.0 / 640, 1e-9);
  fs::remove_all(dir);
}

TEST(ReconstructSource, UnopenableVideoIsAnError) {
  const fs::path dir = TempDir("video_bad");
  std::ofstream(dir / "clip.avi", std::ios::binary) << "RIFF garbage that is no video";
  std::string msg = ErrorOf([&] { OpenFrameSource((dir / "clip.avi").string(), {})->Next(); });
  EXPECT_TRUE(msg.find("cannot be opened as a video") != std::string::npos ||
              msg.find("no decodable frame") != std::string::npos)
      << msg;
  msg = ErrorOf([&] { OpenFrameSource((dir / "missing.mp4").string(), {}); });
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(ReconstructSource, RealVideoClipDecodesWithTheOfficialJpegRoundTrip) {
  const std::string path = "/usr/share/doc/opencv-doc/examples/data/tree.avi";  // Debian opencv-doc
  if (!fs::exists(path)) GTEST_SKIP() << path << " absent (install opencv-doc)";
  FrameSourceOptions o;
  o.max_frames = 3;
  o.frame_stride = 2;
  auto source = OpenFrameSource(path, o);
  std::vector<SourceFrame> frames;
  while (auto f = source->Next()) frames.push_back(std::move(*f));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].source_index, 4);

  cv::VideoCapture cap(path);
  cv::Mat bgr;
  ASSERT_TRUE(cap.read(bgr));
  // Official: cv2.imwrite(jpg, quality 95) then PIL open; then the R^3 resize / crop.
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 95});
  const cv::Mat round_trip = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  const PreprocessedImage p = PreprocessLikeR3(BgrToRgbImage(round_trip));
  EXPECT_EQ(frames[0].width, p.rgb.width);
  EXPECT_EQ(frames[0].network_input, NormalizeForNetwork(p.rgb));
  // Long edge 504, each side a multiple of 14.
  EXPECT_EQ(std::max(frames[0].width, frames[0].height) % 14, 0);
  EXPECT_EQ(frames[0].height % 14, 0);
  const double s = 504.0 / std::max(bgr.cols, bgr.rows);
  EXPECT_EQ(frames[0].width, (PythonRound(bgr.cols * s) / 14) * 14);
}

void WriteTensor(const fs::path& path, const std::string& key, const std::vector<int64_t>& shape,
                 const std::vector<float>& values) {
  SafetensorsWriter w;
  w.AddFloat32(key, shape, values.data());
  w.Write(path.string());
}

// A 12-frame Motion-JPEG AVI (every frame its own JPEG packet) whose sixth packet is overwritten
// with bytes that hold no JPEG data, as a damaged recording has: FFmpeg refuses the packet, and
// OpenCV's grab() fails there exactly as at the end of the stream.
fs::path VideoWithACorruptPacket(const fs::path& dir, int corrupt) {
  const fs::path path = dir / "clip.avi";
  {
    cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    EXPECT_TRUE(writer.isOpened());
    for (int i = 0; i < 12; ++i) writer << Pattern(10 * i, 64, 48);
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<size_t> packets;  // JPEG start-of-image markers
  for (size_t i = 0; i + 2 < bytes.size(); ++i) {
    if (uint8_t(bytes[i]) == 0xFF && uint8_t(bytes[i + 1]) == 0xD8 && uint8_t(bytes[i + 2]) == 0xFF)
      packets.push_back(i);
  }
  EXPECT_EQ(packets.size(), 12u);
  for (size_t k = packets[corrupt] + 2; k + 8 < packets[corrupt + 1]; ++k)
    bytes[k] = static_cast<char>((k * 131) & 0x7F);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

TEST(ReconstructSource, CorruptVideoPacketIsSkippedAndTheStreamGoesOn) {
  const fs::path dir = TempDir("video_corrupt_packet");
  const fs::path path = VideoWithACorruptPacket(dir, 5);
  FrameSourceOptions o;
  o.size = 56;
  auto source = OpenVideo(path.string(), o);
  std::vector<int64_t> source_indices;
  while (auto f = source->Next()) {
    EXPECT_EQ(f->index, static_cast<int64_t>(source_indices.size()));
    source_indices.push_back(f->source_index);
  }
  EXPECT_EQ(source_indices, (std::vector<int64_t>{0, 1, 2, 3, 4, 6, 7, 8, 9, 10, 11}));
  ASSERT_EQ(source->skipped().size(), 1u);
  EXPECT_EQ(source->skipped()[0].source_index, 5);
  EXPECT_EQ(source->skipped()[0].name, "video frame 5");
  // The frame after the bad packet is frame 6's picture, not frame 5's.
  {
    auto again = OpenVideo(path.string(), o);
    std::optional<SourceFrame> sixth;
    for (int k = 0; k < 6; ++k) sixth = again->Next();
    const Image8 expected = JpegRoundTripBgr(Pattern(60, 64, 48).data, 64, 48, 64 * 3);
    const SourceFrame reference = MakeSourceFrame(expected, o);
    double diff = 0;
    for (size_t k = 0; k < reference.network_input.size(); ++k) {
      diff = std::max(diff, double(std::abs(reference.network_input[k] - sixth->network_input[k])));
    }
    EXPECT_LT(diff, 0.15) << "the sixth frame read should be source frame 6";
  }
  // --strict: an error naming the frame.
  o.strict = true;
  auto strict = OpenVideo(path.string(), o);
  const std::string msg = ErrorOf([&] {
    while (strict->Next()) {
    }
  });
  EXPECT_NE(msg.find("video frame 5"), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(ReconstructSource, TensorInputIsValidatedAndUsedAsIs) {
  const fs::path dir = TempDir("tensor");
  std::vector<float> values(2 * 3 * 14 * 28);
  for (size_t k = 0; k < values.size(); ++k) values[k] = static_cast<float>((k * 37) % 101) / 100.0f;
  WriteTensor(dir / "good.safetensors", "frames", {1, 2, 3, 14, 28}, values);
  FrameSourceOptions o;
  o.input_key = "frames";
  auto source = OpenFrameSource((dir / "good.safetensors").string(), o);
  EXPECT_EQ(source->ExpectedFrames(), 2);
  auto f0 = source->Next();
  auto f1 = source->Next();
  ASSERT_TRUE(f0 && f1);
  EXPECT_FALSE(source->Next().has_value());
  EXPECT_EQ(f1->width, 28);
  EXPECT_EQ(f1->height, 14);
  const float mean[3] = {0.485f, 0.456f, 0.406f}, stdv[3] = {0.229f, 0.224f, 0.225f};
  const int plane = 14 * 28;
  for (int c = 0; c < 3; ++c) {
    for (int p : {0, 17, plane - 1}) {
      const float x = values[3 * plane + c * plane + p];
      EXPECT_EQ(f1->network_input[c * plane + p], (x - mean[c]) / stdv[c]);
      EXPECT_EQ(f1->color.pixels[3 * p + c], static_cast<uint8_t>(std::lround(x * 255.0f)));
    }
  }

  std::string msg = ErrorOf([&] { OpenFrameSource((dir / "good.safetensors").string(), {}); });
  EXPECT_NE(msg.find("no such tensor"), std::string::npos) << msg;  // default key "images"
  WriteTensor(dir / "shape.safetensors", "frames", {2, 2, 3, 14, 28}, std::vector<float>(2 * values.size(), 0.5f));
  msg = ErrorOf([&] { OpenFrameSource((dir / "shape.safetensors").string(), o); });
  EXPECT_NE(msg.find("(1, S, 3, H, W)"), std::string::npos) << msg;
  WriteTensor(dir / "size.safetensors", "frames", {1, 1, 3, 15, 28}, std::vector<float>(3 * 15 * 28, 0.5f));
  msg = ErrorOf([&] { OpenFrameSource((dir / "size.safetensors").string(), o); });
  EXPECT_NE(msg.find("multiples of the patch size"), std::string::npos) << msg;
  values[100] = 255.0f;  // 8-bit values instead of [0, 1]
  WriteTensor(dir / "range.safetensors", "frames", {1, 2, 3, 14, 28}, values);
  msg = ErrorOf([&] { OpenFrameSource((dir / "range.safetensors").string(), o); });
  EXPECT_NE(msg.find("outside [0, 1]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("frames element 100"), std::string::npos) << msg;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rrr
