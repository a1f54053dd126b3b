// rrr/refine/pose_graph_residual: the residuals of one pose-graph edge, as a template.
//
// A node's parameters are x = (omega, c), 6 values: world_from_cam = [Exp(omega) * R0 | c], with R0
// the node's initial world_from_cam rotation (so omega starts at 0, far from the pi singularity) and
// c the camera centre. Parametrising the camera-to-world pose keeps the problem well conditioned: a
// rotation update of a node moves its residuals by lever arms |c_i - c_j| of its own edges, not by
// its distance to the world origin. For the edge i -> j with measurement (R_m, t_m) = cam_j_from_cam_i
// the prediction is R_ij = R_j^T R_i, t_ij = R_j^T (c_i - c_j); the rotation residual is the 9-vector
// R_ij - R_m (chordal; its norm is 2 sqrt(2) sin(angle / 2)) and the translation residual t_ij - t_m.
// The edge cost is w_R H_dR(|e_R|) + w_T H_dT(|e_T|) with the Huber function
// H_d(r) = r^2 / 2 for r <= d, d (r - d / 2) otherwise -- equal to Ceres' ScaledLoss(w, HuberLoss(d))
// on the same residual block. Works on double, rrr::Dual and ceres::Jet.
#pragma once

#include <cmath>

namespace rrr {

struct EdgeConstants {
  double r0_i[9];  // initial world_from_cam rotation of node i, row-major
  double r0_j[9];
  double r_meas[9];  // measured R_ij, row-major
  double t_meas[3];
};

// Rotation matrix (row-major) of Exp(omega) * R0.
template <typename T>
void RotationFromParameters(const T* omega, const double* r0, T* r) {
  const T theta2 = omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2];
  T a, b;  // Exp = I + a [w]x + b [w]x^2
  if (theta2 > 1e-14) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T theta = sqrt(theta2);
    a = sin(theta) / theta;
    b = (T(1.0) - cos(theta)) / theta2;
  } else {  // Taylor terms; exact derivatives at 0 to first order
    a = T(1.0) - theta2 / 6.0;
    b = T(0.5) - theta2 / 24.0;
  }
  const T& x = omega[0];
  const T& y = omega[1];
  const T& z = omega[2];
  T e[9];
  // [w]x = [[0,-z,y],[z,0,-x],[-y,x,0]]; [w]x^2 = w w^T - theta2 I
  e[0] = T(1.0) + b * (x * x - theta2);
  e[1] = -a * z + b * x * y;
  e[2] = a * y + b * x * z;
  e[3] = a * z + b * x * y;
  e[4] = T(1.0) + b * (y * y - theta2);
  e[5] = -a * x + b * y * z;
  e[6] = -a * y + b * x * z;
  e[7] = a * x + b * y * z;
  e[8] = T(1.0) + b * (z * z - theta2);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      r[3 * row + col] = e[3 * row] * r0[col] + e[3 * row + 1] * r0[3 + col] + e[3 * row + 2] * r0[6 + col];
    }
  }
}

// e_r (9) and e_t (3) of the edge; x_i, x_j are the 6 parameters of each node.
template <typename T>
void EdgeResiduals(const T* x_i, const T* x_j, const EdgeConstants& c, T* e_r, T* e_t) {
  T ri[9], rj[9], rij[9];
  RotationFromParameters(x_i, c.r0_i, ri);
  RotationFromParameters(x_j, c.r0_j, rj);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {  // R_j^T R_i
      rij[3 * row + col] = rj[row] * ri[col] + rj[3 + row] * ri[3 + col] + rj[6 + row] * ri[6 + col];
    }
  }
  for (int k = 0; k < 9; ++k) e_r[k] = rij[k] - c.r_meas[k];
  const T d[3] = {x_i[3] - x_j[3], x_i[4] - x_j[4], x_i[5] - x_j[5]};
  for (int row = 0; row < 3; ++row) {  // R_j^T (c_i - c_j)
    e_t[row] = rj[row] * d[0] + rj[3 + row] * d[1] + rj[6 + row] * d[2] - c.t_meas[row];
  }
}

// Huber of a residual given its squared norm s: s / 2 below d^2, d (sqrt(s) - d / 2) above.
template <typename T>
T HuberOfSquaredNorm(const T& s, double d) {
  if (s <= d * d) return s * 0.5;
  using std::sqrt;
  return d * (sqrt(s) - T(0.5 * d));
}

template <typename T>
T EdgeCost(const T* x_i, const T* x_j, const EdgeConstants& c, double w_r, double w_t, double d_r, double d_t) {
  T e_r[9], e_t[3];
  EdgeResiduals(x_i, x_j, c, e_r, e_t);
  T s_r = e_r[0] * e_r[0];
  for (int k = 1; k < 9; ++k) s_r += e_r[k] * e_r[k];
  T s_t = e_t[0] * e_t[0] + e_t[1] * e_t[1] + e_t[2] * e_t[2];
  return HuberOfSquaredNorm(s_r, d_r) * w_r + HuberOfSquaredNorm(s_t, d_t) * w_t;
}

}  // namespace rrr
