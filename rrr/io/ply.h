// rrr/io/ply: binary little-endian PLY point clouds, written and read.
//
// points.ply is rrr's point-cloud output (coloured, optionally with a per-point confidence)
// and the input format of `rrr eval-pointmap`. Written files hold one `vertex` element with
// x, y, z (float32, or float64 on request), red, green, blue (uchar, RGB order) when the
// cloud has colours, and `confidence` (float32) when it has confidences; they open in Open3D,
// MeshLab, CloudCompare and 3DGS tools. The reader takes any binary little-endian PLY whose
// vertex element has x, y, z of a float or double type (any other scalar properties, and any
// elements after the vertices, are skipped) and picks up red/green/blue (uchar) and
// confidence when present. The header is validated line by line; ASCII and big-endian
// files, list properties on the vertex element and truncated data are InputErrors.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rrr {

struct PointCloud {
  std::vector<Eigen::Vector3d> points;         // world coordinates (file units)
  std::vector<std::array<uint8_t, 3>> colors;  // RGB, empty or one per point
  std::vector<float> confidence;               // empty or one per point

  size_t size() const { return points.size(); }
};

struct PlyWriteOptions {
  bool double_precision = false;  // x, y, z as float64 instead of float32
};

// Writes a cloud atomically. colors / confidence must be empty or of the points' size.
void WritePly(const std::string& path, const PointCloud& cloud, const PlyWriteOptions& options = {});

// Streams points to a PLY file without holding them: the vertex count is patched into the
// header on Finish(), which also commits the file atomically (nothing is left at `path`
// if the writer is destroyed unfinished).
class PlyStreamWriter {
 public:
  PlyStreamWriter(const std::string& path, bool with_colors, bool with_confidence, const PlyWriteOptions& options = {});
  ~PlyStreamWriter();
  PlyStreamWriter(const PlyStreamWriter&) = delete;
  PlyStreamWriter& operator=(const PlyStreamWriter&) = delete;

  // Resumable form (AtomicFileWriter's): writes into `working_path`; `resume_at` >= 0 goes on
  // after the first `resume_at` bytes of an earlier writer's working file, which held `count` points.
  PlyStreamWriter(const std::string& path, const std::string& working_path, int64_t resume_at, int64_t count,
                  bool with_colors, bool with_confidence, const PlyWriteOptions& options = {});

  void Add(const Eigen::Vector3d& point, const std::array<uint8_t, 3>& color = {0, 0, 0}, float confidence = 0.0f);
  int64_t count() const { return count_; }
  // Resumable: writes the buffered points and flushes; returns the bytes written (a resume point).
  int64_t Flush();
  void Finish();
  // Resumable: commits a complete copy of the points so far to the destination and goes on.
  void FinishCopy();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t count_ = 0;
};

PointCloud ReadPly(const std::string& path);
// Parses the bytes of a PLY file; `source` names it in errors.
PointCloud ParsePly(const std::string& bytes, const std::string& source);

}  // namespace rrr
