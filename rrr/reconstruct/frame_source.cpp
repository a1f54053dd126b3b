// rrr/reconstruct/frame_source: image folders, videos and safetensors image tensors as frame streams.
#include "rrr/reconstruct/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/io/image_preprocess.h"
#include "rrr/io/safetensors.h"

namespace rrr {
namespace fs = std::filesystem;

namespace {

constexpr float kImagenetMean[3] = {0.485f, 0.456f, 0.406f};
constexpr float kImagenetStd[3] = {0.229f, 0.224f, 0.225f};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsImageName(const std::string& name) {
  const std::string ext = Lower(fs::path(name).extension().string());
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

// cv::Mat (8-bit BGR / BGRA / gray) -> RGB Image8.
Image8 MatToRgb(const cv::Mat& mat) {
  cv::Mat rgb;
  if (mat.channels() == 1) {
    cv::cvtColor(mat, rgb, cv::COLOR_GRAY2RGB);
  } else if (mat.channels() == 4) {
    cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB);
  } else {
    cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB);
  }
  Image8 out(rgb.cols, rgb.rows, 3);
  for (int y = 0; y < rgb.rows; ++y) std::copy_n(rgb.ptr<uint8_t>(y), rgb.cols * 3, out.Row(y));
  return out;
}

// Counts kept frames and applies stride / max_frames to source indices.
class StrideFilter {
 public:
  explicit StrideFilter(const FrameSourceOptions& o) : o_(o) {}
  bool Keep(int64_t source_index) const { return source_index % o_.frame_stride == 0; }
  bool Full(int64_t kept) const { return o_.max_frames > 0 && kept >= o_.max_frames; }

 private:
  FrameSourceOptions o_;
};

class ImageFolderSource : public FrameSource {
 public:
  ImageFolderSource(const std::string& dir, const FrameSourceOptions& o)
      : dir_(dir), options_(o), filter_(o), files_(ListImageFiles(dir)) {}

  std::optional<SourceFrame> Next() override {
    while (next_ < static_cast<int64_t>(files_.size()) && !filter_.Full(kept_)) {
      const int64_t source_index = next_++;
      if (!filter_.Keep(source_index)) continue;
      const std::string path = (fs::path(dir_) / files_[source_index]).string();
      cv::Mat mat = cv::imread(path, cv::IMREAD_COLOR);  // applies EXIF orientation
      std::string problem;
      if (mat.empty()) {
        problem = "cannot be decoded as an image";
      } else if (first_width_ > 0 && (mat.cols != first_width_ || mat.rows != first_height_)) {
        // One camera per stream: a frame of another size is a stray file, not the next view.
        problem = "is " + std::to_string(mat.cols) + " x " + std::to_string(mat.rows) + ", the first frame " +
                  std::to_string(first_width_) + " x " + std::to_string(first_height_);
      }
      if (!problem.empty()) {
        if (options_.strict)
          throw InputError(path, "", problem, "a decodable image of the first frame's size (input.strict)");
        RRR_LOG(kWarning) << path << ": " << problem << "; frame skipped";
        skipped_.push_back({source_index, files_[source_index], problem});
        continue;
      }
      if (first_width_ == 0) {
        first_width_ = mat.cols;
        first_height_ = mat.rows;
      }
      SourceFrame f = MakeSourceFrame(MatToRgb(mat), options_);
      f.index = kept_++;
      f.source_index = source_index;
      f.name = files_[source_index];
      return f;
    }
    return std::nullopt;
  }
  std::string Describe() const override {
    return "image folder " + dir_ + " (" + std::to_string(files_.size()) + " image files)";
  }
  int64_t ExpectedFrames() const override {
    int64_t n = (static_cast<int64_t>(files_.size()) + options_.frame_stride - 1) / options_.frame_stride;
    return options_.max_frames > 0 ? std::min(n, options_.max_frames) : n;
  }

