// rrr/reconstruct/frame_source: the frames a reconstruction consumes -- an image folder, a video file
// or an image tensor in a safetensors file -- each resized, cropped and normalised exactly as the
// official R^3 code does it (docs/r3_official.md d), one frame at a time.
//
//  * Image folder: files ending in .jpg / .jpeg / .png (case-insensitive), sorted by name as
//    Python's sorted() does (byte order); EXIF orientation applied (OpenCV's imread does it,
//    as PIL's exif_transpose does in the official code). An unreadable file among good ones is
//    skipped with a warning and recorded in skipped(); a folder with no image is an InputError.
//  * Video: every decoded frame is JPEG-encoded with OpenCV's default quality 95 and decoded
//    again before preprocessing, because the official code writes each frame to a .jpg with
//    cv2.imwrite and reads it back with PIL. A frame that fails to decode in the middle is
//    skipped and recorded; a file that cannot be opened is an InputError.
//  * Live sources (IsLive()): a camera device (/dev/videoN) or a stream URL (rtsp://, http://, ...)
//    through OpenCV's video I/O like a video file, and "-": PPM (P6 / P5) frames one after another on
//    standard input (ffmpeg -f image2pipe -c:v ppm -), each used as soon as it has arrived. Their
//    length is unknown and they cannot be read again (no --resume).
//  * safetensors: a float tensor (1, S, 3, H, W) or (S, 3, H, W), RGB in [0, 1], used as is (no
//    resize; H and W must be multiples of the patch size), named by `input_key`.
// Frame stride and maximum frame count apply after listing, as in the official code.
// Only the current frame is held in memory (a safetensors file is memory-mapped).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/geometry/camera.h"
#include "rrr/io/pil_resize.h"

namespace rrr {

struct FrameSourceOptions {
  int size = 504;                    // long edge after the official resize (image folders and videos); 0 only
                                     // as a request to the caller for the model's own size (ResolveInputSize)
  int patch_size = 14;               // crop each side down to a multiple of this
  int frame_stride = 1;              // keep every N-th listed frame
  int64_t max_frames = 0;            // stop after this many kept frames (0 = all)
  std::string input_key = "images";  // safetensors: name of the image tensor
  // Off: an unreadable frame (or, in an image folder, an image of another size than the first) is
  // skipped with a warning and recorded; on: it is an InputError naming the file.
  bool strict = false;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// One preprocessed frame.
struct SourceFrame {
  int64_t index = 0;                 // position among the kept frames (0, 1, ...): the stream frame id
  int64_t source_index = 0;          // position in the listing / video / tensor before stride
  std::string name;                  // file name, "video frame N" or "tensor frame N"
  int width = 0, height = 0;         // network input size
  Image8 color;                      // RGB uint8 of the network input (for color/ and the point colours)
  std::vector<float> network_input;  // 3 x H x W, ImageNet-normalised float32 (CHW)
  // Maps intrinsics of the original image to the network image (resize and crop); identity for
  // tensors.
  double scale_x = 1.0, scale_y = 1.0, crop_left = 0.0, crop_top = 0.0;
  int original_width = 0, original_height = 0;  // the image before resize and crop (0: width, height)
  PinholeIntrinsics TransformIntrinsics(const PinholeIntrinsics& original) const;
};

// A frame that could not be read and was skipped.
struct SkippedFrame {
  int64_t source_index = 0;
  std::string name;
  std::string reason;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next kept frame, or nullopt at the end.
  virtual std::optional<SourceFrame> Next() = 0;
  // Frames skipped so far (unreadable), in order.
  const std::vector<SkippedFrame>& skipped() const { return skipped_; }
  // What the source reads, for logs ("image folder DIR (N files)").
  virtual std::string Describe() const = 0;
  // Number of frames it will yield if known in advance (image folder, tensor), else -1.
  virtual int64_t ExpectedFrames() const { return -1; }
  // A camera, a stream or standard input: frames arrive over time and cannot be read again.
  virtual bool IsLive() const { return false; }

 protected:
  std::vector<SkippedFrame> skipped_;
};

// Picks the source by the path: "-" -> PPM frames on standard input, a directory -> image folder,
// *.safetensors -> tensor, else video (a file, or live: /dev/videoN or a URL with "://").
std::unique_ptr<FrameSource> OpenFrameSource(const std::string& path, const FrameSourceOptions& options);
// "-", /dev/video*, or a URL.
bool IsLiveInput(const std::string& path);
// PPM frames read from `in` (standard input for "-"; tests pass a pipe).
std::unique_ptr<FrameSource> OpenPpmStream(std::FILE* in, const FrameSourceOptions& options);

std::unique_ptr<FrameSource> OpenImageFolder(const std::string& dir, const FrameSourceOptions& options);
std::unique_ptr<FrameSource> OpenVideo(const std::string& path, const FrameSourceOptions& options);
std::unique_ptr<FrameSource> OpenTensorFile(const std::string& path, const FrameSourceOptions& options);

// The sorted image file names of a folder (the official listing); InputError if there are none.
std::vector<std::string> ListImageFiles(const std::string& dir);

// The official video round trip on one decoded BGR frame (data, width, height):
// cv::imencode(".jpg", quality 95) + cv::imdecode, returned as RGB.
Image8 JpegRoundTripBgr(const uint8_t* bgr, int width, int height, int64_t step);

// Preprocesses an RGB image into a SourceFrame (official resize + crop + normalisation).
SourceFrame MakeSourceFrame(const Image8& rgb, const FrameSourceOptions& options);

}  // namespace rrr
