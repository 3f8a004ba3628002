#include "cotrans/model/agent_terms_derivatives.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace cotrans {
namespace {

using Vec3d = Eigen::Vector3d;

// the spatial helpers are small and called O(n^2) times: inline them (GCC kept them out of line)
#if defined(__GNUC__)
#define COTRANS_SPATIAL_INLINE __attribute__((always_inline)) inline
#else
#define COTRANS_SPATIAL_INLINE inline
#endif

COTRANS_SPATIAL_INLINE Vec3d ang(const Spatial& s) {
  return s.head<3>();
}
COTRANS_SPATIAL_INLINE Vec3d lin(const Spatial& s) {
  return s.tail<3>();
}
COTRANS_SPATIAL_INLINE Spatial spatial(const Vec3d& angular, const Vec3d& linear) {
  Spatial s;
  s.head<3>() = angular;
  s.tail<3>() = linear;
  return s;
}

/// a x b of two motions
COTRANS_SPATIAL_INLINE Spatial crossMotion(const Spatial& a, const Spatial& b) {
  return spatial(ang(a).cross(ang(b)), ang(a).cross(lin(b)) + lin(a).cross(ang(b)));
}
/// a x* f of a motion and a force
COTRANS_SPATIAL_INLINE Spatial crossForce(const Spatial& a, const Spatial& f) {
  return spatial(ang(a).cross(ang(f)) + lin(a).cross(lin(f)), ang(a).cross(lin(f)));
}
/// I x: the momentum of the motion x
COTRANS_SPATIAL_INLINE Spatial times(const SpatialInertia& I, const Spatial& x) {
  return spatial(I.Jo * ang(x) + I.h.cross(lin(x)), I.m * lin(x) - I.h.cross(ang(x)));
}
COTRANS_SPATIAL_INLINE SpatialInertia plus(const SpatialInertia& a, const SpatialInertia& b) {
  SpatialInertia c;
  c.m = a.m + b.m;
  c.h = a.h + b.h;
  c.Jo = a.Jo + b.Jo;
  return c;
}

/// the reference point o (the centre of mass), the subspaces S_k and the link inertias about o
void spatialGeometry(const RobotModel& model, const RobotData& d, AgentTermsDerivatives::Work& w) {
  const int n = model.nq();
  double mass = 0.0;
  w.o.setZero();
  for (int k = 0; k < n; ++k) {
    const double m = model.links[static_cast<std::size_t>(k)].mass;
    mass += m;
    w.o += m * d.p_com[k];
  }
  if (mass > 0.0) w.o /= mass;
  for (int k = 0; k < n; ++k) {
    const Link& ln = model.links[static_cast<std::size_t>(k)];
    if (model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute)
      w.S[k] = spatial(d.axis[k], (d.p_link[k] - w.o).cross(d.axis[k]));
    else
      w.S[k] = spatial(Vec3d::Zero(), d.axis[k]);
    const Vec3d c = d.p_com[k] - w.o;
    SpatialInertia& I = w.I[k];
    I.m = ln.mass;
    I.h = ln.mass * c;
    I.Jo = d.R_link[k] * ln.inertia * d.R_link[k].transpose() +
           ln.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    // buoyancy: mass -rho V at the centre of buoyancy (its rotational inertia never enters, as
    // the gravity terms only apply it to accelerations with no angular part)
    const double mb = model.buoyantMass(k);
    SpatialInertia& Ib = w.Ib[k];
    Ib.m = -mb;
    Ib.h = -mb * (d.p_link[k] + d.R_link[k] * ln.buoyancy_center - w.o);
    Ib.Jo.setZero();
  }
}

/// the recursive Newton-Euler algorithm in world axes about o at qdd = 0: v_k, c_k, the forces of
/// h and of g_q and their suffix sums F_k, Fg_k, and the composite inertias
void spatialRnea(const RobotModel& model, const VecJ<double>& qd, AgentTermsDerivatives::Work& w) {
  const int n = model.nq();
  w.a0 = spatial(Vec3d::Zero(), -model.gravity);
  Spatial v = Spatial::Zero(), c = Spatial::Zero();
  for (int k = 0; k < n; ++k) {
    v += w.S[k] * qd(k);
    c += crossMotion(v, w.S[k]) * qd(k);
    w.v[k] = v;
    w.c[k] = c;
  }
  for (int k = n - 1; k >= 0; --k) {
    const SpatialInertia& I = w.I[k];
    w.Iv[k] = times(I, w.v[k]);
    w.Ia[k] = times(I, w.a0 + w.c[k]);
    w.fb[k] = times(w.Ib[k], w.a0);
    w.f[k] = w.Ia[k] + crossForce(w.v[k], w.Iv[k]) + w.fb[k];
    const Spatial fg = times(I, w.a0) + w.fb[k];
    const bool last = k == n - 1;
    w.F[k] = last ? w.f[k] : Spatial(w.f[k] + w.F[k + 1]);
    w.Fg[k] = last ? fg : Spatial(fg + w.Fg[k + 1]);
    w.Ic[k] = last ? I : plus(I, w.Ic[k + 1]);
    const SpatialInertia Ig = plus(I, w.Ib[k]);
    w.Igc[k] = last ? Ig : plus(Ig, w.Igc[k + 1]);
  }
}

/// suffix sums of w.df over k >= j into w.df (so w.df[k] = dF_k for k >= j), then
/// out(i, j) = S_i . dF_{max(i, j)} + [i >= j] (S_j x S_i) . F_i (F: the undifferentiated forces;
/// null for derivatives with respect to qd, where S does not move)
void projectForces(int n, int j, AgentTermsDerivatives::Work& w,
                   const std::array<Spatial, kMaxJoints>* F, MatJJ<double>& out) {
  for (int k = n - 2; k >= j; --k) w.df[k] += w.df[k + 1];
  for (int i = 0; i < n; ++i) {
    double t = w.S[i].dot(w.df[std::max(i, j)]);
    if (F != nullptr && i >= j) t += crossMotion(w.S[j], w.S[i]).dot((*F)[i]);
    out(i, j) = t;
  }
}

/// d h/dq and d g_q/dq, column j: bodies k >= j move by the twist S_j (v_p = v_{j-1}, c_p =
/// c_{j-1}), with
///   dv_k = S_j x (v_k - v_p),
///   dc_k = S_j x (c_k - c_p) - (S_j x v_p) x (v_k - v_p),
///   df_k = dI_k a_k + I_k dc_k + dv_k x* I_k v_k + v_k x* (dI_k v_k + I_k dv_k),
///   dI_k x = S_j x* I_k x - I_k (S_j x x).
/// Collected as a rigid motion of f_k and a correction, with two inertia products per (j, k):
///   df_k = S_j x* I_k a_k + dv_k x* I_k v_k + I_k e_k + v_k x* (S_j x* I_k v_k - I_k (S_j x v_p)),
///   e_k = dc_k - S_j x a_k = -S_j x (a0 + c_p) - (S_j x v_p) x (v_k - v_p).
/// Gravity alone (qd = 0) sums in closed form over the composite bodies:
///   dFg_i = S_j x* I^C_i a0 - I^C_i (S_j x a0) for i >= j.
void rneaDerivativesQ(const RobotModel& model, AgentTermsDerivatives::Work& w,
                      AgentTermsDerivatives& out) {
  const int n = model.nq();
  for (int j = 0; j < n; ++j) {
    const Spatial& Sj = w.S[j];
    const Spatial vp = j > 0 ? w.v[j - 1] : Spatial::Zero();
    const Spatial cp = j > 0 ? w.c[j - 1] : Spatial::Zero();
    const Spatial Sv = crossMotion(Sj, vp);
    const Spatial Sa = crossMotion(Sj, w.a0 + cp);
    const Spatial Sg = crossMotion(Sj, w.a0);
    for (int k = j; k < n; ++k) {
      const SpatialInertia& I = w.I[k];
      const Spatial dv_rel = w.v[k] - vp;
      const Spatial dv = crossMotion(Sj, dv_rel);
      const Spatial e = -(Sa + crossMotion(Sv, dv_rel));
      w.df[k] = crossForce(Sj, w.Ia[k]) + crossForce(dv, w.Iv[k]) + times(I, e) +
                crossForce(w.v[k], crossForce(Sj, w.Iv[k]) - times(I, Sv)) +
                crossForce(Sj, w.fb[k]) - times(w.Ib[k], Sg);
    }
    projectForces(n, j, w, &w.F, out.dh_dq);
    // weight and buoyancy: the composites of I_k + Ib_k
    const Spatial dFg_j = crossForce(Sj, w.Fg[j]) - times(w.Igc[j], Sg);
    for (int i = 0; i < n; ++i) {
      if (i < j) {
        out.dg_q_dq(i, j) = w.S[i].dot(dFg_j);
      } else {
        const Spatial dFg = crossForce(Sj, w.Fg[i]) - times(w.Igc[i], Sg);
        out.dg_q_dq(i, j) = w.S[i].dot(dFg) + crossMotion(Sj, w.S[i]).dot(w.Fg[i]);
      }
    }
  }
}

/// d h/dqd, column j: for k >= j, dv_k = S_j, dc_k = S_j x (v_k - 2 v_{j-1}),
/// df_k = I_k dc_k + S_j x* I_k v_k + v_k x* I_k S_j
void rneaDerivativesQd(const RobotModel& model, AgentTermsDerivatives::Work& w,
                       AgentTermsDerivatives& out) {
  const int n = model.nq();
  for (int j = 0; j < n; ++j) {
    const Spatial& Sj = w.S[j];
    const Spatial vp = j > 0 ? w.v[j - 1] : Spatial::Zero();
    for (int k = j; k < n; ++k) {
      const SpatialInertia& I = w.I[k];
      w.df[k] = times(I, crossMotion(Sj, w.v[k] - 2.0 * vp)) + crossForce(Sj, w.Iv[k]) +
                crossForce(w.v[k], times(I, Sj));
    }
    projectForces(n, j, w, nullptr, out.dh_dqd);
  }
}

/// dB/dq_j from B_ik = S_i^T I^C_k S_k (i <= k): zero for j <= i, S_i . (S_j x* I^C_k S_k) for
/// i < j <= k, S_i . (S_j x* I^C_j S_k - I^C_j (S_j x S_k)) for k < j
void massMatrixDerivatives(const RobotModel& model, AgentTermsDerivatives::Work& w,
                           AgentTermsDerivatives& out) {
  const int n = model.nq();
  std::array<Spatial, kMaxJoints> IcS;
  for (int k = 0; k < n; ++k) IcS[k] = times(w.Ic[k], w.S[k]);
  for (int j = 0; j < n; ++j) {
    MatJJ<double>& dB = out.dB_dq[static_cast<std::size_t>(j)];
    dB.setZero(n, n);
    const Spatial& Sj = w.S[j];
    for (int k = 0; k < n; ++k) {
      const Spatial y = k >= j ? crossForce(Sj, IcS[k])
                               : Spatial(crossForce(Sj, times(w.Ic[j], w.S[k])) -
                                         times(w.Ic[j], crossMotion(Sj, w.S[k])));
      for (int i = 0; i < std::min(j, k + 1); ++i) {
        const double b = w.S[i].dot(y);
        dB(i, k) = b;
        dB(k, i) = b;
      }
    }
  }
}

/// dJ/dq_j: J6's column k is [nu_k + omega_k x r_E; omega_k] with S_k = [omega_k; nu_k], moved
/// by dS_k = S_j x S_k (k >= j), and dr_E = nu_j + omega_j x r_E
void jacobianDerivatives(const RobotModel& model, const RobotData& d,
                         AgentTermsDerivatives::Work& w, AgentTermsDerivatives& out) {
  const int n = model.nq();
  const int m = model.m();
  const Vec3d r = d.p_E - w.o;
  for (int j = 0; j < n; ++j) {
    const Spatial& Sj = w.S[j];
    const Vec3d dr = lin(Sj) + ang(Sj).cross(r);
    MatTJ<double>& dJ = out.dJ_dq[static_cast<std::size_t>(j)];
    dJ.resize(m, n);
    for (int k = 0; k < n; ++k) {
      const Spatial dS = k >= j ? crossMotion(Sj, w.S[k]) : Spatial(Spatial::Zero());
      Vec6<double> col;
      col << lin(dS) + ang(dS).cross(r) + ang(w.S[k]).cross(dr), ang(dS);
      for (int t = 0; t < m; ++t) dJ(t, k) = col(model.taskRow(t));
    }
  }
}

/// the task rows of the derivative of Jdot qd = [c' + alpha x r + omega x (v_o + omega x r);
/// alpha] (the classical acceleration of E; [alpha; c'] = c_{n-1}, [omega; v_o] = v_{n-1}) along
/// dv, dc, dr, into the contiguous column col (m entries)
void jdotQdotDirection(const RobotModel& model, const AgentTermsDerivatives::Work& w,
                       const Vec3d& r, const Spatial& dv, const Spatial& dc, const Vec3d& dr,
                       double* col) {
  const int n = model.nq();
  const Spatial& v = w.v[n - 1];
  const Spatial& c = w.c[n - 1];
  const Vec3d om = ang(v), dom = ang(dv);
  const Vec3d vE = lin(v) + om.cross(r);
  const Vec3d dvE = lin(dv) + dom.cross(r) + om.cross(dr);
  Vec6<double> x;
  x << lin(dc) + ang(dc).cross(r) + ang(c).cross(dr) + dom.cross(vE) + om.cross(dvE), ang(dc);
  for (int t = 0; t < model.m(); ++t) col[t] = x(model.taskRow(t));
}

void jdotQdotDerivatives(const RobotModel& model, const RobotData& d,
                         const AgentTermsDerivatives::Work& w, AgentTermsDerivatives& out) {
  const int n = model.nq();
  const Vec3d r = d.p_E - w.o;
  const Spatial& vn = w.v[n - 1];
  const Spatial& cn = w.c[n - 1];
  for (int j = 0; j < n; ++j) {
    const Spatial& Sj = w.S[j];
    const Spatial vp = j > 0 ? w.v[j - 1] : Spatial::Zero();
    const Spatial cp = j > 0 ? w.c[j - 1] : Spatial::Zero();
    const Spatial dv = crossMotion(Sj, vn - vp);
    const Spatial dc = crossMotion(Sj, cn - cp) - crossMotion(crossMotion(Sj, vp), vn - vp);
    const Vec3d dr = lin(Sj) + ang(Sj).cross(r);
    jdotQdotDirection(model, w, r, dv, dc, dr, &out.dJdot_qdot_dq(0, j));
    jdotQdotDirection(model, w, r, Sj, crossMotion(Sj, vn - 2.0 * vp), Vec3d::Zero(),
                      &out.dJdot_qdot_dqd(0, j));
  }
}

// small dense kernels on the fixed-capacity types (column-major): Eigen's products of
// dynamic-size blocks this small spend most of their time choosing a kernel. Each entry is its
// own dot product in a register: accumulating a column in memory instead chains every step
// through a store and a load

/// C = A B
template <class MA, class MB, class MC>
void mul(const MA& A, const MB& B, MC& C) {
  const Eigen::Index r = A.rows(), k = A.cols(), c = B.cols();
  C.resize(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) {
      double s = 0.0;
      for (Eigen::Index l = 0; l < k; ++l) s += A(i, l) * B(l, j);
      C(i, j) = s;
    }
}
/// y = A x (y has A.rows() entries at y[0], y[1], ...)
template <class MA>
void mulVec(const MA& A, const double* x, double* y) {
  const Eigen::Index r = A.rows(), k = A.cols();
  for (Eigen::Index i = 0; i < r; ++i) {
    double s = 0.0;
    for (Eigen::Index l = 0; l < k; ++l) s += A(i, l) * x[l];
    y[i] = s;
  }
}
/// A.col(i) . x
template <class MA>
double colDot(const MA& A, Eigen::Index i, const double* x) {
  const double* ai = &A(0, i);
  double s = 0.0;
  for (Eigen::Index l = 0; l < A.rows(); ++l) s += ai[l] * x[l];
  return s;
}

/// B = L L^T (B symmetric positive definite, computeAgentTerms factorized it too)
void cholesky(const MatJJ<double>& B, MatJJ<double>& L) {
  const Eigen::Index n = B.rows();
  L.setZero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    double s = B(j, j);
    for (Eigen::Index k = 0; k < j; ++k) s -= L(j, k) * L(j, k);
    L(j, j) = std::sqrt(s);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double t = B(i, j);
      for (Eigen::Index k = 0; k < j; ++k) t -= L(i, k) * L(j, k);
      L(i, j) = t / L(j, j);
    }
  }
}
/// x = (L L^T)^-1 b
void choleskySolve(const MatJJ<double>& L, const VecJ<double>& b, VecJ<double>& x) {
  const Eigen::Index n = L.rows();
  x = b;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < i; ++k) x(i) -= L(i, k) * x(k);
    x(i) /= L(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    for (Eigen::Index k = i + 1; k < n; ++k) x(i) -= L(k, i) * x(k);
    x(i) /= L(i, i);
  }
}