 private:
  std::string dir_;
  FrameSourceOptions options_;
  StrideFilter filter_;
  std::vector<std::string> files_;
  int64_t next_ = 0, kept_ = 0;
  int first_width_ = 0, first_height_ = 0;  // of the first decoded image
};

class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& path, const FrameSourceOptions& o)
      : path_(path), options_(o), filter_(o), live_(IsLiveInput(path)) {
    if (!live_ && !fs::is_regular_file(path)) {
      throw InputError(path, "", "no such file",
                       "an image folder, a video file, a .safetensors file, a camera device (/dev/videoN), a stream "
                       "URL or - (PPM frames on standard input)");
    }
    if (!capture_.open(path) || !capture_.isOpened()) {
      throw InputError(path, "", live_ ? "cannot be opened as a live video source" : "cannot be opened as a video",
                       live_ ? "a camera device or stream URL OpenCV's video I/O opens"
                             : "a video file OpenCV can decode (e.g. .avi, .mp4)");
    }
    // A live source states no count (or a meaningless one): a failed grab is its end.
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    stated_frames_ = !live_ && std::isfinite(count) && count > 0 ? static_cast<int64_t>(count) : -1;
  }
  bool IsLive() const override { return live_; }

  std::optional<SourceFrame> Next() override {
    while (!ended_ && !filter_.Full(kept_)) {
      cv::Mat bgr;
      const int64_t source_index = next_;
      if (!capture_.grab()) {
        // A packet the decoder refuses fails grab() as the end of the stream does; the next grab()
        // goes on with the next packet. So while the container states more frames, the failed one
        // waits as a candidate skip, recorded once a later frame decodes (a stated count can be an
        // estimate, so failures at the very end are only logged).
        if (stated_frames_ > 0 && next_ < stated_frames_) {
          if (filter_.Keep(next_)) undecoded_.push_back(next_);
          ++next_;
          continue;
        }
        if (!undecoded_.empty()) {
          RRR_LOG(kWarning) << path_ << ": the last " << undecoded_.size() << " of the " << stated_frames_
                            << " frames the container states did not decode";
        }
        ended_ = true;
        break;
      }
      for (int64_t failed : undecoded_) SkipUndecodable(failed);
      undecoded_.clear();
      ++next_;
      if (!filter_.Keep(source_index)) continue;
      if (!capture_.retrieve(bgr) || bgr.empty() || bgr.depth() != CV_8U) {
        SkipUndecodable(source_index);
        continue;
      }
      if (bgr.channels() != 3) cv::cvtColor(bgr, bgr, bgr.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
      SourceFrame f = MakeSourceFrame(JpegRoundTripBgr(bgr.data, bgr.cols, bgr.rows, bgr.step), options_);
      f.index = kept_++;
      f.source_index = source_index;
      f.name = "video frame " + std::to_string(source_index);
      return f;
    }
    if (kept_ == 0 && !reported_empty_) {
      reported_empty_ = true;
      throw InputError(path_, "", "the video has no decodable frame", "a video with at least one frame");
    }
    return std::nullopt;
  }
  std::string Describe() const override { return (live_ ? "live video " : "video ") + path_; }

 private:
  void SkipUndecodable(int64_t source_index) {
    const std::string name = "video frame " + std::to_string(source_index);
    if (options_.strict) throw InputError(path_, name, "cannot be decoded", "a decodable frame (input.strict)");
    RRR_LOG(kWarning) << path_ << ": " << name << " cannot be decoded; frame skipped";
    skipped_.push_back({source_index, name, "cannot be decoded"});
  }

  std::string path_;
  FrameSourceOptions options_;
  StrideFilter filter_;
  cv::VideoCapture capture_;
  int64_t stated_frames_ = -1;      // CAP_PROP_FRAME_COUNT, when the container states one
  std::vector<int64_t> undecoded_;  // failed grabs not yet followed by a decoded frame
  int64_t next_ = 0, kept_ = 0;
  bool ended_ = false, reported_empty_ = false;
  bool live_ = false;
};

// PPM (P6, or P5 grey) images one after another on standard input, as `ffmpeg ... -f image2pipe
// -c:v ppm -` writes them. Each frame is used as soon as its last byte arrives; the end of the input
// at a frame boundary is the end of the stream, within a frame an InputError.
class PpmStreamSource : public FrameSource {
 public:
  PpmStreamSource(std::FILE* in, const FrameSourceOptions& o) : in_(in), options_(o), filter_(o) {}

