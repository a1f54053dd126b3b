#include "rrr/io/trajectory_io.h"

#include <cmath>
#include <sstream>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace {
void RequireNonEmpty(const Trajectory& trajectory, const std::string& source, const char* format) {
  if (trajectory.empty()) {
    throw InputError(source, "", "no poses in file", std::string("at least one ") + format + " pose line");
  }
}
}  // namespace

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  throw InputError("--format", "", "unknown trajectory format '" + name + "'", "tum or kitti");
}

const char* TrajectoryFormatName(TrajectoryFormat format) { return format == TrajectoryFormat::kTum ? "tum" : "kitti"; }

Trajectory ParseTumTrajectory(const std::string& text, const std::string& source) {
  Trajectory trajectory;
  const auto pose = [&](const std::vector<double>& v, long line_number) {
    const Eigen::Quaterniond q = QuaternionFromXyzw(v[4], v[5], v[6], v[7]);
    if (!(q.norm() > 1e-12)) {
      throw InputError(source, LineLocation(line_number), "zero quaternion", "a quaternion with non-zero norm");
    }
    trajectory.Append(v[0], Rigid3(MatrixFromQuaternion(q), Eigen::Vector3d(v[1], v[2], v[3])));
  };
  ForEachNumberRow(text, source, 8, "8: timestamp tx ty tz qx qy qz qw", pose);
  RequireNonEmpty(trajectory, source, "TUM");
  return trajectory;
}

Trajectory ParseKittiTrajectory(const std::string& text, const std::string& source) {
  Trajectory trajectory;
  const auto pose = [&](const std::vector<double>& v, long line_number) {
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
    }
    if (std::abs(m.leftCols<3>().determinant()) < 1e-6) {
      throw InputError(source, LineLocation(line_number), "rotation part is singular",
                       "a 3x3 rotation (determinant 1)");
    }
    trajectory.Append(static_cast<double>(trajectory.size()), Rigid3::FromMatrix(m));
  };
  ForEachNumberRow(text, source, 12, "12: the 3x4 camera-to-world matrix, row-major", pose);
  RequireNonEmpty(trajectory, source, "KITTI");
  return trajectory;
}

Trajectory ReadTumTrajectory(const std::string& path) { return ParseTumTrajectory(ReadFileToString(path), path); }
Trajectory ReadKittiTrajectory(const std::string& path) { return ParseKittiTrajectory(ReadFileToString(path), path); }
Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  return format == TrajectoryFormat::kTum ? ReadTumTrajectory(path) : ReadKittiTrajectory(path);
}

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  RRR_CHECK(trajectory.timestamps.size() == trajectory.size());
  std::string out = "# timestamp tx ty tz qx qy qz qw (camera-to-world, OpenCV camera axes)\n";
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Rigid3& pose = trajectory.world_from_cam[i];
    const Eigen::Vector4d q = QuaternionToXyzw(pose.quaternion());
    const Eigen::Vector3d& t = pose.translation();
    out += FormatDouble(trajectory.timestamps[i]);
    for (int k = 0; k < 3; ++k) out += " " + FormatDouble(t[k]);
    for (int k = 0; k < 4; ++k) out += " " + FormatDouble(q[k]);
    out += "\n";
  }
  return out;
}

std::string FormatKittiTrajectory(const Trajectory& trajectory) {
  std::string out;
  for (const Rigid3& pose : trajectory.world_from_cam) {
    const Eigen::Matrix<double, 3, 4> m = pose.Matrix3x4();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) out += (r == 0 && c == 0 ? "" : " ") + FormatDouble(m(r, c));
    }
    out += "\n";
  }
  return out;
}

void WriteTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  WriteFileAtomic(path, FormatTumTrajectory(trajectory));
}
void WriteKittiTrajectory(const std::string& path, const Trajectory& trajectory) {
  WriteFileAtomic(path, FormatKittiTrajectory(trajectory));
}
void WriteTrajectory(const std::string& path, const Trajectory& trajectory, TrajectoryFormat format) {
  if (format == TrajectoryFormat::kTum) {
    WriteTumTrajectory(path, trajectory);
  } else {
    WriteKittiTrajectory(path, trajectory);
  }
}

}  // namespace rrr