/// column j of d(C_i v_i)/dq or d g_i/dq: dM u + P y - Jbar^T (dB y - dx) - extra
void taskVectorDerivative(const AgentTermsDerivatives::Work& w, const MatTT<double>& dM,
                          const MatJJ<double>& dB, const VecT<double>& u, const VecJ<double>& y,
                          const double* dx, const double* extra, VecJ<double>& t, double* out) {
  const Eigen::Index n = dB.rows(), m = dM.rows();
  mulVec(dB, y.data(), t.data());
  for (Eigen::Index l = 0; l < n; ++l) t(l) -= dx[l];
  for (Eigen::Index r = 0; r < m; ++r) {
    double s = -colDot(w.G, r, t.data()) - (extra != nullptr ? extra[r] : 0.0);
    for (Eigen::Index l = 0; l < m; ++l) s += dM(r, l) * u(l);
    for (Eigen::Index l = 0; l < n; ++l) s += w.P(r, l) * y(l);
    out[r] = s;
  }
}

/// the task-space terms of eq. (manipulator task space dynamics) by matrix calculus
/// (computeAgentTermsDerivatives' comment), with Jbar = B^-1 J^T M_i
void taskSpaceDerivatives(const RobotModel& model, const RobotData& d,
                          AgentTermsDerivatives::Work& w, AgentTermsDerivatives& out) {
  const int n = model.nq();
  const int m = model.m();
  const MatTT<double>& M = d.M;
  cholesky(d.B, w.L);
  choleskySolve(w.L, VecJ<double>(d.h - d.g_q), w.Binv_N);
  choleskySolve(w.L, d.g_q, w.Binv_g);
  mul(d.Binv_JT, M, w.G);
  const VecT<double> u = d.Binv_JT.transpose() * (d.h - d.g_q) - d.Jdot_qdot;
  const VecT<double> ug = d.Binv_JT.transpose() * d.g_q;
  w.t.resize(n);
  VecJ<double> dN(n);
  for (int j = 0; j < n; ++j) {
    const auto js = static_cast<std::size_t>(j);
    const MatJJ<double>& dB = out.dB_dq[js];
    mul(M, out.dJ_dq[js], w.P);
    mul(w.P, w.G, w.K);
    mul(dB, w.G, w.H);
    MatTT<double>& dM = out.dM_dq[js];
    dM.resize(m, m);
    for (int c = 0; c < m; ++c)
      for (int r = 0; r < m; ++r) dM(r, c) = colDot(w.G, r, &w.H(0, c)) - w.K(r, c) - w.K(c, r);
    for (int l = 0; l < n; ++l) dN(l) = out.dh_dq(l, j) - out.dg_q_dq(l, j);
    VecT<double> Mdjd(m);
    mulVec(M, &out.dJdot_qdot_dq(0, j), Mdjd.data());
    taskVectorDerivative(w, dM, dB, u, w.Binv_N, dN.data(), Mdjd.data(), w.t, &out.dCv_dq(0, j));
    taskVectorDerivative(w, dM, dB, ug, w.Binv_g, &out.dg_q_dq(0, j), nullptr, w.t,
                         &out.dg_dq(0, j));
    // qd: d(C_i v_i)/dqd_j = Jbar^T dh/dqd_j - M d(Jdot qd)/dqd_j
    mulVec(M, &out.dJdot_qdot_dqd(0, j), Mdjd.data());
    for (int r = 0; r < m; ++r) out.dCv_dqd(r, j) = colDot(w.G, r, &out.dh_dqd(0, j)) - Mdjd(r);
  }
}