  std::optional<SourceFrame> Next() override {
    while (!filter_.Full(kept_)) {
      std::optional<Image8> image = ReadFrame();
      if (!image) return std::nullopt;
      const int64_t source_index = next_++;
      if (!filter_.Keep(source_index)) continue;
      const std::string name = "stdin frame " + std::to_string(source_index);
      if (first_width_ > 0 && (image->width != first_width_ || image->height != first_height_)) {
        const std::string problem = "is " + std::to_string(image->width) + " x " + std::to_string(image->height) +
                                    ", the first frame " + std::to_string(first_width_) + " x " +
                                    std::to_string(first_height_);
        if (options_.strict)
          throw InputError("standard input", name, problem, "frames of the first frame's size (input.strict)");
        RRR_LOG(kWarning) << "standard input: " << name << " " << problem << "; frame skipped";
        skipped_.push_back({source_index, name, problem});
        continue;
      }
      first_width_ = image->width;
      first_height_ = image->height;
      SourceFrame f = MakeSourceFrame(*image, options_);
      f.index = kept_++;
      f.source_index = source_index;
      f.name = name;
      return f;
    }
    return std::nullopt;
  }
  std::string Describe() const override { return "PPM frames on standard input"; }
  bool IsLive() const override { return true; }

 private:
  // One header token (whitespace and # comments before it), or "" at the end of the input.
  std::string Token(bool first) {
    std::string token;
    int c;
    while ((c = std::fgetc(in_)) != EOF) {
      if (c == '#') {
        while ((c = std::fgetc(in_)) != EOF && c != '\n') {
        }
        continue;
      }
      if (std::isspace(c)) {
        if (!token.empty()) break;
        continue;
      }
      token.push_back(static_cast<char>(c));
      if (token.size() > 16) break;
    }
    if (token.empty() && !first) Truncated("its header");
    return token;
  }

  [[noreturn]] void Truncated(const std::string& what) {
    throw InputError("standard input", "stdin frame " + std::to_string(next_), "ends inside " + what,
                     "whole PPM (P6 / P5) images one after another");
  }

  int HeaderNumber(const char* field, int low, int high) {
    const std::string t = Token(false);
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || v < low || v > high) {
      throw InputError("standard input", "stdin frame " + std::to_string(next_) + " " + field, "'" + t + "'",
                       "an integer in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
    }
    return static_cast<int>(v);
  }

  std::optional<Image8> ReadFrame() {
    const std::string magic = Token(true);
    if (magic.empty()) return std::nullopt;
    if (magic != "P6" && magic != "P5") {
      throw InputError("standard input", "stdin frame " + std::to_string(next_), "starts with '" + magic + "'",
                       "a PPM (P6) or PGM (P5) image, e.g. ffmpeg -f image2pipe -c:v ppm -");
    }
    const int width = HeaderNumber("width", 1, 1 << 15), height = HeaderNumber("height", 1, 1 << 15);
    const int maxval = HeaderNumber("maxval", 1, 65535);  // the single whitespace after it was read by Token
    const int channels = magic == "P6" ? 3 : 1, bytes = maxval > 255 ? 2 : 1;
    // Read in chunks, so that a header promising a huge frame costs only the bytes that arrive.
    const size_t expected = static_cast<size_t>(width) * height * channels * bytes;
    std::vector<uint8_t> raw;
    while (raw.size() < expected) {
      const size_t at = raw.size(), chunk = std::min<size_t>(expected - at, size_t{1} << 22);
      raw.resize(at + chunk);
      if (std::fread(raw.data() + at, 1, chunk, in_) != chunk) Truncated("its pixels");
    }
    Image8 image(width, height, 3);
    for (size_t p = 0; p < static_cast<size_t>(width) * height; ++p) {
      for (int c = 0; c < 3; ++c) {
        const size_t at = (p * channels + (channels == 3 ? c : 0)) * bytes;
        const int value = bytes == 2 ? (raw[at] << 8 | raw[at + 1]) : raw[at];
        image.pixels[p * 3 + c] = static_cast<uint8_t>(maxval == 255 ? value : (value * 255 + maxval / 2) / maxval);
      }
    }
    return image;
  }

  std::FILE* in_;
  FrameSourceOptions options_;
  StrideFilter filter_;
  int64_t next_ = 0, kept_ = 0;
  int first_width_ = 0, first_height_ = 0;
};

