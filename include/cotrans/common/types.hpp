// Fixed-capacity Eigen types used throughout cotrans.
//
// Every vector and matrix whose size depends on the robot is a dynamic-size Eigen type with a
// compile-time maximum, so it lives inline (no heap allocation) and evaluations in the control
// loop never allocate. The limits below bound what one agent may have.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <unsupported/Eigen/AutoDiff>

namespace cotrans {

/// Maximum number of joints of one agent (n_i): a 6-DOF base plus a 6-joint arm.
inline constexpr int kMaxJoints = 12;
/// Maximum task-space dimension m (the spatial velocity [v; omega] has 6 components).
inline constexpr int kMaxTask = 6;
/// Maximum number of directions an automatic derivative carries: state (2 n_i) plus input (m).
inline constexpr int kMaxDer = 2 * kMaxJoints + kMaxTask;

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S>
using Mat6 = Eigen::Matrix<S, 6, 6>;

/// Joint-space vector (dim n_i).
template <class S>
using VecJ = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
/// Task-space vector (dim m).
template <class S>
using VecT = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxTask, 1>;
/// Object error [x_O - x_des; v_O] (dim 2m).
template <class S>
using VecE = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, 2 * kMaxTask, 1>;
/// State vector x_i = [q_i; qdot_i] (dim 2 n_i).
template <class S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, 2 * kMaxJoints, 1>;
/// n_i x n_i joint-space matrix.
template <class S>
using MatJJ = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
/// m x n_i task-by-joint matrix (a Jacobian).
template <class S>
using MatTJ = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTask, kMaxJoints>;
/// n_i x m joint-by-task matrix.
template <class S>
using MatJT = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxTask>;
/// m x m task-space matrix.
template <class S>
using MatTT = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTask, kMaxTask>;
/// 6 x n_i spatial Jacobian.
template <class S>
using Mat6J = Eigen::Matrix<S, 6, Eigen::Dynamic, 0, 6, kMaxJoints>;
/// Rows x kMaxDer derivative block (a Jacobian of some function w.r.t. [x; u]).
using MatD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2 * kMaxJoints, kMaxDer>;

/// Forward-mode automatic-differentiation scalar: value plus up to kMaxDer partial derivatives,
/// stored inline.
using ADDer = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDer, 1>;
using AD = Eigen::AutoDiffScalar<ADDer>;

/// Number of directions one pass of the chunked forward-mode AD carries: Eigen's AutoDiffScalar
/// with a fixed-size derivative vector of 2 (one SSE register); a Jacobian w.r.t. k variables
/// takes ceil(k / 2) passes. Its cost per pass against the dynamic-size AD above:
/// cotrans_bench_model, BM_CoupledDynamicsChunkedJacobian (docs/solvers.md, "Chunked fixed-size
/// AD").
inline constexpr int kChunk = 2;
using ADChunkDer = Eigen::Matrix<double, kChunk, 1>;
/// Forward-mode AD scalar carrying kChunk directions (see kChunk).
using ADC = Eigen::AutoDiffScalar<ADChunkDer>;

/// Value part of a scalar (identity for double).
inline double value(double x) {
  return x;
}
inline double value(const AD& x) {
  return x.value();
}
inline double value(const ADC& x) {
  return x.value();
}

}  // namespace cotrans
