// The Jacobian of the coupled dynamics f~_i (coupled.hpp) by eager forward-mode dual numbers
// (common/dual.hpp): all directions of a pass in one evaluation of the model code.
#pragma once

#include <algorithm>
#include <type_traits>
#include <utility>

#include "cotrans/common/dual.hpp"
#include "cotrans/common/math.hpp"
#include "cotrans/model/coupled.hpp"

namespace cotrans {

/// Number of directions a forward-mode scalar with a fixed-size derivative vector carries
/// (Dual<N>: N; ADC: kChunk).
template <class S>
inline constexpr int kDirectionsOf =
    std::remove_cvref_t<decltype(std::declval<S&>().derivatives())>::RowsAtCompileTime;

/// f~_i(x, u) and its exact Jacobians: fx = d f~/d x by forward-mode AD in ceil(2 n_i / N)
/// passes of the N directions of the scalar S (Dual<N>, or the chunked ADC), fu = d f~/d u =
/// [0; M^_i J_Oi^T] in closed form (f~ is affine in u_i; n_i > m: nullSpaceControlled). `c` is a
/// preallocated workspace; afterwards it holds the last pass's terms.
template <class S>
void coupledDynamicsJacobian(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& c,
                             const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                             MatD& fx, MatD& fu) {
  constexpr int N = kDirectionsOf<S>;
  static_assert(N > 0, "coupledDynamicsJacobian: fixed-size derivatives expected");
  const int n = model.nq();
  const int nx = 2 * n;
  const int m = model.m();
  VecX<S> xa(nx);
  VecT<S> ua(m);
  for (int j = 0; j < m; ++j) ua(j) = S(u(j));
  fx.resize(nx, nx);
  for (int first = 0; first < nx; first += N) {
    seedPass<N>(xa, x, first);
    coupledDynamics(model, c, xa, ua);
    const int count = std::min(N, nx - first);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < count; ++j) fx(i, first + j) = c.xdot(i).derivatives()(j);
  }
  f.resize(nx);
  for (int i = 0; i < nx; ++i) f(i) = c.xdot(i).value();
  // xdot_tail = M^ (J_Oi^T u - C~ qd - g~), so d f~/du = [0; M^ J_Oi^T]
  fu.setZero(nx, m);
  for (int r = 0; r < n; ++r)
    for (int j = 0; j < m; ++j) {
      double sum = 0.0;
      for (int l = 0; l < m; ++l) sum += c.Mhat(r, l).value() * c.grasp.J_Oi(j, l).value();
      fu(n + r, j) = sum;
    }
  if (n > m) {
    // with the null-space controller (nullSpaceControlled): d qdd/du = Jbar J M^ J_Oi^T,
    // Jbar = B^-1 J^T M_i
    MatD Binv_JT(n, m), Mi(m, m), J(m, n);
    for (int r = 0; r < n; ++r)
      for (int j = 0; j < m; ++j) {
        Binv_JT(r, j) = c.robot.Binv_JT(r, j).value();
        J(j, r) = c.robot.J(j, r).value();
      }
    for (int r = 0; r < m; ++r)
      for (int j = 0; j < m; ++j) Mi(r, j) = c.robot.M(r, j).value();
    const MatD G = fu.bottomRows(n);
    fu.bottomRows(n) = Binv_JT * (Mi * (J * G));
  }
}

}  // namespace cotrans
