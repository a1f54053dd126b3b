// rrr/io/trajectory_io: TUM and KITTI trajectory files.
//
// TUM:   one pose per line, "timestamp tx ty tz qx qy qz qw" (quaternion scalar-last),
//        camera-to-world; lines starting with '#' and blank lines are ignored.
// KITTI: one pose per line, 12 numbers = the top 3x4 of the camera-to-world matrix,
//        row-major; no timestamps (poses are paired by index; timestamps = 0, 1, 2, ...).
// Every malformed line (wrong count, not a number, NaN/inf, zero quaternion) is an
// InputError naming the file and the line. Writers are atomic and print the shortest
// decimal form that reads back to the same double.
#pragma once

#include <string>

#include "rrr/geometry/trajectory.h"

namespace rrr {

enum class TrajectoryFormat { kTum, kKitti };

TrajectoryFormat ParseTrajectoryFormat(const std::string& name);  // "tum" | "kitti"
const char* TrajectoryFormatName(TrajectoryFormat format);

Trajectory ReadTumTrajectory(const std::string& path);
Trajectory ReadKittiTrajectory(const std::string& path);
Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format);

// Parsers of file contents; `source` names the file in errors.
Trajectory ParseTumTrajectory(const std::string& text, const std::string& source);
Trajectory ParseKittiTrajectory(const std::string& text, const std::string& source);

void WriteTumTrajectory(const std::string& path, const Trajectory& trajectory);
void WriteKittiTrajectory(const std::string& path, const Trajectory& trajectory);
void WriteTrajectory(const std::string& path, const Trajectory& trajectory, TrajectoryFormat format);

std::string FormatTumTrajectory(const Trajectory& trajectory);
std::string FormatKittiTrajectory(const Trajectory& trajectory);

}  // namespace rrr