class TensorSource : public FrameSource {
 public:
  TensorSource(const std::string& path, const FrameSourceOptions& o) : options_(o), reader_(path) {
    const SafetensorsTensorInfo* info = reader_.Find(o.input_key);
    if (info == nullptr) {
      std::string names;
      for (const auto& t : reader_.tensors()) names += (names.empty() ? "" : ", ") + t.name;
      throw InputError(path, o.input_key, "no such tensor", "--input-key naming one of: " + names);
    }
    const auto& s = info->shape;
    const bool ok5 = s.size() == 5 && s[0] == 1 && s[2] == 3;
    const bool ok4 = s.size() == 4 && s[1] == 3;
    if (!ok5 && !ok4) {
      std::string shape;
      for (int64_t d : s) shape += (shape.empty() ? "" : ", ") + std::to_string(d);
      throw InputError(path, o.input_key, "tensor of shape (" + shape + ")",
                       "an image tensor (1, S, 3, H, W) or (S, 3, H, W)");
    }
    frames_ = s[s.size() - 4];
    height_ = s[s.size() - 2];
    width_ = s[s.size() - 1];
    if (frames_ < 1 || height_ < o.patch_size || width_ < o.patch_size || height_ % o.patch_size != 0 ||
        width_ % o.patch_size != 0) {
      throw InputError(path, o.input_key, "image size " + std::to_string(height_) + " x " + std::to_string(width_),
                       "H and W positive multiples of the patch size " + std::to_string(o.patch_size) +
                           " (tensors are used as is, not resized)");
    }
    if (info->dtype != "F32") {
      throw InputError(path, o.input_key, "dtype " + info->dtype, "F32 (float32) RGB values in [0, 1]");
    }
    data_ = reinterpret_cast<const float*>(reader_.Data(*info));  // memory-mapped, validated size
    const int64_t count = frames_ * 3 * height_ * width_;
    for (int64_t k = 0; k < count; ++k) {
      float x;
      std::memcpy(&x, data_ + k, sizeof(float));  // the data area need not be 4-byte aligned
      if (!(x >= 0.0f && x <= 1.0f)) {
        throw InputError(path, o.input_key + " element " + std::to_string(k),
                         "value " + std::to_string(x) + " outside [0, 1]", "RGB values in [0, 1]");
      }
    }
    path_ = path;
  }

  std::optional<SourceFrame> Next() override {
    StrideFilter filter(options_);
    while (next_ < frames_ && !filter.Full(kept_)) {
      const int64_t source_index = next_++;
      if (!filter.Keep(source_index)) continue;
      SourceFrame f;
      f.index = kept_++;
      f.source_index = source_index;
      f.name = "tensor frame " + std::to_string(source_index);
      f.width = static_cast<int>(width_);
      f.height = static_cast<int>(height_);
      const int64_t plane = width_ * height_;
      const float* src = data_ + source_index * 3 * plane;
      f.network_input.resize(3 * plane);
      f.color = Image8(f.width, f.height, 3);
      for (int c = 0; c < 3; ++c) {
        for (int64_t p = 0; p < plane; ++p) {
          float x;
          std::memcpy(&x, src + c * plane + p, sizeof(float));
          // Same float32 operations as torchvision Normalize on the [0, 1] input.
          f.network_input[c * plane + p] = (x - kImagenetMean[c]) / kImagenetStd[c];
          f.color.pixels[p * 3 + c] = static_cast<uint8_t>(std::lround(x * 255.0f));
        }
      }
      return f;
    }
    return std::nullopt;
  }
  std::string Describe() const override {
    return "tensor " + options_.input_key + " of " + path_ + " (" + std::to_string(frames_) + " frames)";
  }
  int64_t ExpectedFrames() const override {
    int64_t n = (frames_ + options_.frame_stride - 1) / options_.frame_stride;
    return options_.max_frames > 0 ? std::min(n, options_.max_frames) : n;
  }

 private:
  FrameSourceOptions options_;
  SafetensorsReader reader_;
  std::string path_;
  const float* data_ = nullptr;
  int64_t frames_ = 0, height_ = 0, width_ = 0, next_ = 0, kept_ = 0;
};

}  // namespace

void FrameSourceOptions::Visit(OptionVisitor& v) {
  v.Field("size", size, "long edge after the official resize (image folders, videos)");
  v.Field("patch_size", patch_size, "crop each side down to a multiple of this");
  v.Field("frame_stride", frame_stride, "keep every N-th frame");
  v.Field("max_frames", max_frames, "stop after this many frames (0 = all)");
  v.Field("input_key", input_key, "safetensors input: name of the image tensor");
  v.Field("strict", strict, "an unreadable frame (or an image of another size than the first) is an error, not a skip");
}