/// d(B^-1 J^T)/dq_j = B^-1 (dJ_j^T - dB_j B^-1 J^T), column by column (after
/// taskSpaceDerivatives factorized B into w.L)
void binvJtDerivatives(const RobotModel& model, const RobotData& d, AgentTermsDerivatives::Work& w,
                       AgentTermsDerivatives& out) {
  const int n = model.nq();
  const int m = model.m();
  VecJ<double> x(n);
  for (int j = 0; j < n; ++j) {
    const auto js = static_cast<std::size_t>(j);
    const MatJJ<double>& dB = out.dB_dq[js];
    const MatTJ<double>& dJ = out.dJ_dq[js];
    MatJT<double>& dX = out.dBinv_JT_dq[js];
    dX.resize(n, m);
    for (int c = 0; c < m; ++c) {
      mulVec(dB, &d.Binv_JT(0, c), w.t.data());
      for (int l = 0; l < n; ++l) w.t(l) = dJ(c, l) - w.t(l);
      choleskySolve(w.L, w.t, x);
      dX.col(c) = x;
    }
  }
}

}  // namespace

void AgentTermsDerivatives::resize(int n, int m) {
  dg_q_dq.setZero(n, n);
  dh_dq.setZero(n, n);
  dh_dqd.setZero(n, n);
  for (int j = 0; j < kMaxJoints; ++j) {
    const auto js = static_cast<std::size_t>(j);
    dB_dq[js].setZero(n, n);
    dJ_dq[js].setZero(m, n);
    dM_dq[js].setZero(m, m);
    dBinv_JT_dq[js].setZero(n, m);
  }
  dJdot_qdot_dq.setZero(m, n);
  dJdot_qdot_dqd.setZero(m, n);
  dCv_dq.setZero(m, n);
  dCv_dqd.setZero(m, n);
  dg_dq.setZero(m, n);
  w.Binv_N.setZero(n);
  w.Binv_g.setZero(n);
  w.L.setZero(n, n);
  w.G.setZero(n, m);
  w.P.setZero(m, n);
  w.K.setZero(m, m);
  w.H.setZero(n, m);
  w.t.setZero(n);
}

void computeAgentTermsDerivatives(const RobotModel& model, const RobotData& d,
                                  const VecJ<double>& /*q*/, const VecJ<double>& qd,
                                  AgentTermsDerivatives& out) {
  AgentTermsDerivatives::Work& w = out.w;
  spatialGeometry(model, d, w);
  spatialRnea(model, qd, w);
  rneaDerivativesQ(model, w, out);
  rneaDerivativesQd(model, w, out);
  massMatrixDerivatives(model, w, out);
  jacobianDerivatives(model, d, w, out);
  jdotQdotDerivatives(model, d, w, out);
  taskSpaceDerivatives(model, d, w, out);
  // only the null-space controller (n_i > m) reads B^-1 J^T: 2 n^3 m flops, about as much as
  // all the rest at n = m
  if (model.nq() > model.m()) binvJtDerivatives(model, d, w, out);
}

}  // namespace cotrans
