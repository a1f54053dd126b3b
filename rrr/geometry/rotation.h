// rrr/geometry/rotation: quaternion <-> matrix <-> axis-angle, and rotation angles.
//
// Quaternions are Hamilton. In memory they are Eigen::Quaterniond (coefficients stored
// x, y, z, w); at every boundary the order is written out: TUM files and DA3's camera
// decoder use xyzw, COLMAP and OmniWorld wxyz. Conversions from matrices follow scipy's
// Rotation.from_matrix branch rule (the largest of R00, R11, R22 and the trace picks the
// formula), which stays accurate for any rotation and gives evo's numbers on matrices that
// are slightly non-orthonormal, as in KITTI files.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rrr {

// Unit quaternion of a rotation matrix (scipy branch rule, then normalised). The matrix
// is used as given; it need not be exactly orthonormal.
Eigen::Quaterniond QuaternionFromMatrix(const Eigen::Matrix3d& rotation);

// Rotation matrix of a quaternion of any non-zero norm (it is normalised first).
// Throws InputError if the norm is zero or not finite.
Eigen::Matrix3d MatrixFromQuaternion(const Eigen::Quaterniond& quaternion);

// Quaternion from / to the xyzw (scalar-last) and wxyz (scalar-first) component orders.
Eigen::Quaterniond QuaternionFromXyzw(double x, double y, double z, double w);
Eigen::Quaterniond QuaternionFromWxyz(double w, double x, double y, double z);
Eigen::Vector4d QuaternionToXyzw(const Eigen::Quaterniond& quaternion);
Eigen::Vector4d QuaternionToWxyz(const Eigen::Quaterniond& quaternion);

// Axis-angle (rotation vector: axis * angle, radians) <-> matrix. The matrix -> vector
// direction goes through QuaternionFromMatrix, so it is accurate near 0 and near pi.
Eigen::Matrix3d MatrixFromAxisAngle(const Eigen::Vector3d& rotation_vector);
Eigen::Vector3d AxisAngleFromMatrix(const Eigen::Matrix3d& rotation);

// Rotation angle in radians, 2 * atan2(|v|, |w|) of the matrix's quaternion: evo's RPE-R
// angle. Not acos((trace - 1) / 2), which loses precision near 0 and pi and differs from
// evo on non-orthonormal input.
double RotationAngle(const Eigen::Matrix3d& rotation);
double RotationAngle(const Eigen::Quaterniond& quaternion);

// Angle between two rotations, RotationAngle(a^T b).
double RotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

double DegreesFromRadians(double radians);
double RadiansFromDegrees(double degrees);

}  // namespace rrr
