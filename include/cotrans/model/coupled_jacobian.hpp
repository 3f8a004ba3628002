// The Jacobian of the coupled dynamics f~_i (coupled.hpp), two ways:
// - coupledDynamicsJacobian<S>: forward-mode AD of the whole of coupledDynamics with the eager
//   dual numbers of common/dual.hpp (all directions of a pass in one evaluation of the model);
// - coupledDynamicsJacobianAnalytic: the agent terms and their closed-form derivatives
//   (computeAgentTermsDerivatives, agent_terms_derivatives.hpp) once in doubles, turned into
//   Dual<8> values, and only the object and grasp part (computeCoupledTermsFromAgentTerms,
//   coupledDynamicsFromTerms) in Dual<8> per pass. The same Jacobian up to rounding
//   (tests/model/test_coupled_jacobian.cpp); the OCPs use it by default
//   (AgentOcpSettings::analytic_agent_derivatives).
#pragma once

#include <algorithm>
#include <type_traits>
#include <utility>

#include "cotrans/common/dual.hpp"
#include "cotrans/common/math.hpp"
#include "cotrans/model/agent_terms_derivatives.hpp"
#include "cotrans/model/coupled.hpp"

namespace cotrans {

/// Number of directions a forward-mode scalar with a fixed-size derivative vector carries
/// (Dual<N>: N; ADC: kChunk).
template <class S>
inline constexpr int kDirectionsOf =
    std::remove_cvref_t<decltype(std::declval<S&>().derivatives())>::RowsAtCompileTime;

/// fu = d f~/d u = [0; M^_i J_Oi^T] in closed form (f~ is affine in u_i), with the null-space
/// controller (nullSpaceControlled) d qdd/du = Jbar J M^ J_Oi^T, Jbar = B^-1 J^T M_i, for
/// n_i > m; from the values of the terms in `c` (after coupledDynamics at (x, u)).
template <class S>
void coupledInputJacobian(const CoupledAgentModel& model, const CoupledAgentDataTpl<S>& c,
                          MatD& fu) {
  const int n = model.nq();
  const int m = model.m();
  fu.setZero(2 * n, m);
  for (int r = 0; r < n; ++r)
    for (int j = 0; j < m; ++j) {
      double sum = 0.0;
      for (int l = 0; l < m; ++l) sum += value(c.Mhat(r, l)) * value(c.grasp.J_Oi(j, l));
      fu(n + r, j) = sum;
    }
  if (n > m) {
    MatD Binv_JT(n, m), Mi(m, m), J(m, n);
    for (int r = 0; r < n; ++r)
      for (int j = 0; j < m; ++j) {
        Binv_JT(r, j) = value(c.robot.Binv_JT(r, j));
        J(j, r) = value(c.robot.J(j, r));
      }
    for (int r = 0; r < m; ++r)
      for (int j = 0; j < m; ++j) Mi(r, j) = value(c.robot.M(r, j));
    const MatD G = fu.bottomRows(n);
    fu.bottomRows(n) = Binv_JT * (Mi * (J * G));
  }
}

/// f = f~_i(x, u) and fx = d f~/d x by forward-mode passes of the N directions of S:
/// `evaluate(xa, ua, first)` computes c.xdot at the state xa seeded in the directions first ..
/// first + N - 1 (seedPass) and the unseeded input ua.
template <class S, class Evaluate>
void forwardModeJacobian(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& c,
                         const VecX<double>& x, const VecT<double>& u, VecX<double>& f, MatD& fx,
                         Evaluate&& evaluate) {
  constexpr int N = kDirectionsOf<S>;
  static_assert(N > 0, "forwardModeJacobian: fixed-size derivatives expected");
  const int nx = 2 * model.nq();
  const int m = model.m();
  VecX<S> xa(nx);
  VecT<S> ua(m);
  for (int j = 0; j < m; ++j) ua(j) = S(u(j));
  fx.resize(nx, nx);
  for (int first = 0; first < nx; first += N) {
    seedPass<N>(xa, x, first);
    evaluate(xa, ua, first);
    const int count = std::min(N, nx - first);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < count; ++j) fx(i, first + j) = c.xdot(i).derivatives()(j);
  }
  f.resize(nx);
  for (int i = 0; i < nx; ++i) f(i) = c.xdot(i).value();
}

/// f~_i(x, u) and its exact Jacobians: fx = d f~/d x by forward-mode AD in ceil(2 n_i / N)
/// passes of the N directions of the scalar S (Dual<N>, or the chunked ADC), fu = d f~/d u =
/// [0; M^_i J_Oi^T] in closed form (f~ is affine in u_i; n_i > m: nullSpaceControlled). `c` is a
/// preallocated workspace; afterwards it holds the last pass's terms.
template <class S>
void coupledDynamicsJacobian(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& c,
                             const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                             MatD& fx, MatD& fu) {
  forwardModeJacobian(model, c, x, u, f, fx,
                      [&](const VecX<S>& xa, const VecT<S>& ua, int /*first*/) {
                        coupledDynamics(model, c, xa, ua);
                      });
  coupledInputJacobian(model, c, fu);
}

/// The workspace of coupledDynamicsJacobianAnalytic: the agent terms in doubles, their
/// derivatives, and the coupled terms in Dual<8>. Build once per model (it does not allocate
/// afterwards); large (some 100 kB): keep it on the heap.
struct CoupledJacobianWork {
  explicit CoupledJacobianWork(const CoupledAgentModel& model)
      : robot(model.robot), terms(model.robot), dual(model) {}
  RobotData robot;              ///< computeAgentTerms at (q, qd)
  AgentTermsDerivatives terms;  ///< computeAgentTermsDerivatives at (q, qd)
  CoupledAgentDataTpl<Dual<8>> dual;
};

/// The agent terms of one Dual<N> pass from their values `d` and analytic derivatives `dd`: the
/// terms the coupled part reads (computeCoupledTermsFromAgentTerms, nullSpaceControlled,
/// coupledInputJacobian): R_E, p_E, J, Jdot qd, M_i, C_i v_i, g_i and (n_i > m) B^-1 J^T. Direction
/// t of the pass is state entry first + t of x = [q; qd] (none past 2 n). R_E and p_E move with
/// dR_E/dq_j = [omega_j]x R_E, dp_E/dq_j = v_j (J6's column j = [v_j; omega_j]). The other
/// fields of `out` are left as they are.
template <int N>
void agentTermsAsDual(const RobotModel& model, const RobotData& d, const AgentTermsDerivatives& dd,
                      int first, RobotDataTpl<Dual<N>>& out);

/// f~_i(x, u), fx = d f~/d x and fu = d f~/d u as coupledDynamicsJacobian<Dual<8>> gives them,
/// with the agent terms' derivatives in closed form: computeAgentTerms and
/// computeAgentTermsDerivatives once in doubles, then per pass of 8 directions agentTermsAsDual
/// and the object and grasp part of coupledDynamics (computeCoupledTermsFromAgentTerms,
/// coupledDynamicsFromTerms; with the PassiveLoad and, n_i > m, the null-space controller) in
/// Dual<8>. No heap allocation.
void coupledDynamicsJacobianAnalytic(const CoupledAgentModel& model, CoupledJacobianWork& w,
                                     const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                                     MatD& fx, MatD& fu);

}  // namespace cotrans
