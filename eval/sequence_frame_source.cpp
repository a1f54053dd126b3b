// eval/sequence_frame_source: dataset sequence -> FrameSource adapter (see the header).
#include "eval/sequence_frame_source.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"

namespace rrr {
namespace {

class SequenceFrameSource : public FrameSource {
 public:
  SequenceFrameSource(SequencePtr sequence, const FrameSourceOptions& options, std::string description)
      : sequence_(std::move(sequence)), options_(options), description_(std::move(description)) {
    RRR_CHECK(sequence_ != nullptr);
    options_.Check();
  }

  std::optional<SourceFrame> Next() override {
    while (next_ < sequence_->size()) {
      const std::size_t i = next_++;
      if (i % static_cast<std::size_t>(options_.frame_stride) != 0) continue;
      if (options_.max_frames > 0 && kept_ >= options_.max_frames) return std::nullopt;
      const Frame frame = sequence_->LoadFrame(i);
      const std::string where = sequence_->name() + "/" + sequence_->record(i).name;
      if (frame.image.empty() || frame.image.type() != CV_8UC3) {
        throw InputError(description_, where, "frame has no 8-bit RGB image", "an image per frame to reconstruct");
      }
      Image8 rgb(frame.image.cols, frame.image.rows, 3);
      for (int r = 0; r < frame.image.rows; ++r) {
        std::memcpy(rgb.Row(r), frame.image.ptr<uint8_t>(r), static_cast<std::size_t>(frame.image.cols) * 3);
      }
      SourceFrame f = MakeSourceFrame(rgb, options_);
      f.index = kept_++;
      f.source_index = static_cast<int64_t>(i);
      f.name = sequence_->record(i).name;
      return f;
    }
    return std::nullopt;
  }

  std::string Describe() const override {
    return "dataset sequence " + description_ + " (" + std::to_string(sequence_->size()) + " frames)";
  }

  int64_t ExpectedFrames() const override {
    const int64_t n = (static_cast<int64_t>(sequence_->size()) + options_.frame_stride - 1) / options_.frame_stride;
    return options_.max_frames > 0 ? std::min(n, options_.max_frames) : n;
  }

 private:
  SequencePtr sequence_;
  FrameSourceOptions options_;
  std::string description_;
  std::size_t next_ = 0;
  int64_t kept_ = 0;
};

class ImageListFrameSource : public FrameSource {
 public:
  ImageListFrameSource(std::vector<std::string> files, const FrameSourceOptions& options, std::string description)
      : files_(std::move(files)), options_(options), description_(std::move(description)) {
    options_.Check();
  }

  std::optional<SourceFrame> Next() override {
    while (next_ < files_.size()) {
      const std::size_t i = next_++;
      if (i % static_cast<std::size_t>(options_.frame_stride) != 0) continue;
      if (options_.max_frames > 0 && kept_ >= options_.max_frames) return std::nullopt;
      const cv::Mat bgr = cv::imread(files_[i], cv::IMREAD_COLOR);
      if (bgr.empty()) {
        skipped_.push_back({static_cast<int64_t>(i), files_[i], "cannot be decoded as an image"});
        continue;
      }
      cv::Mat rgb_mat;
      cv::cvtColor(FitToFirstSize(bgr), rgb_mat, cv::COLOR_BGR2RGB);
      Image8 rgb(rgb_mat.cols, rgb_mat.rows, 3);
      for (int r = 0; r < rgb_mat.rows; ++r) {
        std::memcpy(rgb.Row(r), rgb_mat.ptr<uint8_t>(r), static_cast<std::size_t>(rgb_mat.cols) * 3);
      }
      SourceFrame f = MakeSourceFrame(rgb, options_);
      f.index = kept_++;
      f.source_index = static_cast<int64_t>(i);
      f.name = files_[i];
      return f;
    }
    return std::nullopt;
  }

  // The first image fixes the size; another size is covered and centre-cropped to it.
  cv::Mat FitToFirstSize(const cv::Mat& image) {
    if (first_size_.area() == 0) first_size_ = image.size();
    if (image.size() == first_size_) return image;
    const double scale = std::max(static_cast<double>(first_size_.width) / image.cols,
                                  static_cast<double>(first_size_.height) / image.rows);
    const cv::Size covered(std::max(first_size_.width, static_cast<int>(std::lround(image.cols * scale))),
                           std::max(first_size_.height, static_cast<int>(std::lround(image.rows * scale))));
    cv::Mat resized;
    cv::resize(image, resized, covered, 0, 0, scale < 1.0 ? cv::INTER_AREA : cv::INTER_CUBIC);
    const cv::Rect crop((covered.width - first_size_.width) / 2, (covered.height - first_size_.height) / 2,
                        first_size_.width, first_size_.height);
    return resized(crop).clone();
  }

  std::string Describe() const override {
    return "image list " + description_ + " (" + std::to_string(files_.size()) + " files)";
  }

 private:
  std::vector<std::string> files_;
  FrameSourceOptions options_;
  std::string description_;
  std::size_t next_ = 0;
  int64_t kept_ = 0;
  cv::Size first_size_;
};

}  // namespace

std::unique_ptr<FrameSource> OpenImageListFrameSource(std::vector<std::string> files, const FrameSourceOptions& options,
                                                      const std::string& description) {
  if (files.empty()) throw InputError(description, "", "no image files", "at least one image");
  return std::make_unique<ImageListFrameSource>(std::move(files), options, description);
}

std::unique_ptr<FrameSource> OpenSequenceFrameSource(SequencePtr sequence, const FrameSourceOptions& options,
                                                     const std::string& description) {
  return std::make_unique<SequenceFrameSource>(std::move(sequence), options, description);
}

}  // namespace rrr
