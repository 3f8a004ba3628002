#include "cotrans/model/coupled_jacobian.hpp"

#include <algorithm>
#include <cstddef>

namespace cotrans {
namespace {

using D8 = Dual<8>;

/// out = val with the derivatives dir(s, r, c) of entry (r, c) in state direction s = first + t
/// for the pass's directions t < count, zero in the rest
template <int N, class MatOut, class MatVal, class Dir>
void seedTerm(MatOut& out, const MatVal& val, int first, int count, Dir&& dir) {
  out.resize(val.rows(), val.cols());
  for (Eigen::Index c = 0; c < val.cols(); ++c)
    for (Eigen::Index r = 0; r < val.rows(); ++r) {
      Dual<N>& e = out(r, c);
      e.value() = val(r, c);
      double* de = e.der();
      for (int t = 0; t < count; ++t)
        de[t] = dir(first + t, static_cast<int>(r), static_cast<int>(c));
      for (int t = count; t < N; ++t) de[t] = 0.0;
    }
}

}  // namespace

template <int N>
void agentTermsAsDual(const RobotModel& model, const RobotData& d, const AgentTermsDerivatives& dd,
                      int first, RobotDataTpl<Dual<N>>& out) {
  const int n = model.nq();
  const int count = std::max(0, std::min(N, 2 * n - first));
  const auto js = [](int s) { return static_cast<std::size_t>(s); };
  // depends on q only: zero in the directions qd_j (s >= n)
  seedTerm<N>(out.R_E, d.R_E, first, count, [&](int s, int r, int c) {
    // ([omega_s]x R_E)(r, c) = (omega_s x R_E.col(c))(r)
    return s < n ? d.J6.block<3, 1>(3, s).cross(d.R_E.col(c))(r) : 0.0;
  });
  seedTerm<N>(out.p_E, d.p_E, first, count,
              [&](int s, int r, int) { return s < n ? d.J6(r, s) : 0.0; });
  seedTerm<N>(out.J, d.J, first, count,
              [&](int s, int r, int c) { return s < n ? dd.dJ_dq[js(s)](r, c) : 0.0; });
  seedTerm<N>(out.M, d.M, first, count,
              [&](int s, int r, int c) { return s < n ? dd.dM_dq[js(s)](r, c) : 0.0; });
  seedTerm<N>(out.g, d.g, first, count,
              [&](int s, int r, int) { return s < n ? dd.dg_dq(r, s) : 0.0; });
  // read by the null-space controller only (computeAgentTermsDerivatives leaves its
  // derivatives zero for n = m)
  if (n > model.m())
    seedTerm<N>(out.Binv_JT, d.Binv_JT, first, count,
                [&](int s, int r, int c) { return s < n ? dd.dBinv_JT_dq[js(s)](r, c) : 0.0; });
  // depend on q and qd
  seedTerm<N>(out.Jdot_qdot, d.Jdot_qdot, first, count, [&](int s, int r, int) {
    return s < n ? dd.dJdot_qdot_dq(r, s) : dd.dJdot_qdot_dqd(r, s - n);
  });
  seedTerm<N>(out.Cv, d.Cv, first, count,
              [&](int s, int r, int) { return s < n ? dd.dCv_dq(r, s) : dd.dCv_dqd(r, s - n); });
}

template void agentTermsAsDual<8>(const RobotModel&, const RobotData&, const AgentTermsDerivatives&,
                                  int, RobotDataTpl<Dual<8>>&);

void coupledDynamicsJacobianAnalytic(const CoupledAgentModel& model, CoupledJacobianWork& w,
                                     const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                                     MatD& fx, MatD& fu) {
  constexpr int N = 8;
  const int n = model.nq();
  const VecJ<double> q = x.head(n), qd = x.tail(n);
  computeAgentTerms(model.robot, w.robot, q, qd);
  computeAgentTermsDerivatives(model.robot, w.robot, q, qd, w.terms);
  CoupledAgentDataTpl<D8>& c = w.dual;
  forwardModeJacobian(model, c, x, u, f, fx,
                      [&](const VecX<D8>& xa, const VecT<D8>& ua, int first) {
                        agentTermsAsDual<N>(model.robot, w.robot, w.terms, first, c.robot);
                        computeCoupledTermsFromAgentTerms(model, c, xa.tail(n));
                        coupledDynamicsFromTerms(model, c, xa, ua);
                      });
  coupledInputJacobian(model, c, fu);
}

}  // namespace cotrans