void FrameSourceOptions::Check() const {
  RequireOption(patch_size > 0, "input.patch_size", "must be positive", "an integer > 0");
  // 0 is resolved by the caller (rrr reconstruct: the checkpoint's training size) before a source opens.
  RequireOption(size == 0 || size >= patch_size, "input.size", "smaller than the patch size",
                "0 (the checkpoint's training size) or an integer >= patch_size");
  RequireOption(frame_stride >= 1, "input.frame_stride", "must be at least 1", "an integer >= 1");
  RequireOption(max_frames >= 0, "input.max_frames", "must not be negative", "0 (all) or a positive count");
}

PinholeIntrinsics SourceFrame::TransformIntrinsics(const PinholeIntrinsics& original) const {
  return original.Scaled(scale_x, scale_y).Cropped(crop_left, crop_top);
}

std::vector<std::string> ListImageFiles(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "not a directory", "a folder of images");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (IsImageName(name) && entry.is_regular_file()) names.push_back(name);
  }
  if (ec) throw InputError(dir, "", "cannot be listed: " + ec.message(), "a readable folder");
  if (names.empty()) throw InputError(dir, "", "no .jpg, .jpeg or .png file in the folder", "a folder of images");
  std::sort(names.begin(), names.end());
  return names;
}

Image8 JpegRoundTripBgr(const uint8_t* bgr, int width, int height, int64_t step) {
  const cv::Mat mat(height, width, CV_8UC3, const_cast<uint8_t*>(bgr), static_cast<size_t>(step));
  std::vector<uint8_t> jpeg;
  // cv2.imwrite's default JPEG quality is 95.
  if (!cv::imencode(".jpg", mat, jpeg, {cv::IMWRITE_JPEG_QUALITY, 95})) {
    throw Error("JPEG encoding of a video frame failed");
  }
  const cv::Mat decoded = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  RRR_CHECK(!decoded.empty()) << "decoding our own JPEG failed";
  return MatToRgb(decoded);
}

SourceFrame MakeSourceFrame(const Image8& rgb, const FrameSourceOptions& options) {
  const PreprocessedImage p = PreprocessLikeR3(rgb, options.size, options.patch_size);
  SourceFrame f;
  f.width = p.rgb.width;
  f.height = p.rgb.height;
  f.network_input = NormalizeForNetwork(p.rgb);
  f.color = p.rgb;
  f.scale_x = static_cast<double>(p.resized_width) / p.original_width;
  f.scale_y = static_cast<double>(p.resized_height) / p.original_height;
  f.crop_left = p.crop_left;
  f.crop_top = p.crop_top;
  f.original_width = p.original_width;
  f.original_height = p.original_height;
  return f;
}

std::unique_ptr<FrameSource> OpenImageFolder(const std::string& dir, const FrameSourceOptions& options) {
  options.Check();
  return std::make_unique<ImageFolderSource>(dir, options);
}

std::unique_ptr<FrameSource> OpenVideo(const std::string& path, const FrameSourceOptions& options) {
  options.Check();
  return std::make_unique<VideoSource>(path, options);
}

std::unique_ptr<FrameSource> OpenTensorFile(const std::string& path, const FrameSourceOptions& options) {
  options.Check();
  return std::make_unique<TensorSource>(path, options);
}

bool IsLiveInput(const std::string& path) {
  return path == "-" || path.rfind("/dev/video", 0) == 0 || path.find("://") != std::string::npos;
}

std::unique_ptr<FrameSource> OpenPpmStream(std::FILE* in, const FrameSourceOptions& options) {
  options.Check();
  return std::make_unique<PpmStreamSource>(in, options);
}

std::unique_ptr<FrameSource> OpenFrameSource(const std::string& path, const FrameSourceOptions& options) {
  options.Check();
  RequireOption(options.size > 0, "input.size", "0 was not resolved to a size", "a long edge >= patch_size");
  if (path == "-") return OpenPpmStream(stdin, options);
  std::error_code ec;
  if (fs::is_directory(path, ec)) return OpenImageFolder(path, options);
  if (Lower(fs::path(path).extension().string()) == ".safetensors") return OpenTensorFile(path, options);
  return OpenVideo(path, options);
}

}  // namespace rrr
