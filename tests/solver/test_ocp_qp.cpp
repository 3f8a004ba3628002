// The structure-exploiting QP solver (OcpQpIpm) against an independent dense reference and against
// the KKT conditions as the header states them, on random OCP-structured QPs: feasible,
// degenerate, infeasible and unbounded ones; plus heap allocations and iteration statistics.
//
// - Random QPs are built around a planted primal-dual point (linear costs from stationarity), so
//   their exact solution is known; the nondegenerate ones satisfy LICQ and strict
//   complementarity at it.
// - The dense reference is the same QP over w = (u_0, x_1, u_1, ..., x_N, u_N, slacks), solved
//   by Ipopt (IpoptSolver, exact Hessian), then refined on Ipopt's active set and certified by
//   the dense KKT conditions (refineOnActiveSet): Ipopt alone is good to about 1e-8 only.
// - The KKT checker (kktResiduals) takes the header's formulas: stationarity in x_1..N, u_0..N and
//   the slacks, dynamics, bounds and rows, signs of the multipliers, complementarity.
#include "cotrans/solver/ocp_qp.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "../alloc_counter.hpp"
#include "cotrans/solver/ipopt_solver.hpp"

namespace cotrans {

// status names in GoogleTest's messages (found by argument-dependent lookup, so not in the
// anonymous namespace)
static void PrintTo(OcpQpStatus s, std::ostream* os) {
  *os << toString(s);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-8;  // primal, objective (relative to 1 + |value|) and KKT residuals

std::size_t sz(int k) {
  return static_cast<std::size_t>(k);
}

// ---------------------------------------------------------------------------------------------
// random data

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int uniformInt(std::mt19937& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}
bool coin(std::mt19937& rng, double p) {
  return uniform(rng, 0.0, 1.0) < p;
}
Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937& rng, double scale = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = uniform(rng, -scale, scale);
  return m;
}
Eigen::VectorXd randomVector(int n, std::mt19937& rng, double scale = 1.0) {
  return randomMatrix(n, 1, rng, scale);
}

struct RandomQpOptions {
  int N_min = 1, N_max = 8;
  int nx_min = 1, nx_max = 6;
  int nu_min = 0, nu_max = 4;
  int ng_min = 0, ng_max = 4;
  double p_stage_N_inputs = 0.5;  ///< nu_N in 1..2 instead of 0
  double p_absent = 0.3;          ///< a bound side is infinite
  double p_active = 0.35;         ///< a present bound side is active at the planted point
  double p_equality = 0.15;       ///< a general row is an equality lg = ug
  double p_soft = 0.3;            ///< a general row is soft
  double p_soft_violated = 0.4;   ///< a soft row needs a positive slack at the planted point
  double p_weak = 0.0;            ///< an active constraint gets a zero multiplier
  /// draw again until the active constraints at the planted point have linearly independent
  /// gradients (LICQ): with p_weak = 0 the QP is then nondegenerate (LICQ, strict
  /// complementarity, strictly convex), its multipliers unique. Without it, a bound active on a
  /// state that the dynamics fix (nu = 0 upstream) or an active row at stage 0 without inputs
  /// makes the multiplier set unbounded.
  bool require_licq = true;
  /// A with zero trailing rows and columns, and rows of [C D] with zeros outside a random span
  /// of each (the carried inputs and path rows of the OCPs; the factorization exploits it)
  bool sparse = false;
};

// zeros outside a random span [lo, hi) of each row of X (possibly empty)
void sparsifyRows(Eigen::MatrixXd& X, std::mt19937& rng) {
  for (Eigen::Index r = 0; r < X.rows(); ++r) {
    const int n = static_cast<int>(X.cols());
    const int lo = uniformInt(rng, 0, n), hi = uniformInt(rng, lo, n);
    for (int c = 0; c < n; ++c)
      if (c < lo || c >= hi) X(r, c) = 0.0;
  }
}

OcpQpDims randomDims(std::mt19937& rng, const RandomQpOptions& o) {
  OcpQpDims d;
  d.N = uniformInt(rng, o.N_min, o.N_max);
  d.nx.resize(sz(d.N + 1));
  d.nu.resize(sz(d.N + 1));
  d.ng.resize(sz(d.N + 1));
  for (std::size_t k = 0; k <= sz(d.N); ++k) {
    d.nx[k] = uniformInt(rng, o.nx_min, o.nx_max);
    d.nu[k] = uniformInt(rng, o.nu_min, o.nu_max);
    d.ng[k] = uniformInt(rng, o.ng_min, o.ng_max);
  }
  d.nu[sz(d.N)] = coin(rng, o.p_stage_N_inputs) ? uniformInt(rng, 1, 2) : 0;
  return d;
}

// every member of a QP and of a solution sized as the header documents (independent of the
// solver's constructors, which OcpQp.ConstructorsSizeEveryMember checks)
OcpQp sizedQp(const OcpQpDims& d) {
  OcpQp qp;
  qp.dims = d;
  const std::size_t n = sz(d.N + 1);
  qp.x0 = Eigen::VectorXd::Zero(d.nx[0]);
  qp.A.resize(n - 1);
  qp.B.resize(n - 1);
  qp.b.resize(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    qp.A[k] = Eigen::MatrixXd::Zero(d.nx[k + 1], d.nx[k]);
    qp.B[k] = Eigen::MatrixXd::Zero(d.nx[k + 1], d.nu[k]);
    qp.b[k] = Eigen::VectorXd::Zero(d.nx[k + 1]);
  }
  for (auto* v : {&qp.Q, &qp.S, &qp.R, &qp.C, &qp.D}) v->resize(n);
  for (auto* v : {&qp.q, &qp.r, &qp.lbx, &qp.ubx, &qp.lbu, &qp.ubu, &qp.lg, &qp.ug, &qp.soft})
    v->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int nx = d.nx[k], nu = d.nu[k], ng = d.ng[k];
    qp.Q[k] = Eigen::MatrixXd::Zero(nx, nx);
    qp.S[k] = Eigen::MatrixXd::Zero(nu, nx);
    qp.R[k] = Eigen::MatrixXd::Zero(nu, nu);
    qp.q[k] = Eigen::VectorXd::Zero(nx);
    qp.r[k] = Eigen::VectorXd::Zero(nu);
    qp.lbx[k] = Eigen::VectorXd::Constant(nx, -kInf);
    qp.ubx[k] = Eigen::VectorXd::Constant(nx, kInf);
    qp.lbu[k] = Eigen::VectorXd::Constant(nu, -kInf);
    qp.ubu[k] = Eigen::VectorXd::Constant(nu, kInf);
    qp.C[k] = Eigen::MatrixXd::Zero(ng, nx);
    qp.D[k] = Eigen::MatrixXd::Zero(ng, nu);
    qp.lg[k] = Eigen::VectorXd::Constant(ng, -kInf);
    qp.ug[k] = Eigen::VectorXd::Constant(ng, kInf);
    qp.soft[k] = Eigen::VectorXd::Zero(ng);
  }
  return qp;
}

OcpQpSolution sizedSolution(const OcpQpDims& d) {
  OcpQpSolution s;
  const std::size_t n = sz(d.N + 1);
  for (auto* v : {&s.x, &s.u, &s.pi, &s.lam_lbx, &s.lam_ubx, &s.lam_lbu, &s.lam_ubu, &s.lam_lg,
                  &s.lam_ug, &s.s_lg, &s.s_ug})
    v->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    s.x[k] = s.pi[k] = s.lam_lbx[k] = s.lam_ubx[k] = Eigen::VectorXd::Zero(d.nx[k]);
    s.u[k] = s.lam_lbu[k] = s.lam_ubu[k] = Eigen::VectorXd::Zero(d.nu[k]);
    s.lam_lg[k] = s.lam_ug[k] = s.s_lg[k] = s.s_ug[k] = Eigen::VectorXd::Zero(d.ng[k]);
  }
  return s;
}

/// A QP with a known optimal primal-dual point `sol`.
struct PlantedQp {
  OcpQp qp;
  OcpQpSolution sol;
};

// one side pair of a bound around the planted value v: absent, inactive (margin) or active
// (multiplier > 0, or = 0 with probability p_weak)
void plantBound(std::mt19937& rng, const RandomQpOptions& o, double v, double& lb, double& ub,
                double& lam_lb, double& lam_ub) {
  lb = -kInf;
  ub = kInf;
  lam_lb = lam_ub = 0.0;
  const bool has_lb = !coin(rng, o.p_absent), has_ub = !coin(rng, o.p_absent);
  // at most one side active: both sides active is an equality, planted in the general rows
  const int active = coin(rng, o.p_active) ? (coin(rng, 0.5) ? 1 : 2) : 0;
  const auto multiplier = [&] { return coin(rng, o.p_weak) ? 0.0 : uniform(rng, 0.2, 2.0); };
  if (has_lb) {
    lb = v - (active == 1 ? 0.0 : uniform(rng, 0.1, 1.0));
    if (active == 1) lam_lb = multiplier();
  }
  if (has_ub) {
    ub = v + (active == 2 ? 0.0 : uniform(rng, 0.1, 1.0));
    if (active == 2) lam_ub = multiplier();
  }
}

// general row i of stage k around its planted value g: hard or soft, inequality or equality,
// sides absent, inactive, active or (soft rows) violated with slack s and multiplier rho
void plantRow(std::mt19937& rng, const RandomQpOptions& o, PlantedQp& p, std::size_t k,
              Eigen::Index i, double g) {
  OcpQp& qp = p.qp;
  OcpQpSolution& s = p.sol;
  const bool soft = coin(rng, o.p_soft);
  const double rho = soft ? uniform(rng, 3.0, 10.0) : 0.0;  // above every planted multiplier
  qp.soft[k](i) = rho;
  s.lam_lg[k](i) = s.lam_ug[k](i) = s.s_lg[k](i) = s.s_ug[k](i) = 0.0;
  if (soft && coin(rng, o.p_soft_violated)) {
    const double viol = uniform(rng, 0.1, 1.0);
    const bool equality = coin(rng, o.p_equality / (o.p_equality + 0.5));
    if (coin(rng, 0.5)) {  // lg above g: s_lg = lg - g, lam_lg = rho
      qp.lg[k](i) = g + viol;
      qp.ug[k](i) = equality ? g + viol : (coin(rng, 0.5) ? kInf : g + viol + 0.5);
      s.s_lg[k](i) = viol;
      s.lam_lg[k](i) = rho;
    } else {  // ug below g
      qp.ug[k](i) = g - viol;
      qp.lg[k](i) = equality ? g - viol : (coin(rng, 0.5) ? -kInf : g - viol - 0.5);
      s.s_ug[k](i) = viol;
      s.lam_ug[k](i) = rho;
    }
    return;
  }
  if (coin(rng, o.p_equality)) {
    qp.lg[k](i) = qp.ug[k](i) = g;
    const double net = coin(rng, o.p_weak) ? 0.0 : uniform(rng, -2.0, 2.0);
    s.lam_ug[k](i) = std::max(net, 0.0);
    s.lam_lg[k](i) = std::max(-net, 0.0);
    return;
  }
  plantBound(rng, o, g, qp.lg[k](i), qp.ug[k](i), s.lam_lg[k](i), s.lam_ug[k](i));
}

/// Random dims (or the given ones), dynamics, PD stage Hessians, a trajectory from random inputs
/// and constraints around it, and multipliers; q and r are left for plantCosts.
PlantedQp plantStructure(const OcpQpDims& d, std::mt19937& rng, const RandomQpOptions& o) {
  PlantedQp p{sizedQp(d), sizedSolution(d)};
  OcpQp& qp = p.qp;
  OcpQpSolution& s = p.sol;
  const std::size_t N = sz(d.N);
  qp.x0 = randomVector(d.nx[0], rng, 1.0);
  s.x[0] = qp.x0;
  for (std::size_t k = 0; k <= N; ++k) {
    s.u[k] = randomVector(d.nu[k], rng, 1.0);
    if (k < N) {
      Eigen::MatrixXd A = randomMatrix(d.nx[k + 1], d.nx[k], rng);
      const double norm = A.jacobiSvd().singularValues()(0);
      if (norm > 0.95) A *= 0.95 / norm;  // stable-ish
      if (o.sparse) {
        const int rows = uniformInt(rng, 0, static_cast<int>(A.rows()));
        const int cols = uniformInt(rng, 0, static_cast<int>(A.cols()));
        A.bottomRows(A.rows() - rows).setZero();
        A.rightCols(A.cols() - cols).setZero();
      }
      qp.A[k] = A;
      qp.B[k] = randomMatrix(d.nx[k + 1], d.nu[k], rng);
      qp.b[k] = randomVector(d.nx[k + 1], rng, 0.3);
      s.x[k + 1] = qp.A[k] * s.x[k] + qp.B[k] * s.u[k] + qp.b[k];
      s.pi[k + 1] = randomVector(d.nx[k + 1], rng, 1.0);
    }
    const int nx = d.nx[k], nu = d.nu[k], n = nx + nu;
    const Eigen::MatrixXd G = randomMatrix(n, n, rng);
    const Eigen::MatrixXd M = G * G.transpose() / n + 0.2 * Eigen::MatrixXd::Identity(n, n);
    qp.Q[k] = M.topLeftCorner(nx, nx);
    qp.S[k] = M.bottomLeftCorner(nu, nx);
    qp.R[k] = M.bottomRightCorner(nu, nu);
    qp.q[k] = randomVector(nx, rng);  // overwritten by plantCosts for k >= 1
    if (k == 0) {
      // ignored (x_0 is fixed): sometimes absent, sometimes contradicting x0
      for (int i = 0; i < nx; ++i) {
        const int kind = uniformInt(rng, 0, 2);
        qp.lbx[0](i) = kind == 0 ? -kInf : qp.x0(i) + (kind == 1 ? 0.5 : -0.5);
        qp.ubx[0](i) = kind == 0 ? kInf : qp.lbx[0](i) - (kind == 1 ? 0.3 : -1.0);
      }
    } else {
      for (int i = 0; i < nx; ++i)
        plantBound(rng, o, s.x[k](i), qp.lbx[k](i), qp.ubx[k](i), s.lam_lbx[k](i), s.lam_ubx[k](i));
    }
    for (int i = 0; i < nu; ++i)
      plantBound(rng, o, s.u[k](i), qp.lbu[k](i), qp.ubu[k](i), s.lam_lbu[k](i), s.lam_ubu[k](i));
    qp.C[k] = randomMatrix(d.ng[k], nx, rng);
    qp.D[k] = randomMatrix(d.ng[k], nu, rng);
    if (o.sparse) {
      sparsifyRows(qp.C[k], rng);
      sparsifyRows(qp.D[k], rng);
    }
    const Eigen::VectorXd g = qp.C[k] * s.x[k] + qp.D[k] * s.u[k];
    for (int i = 0; i < d.ng[k]; ++i) plantRow(rng, o, p, k, i, g(i));
  }
  return p;
}

/// q_k (k >= 1) and r_k from the stationarity conditions at the planted point: the planted point
/// is then a KKT point, and the optimum if the QP is convex.
void plantCosts(PlantedQp& p) {
  OcpQp& qp = p.qp;
  const OcpQpSolution& s = p.sol;
  const std::size_t N = sz(qp.dims.N);
  for (std::size_t k = 0; k <= N; ++k) {
    const Eigen::VectorXd lam_g = s.lam_ug[k] - s.lam_lg[k];
    Eigen::VectorXd gu = qp.R[k] * s.u[k] + qp.S[k] * s.x[k] + qp.D[k].transpose() * lam_g +
                         s.lam_ubu[k] - s.lam_lbu[k];
    if (k < N) gu += qp.B[k].transpose() * s.pi[k + 1];
    qp.r[k] = -gu;
    if (k == 0) continue;
    Eigen::VectorXd gx = qp.Q[k] * s.x[k] + qp.S[k].transpose() * s.u[k] - s.pi[k] +
                         qp.C[k].transpose() * lam_g + s.lam_ubx[k] - s.lam_lbx[k];
    if (k < N) gx += qp.A[k].transpose() * s.pi[k + 1];
    qp.q[k] = -gx;
  }
}

bool activeRowsIndependent(const OcpQp& qp, const OcpQpSolution& s);

/// A planted QP of the given dimensions (drawn again until LICQ holds if o.require_licq).
PlantedQp plantedQp(const OcpQpDims& d, std::mt19937& rng, const RandomQpOptions& o) {
  for (;;) {
    PlantedQp p = plantStructure(d, rng, o);
    plantCosts(p);
    if (!o.require_licq || activeRowsIndependent(p.qp, p.sol)) return p;
  }
}

PlantedQp randomPlantedQp(std::mt19937& rng, const RandomQpOptions& o = {}) {
  for (;;) {
    PlantedQp p = plantStructure(randomDims(rng, o), rng, o);
    plantCosts(p);
    if (!o.require_licq || activeRowsIndependent(p.qp, p.sol)) return p;
  }
}

// ---------------------------------------------------------------------------------------------
// objective and KKT conditions, straight from the header

double objective(const OcpQp& qp, const OcpQpSolution& s) {
  double f = 0.0;
  for (std::size_t k = 0; k <= sz(qp.dims.N); ++k) {
    const Eigen::VectorXd& x = k == 0 ? qp.x0 : s.x[k];
    f += 0.5 * x.dot(qp.Q[k] * x) + s.u[k].dot(qp.S[k] * x) + 0.5 * s.u[k].dot(qp.R[k] * s.u[k]) +
         qp.q[k].dot(x) + qp.r[k].dot(s.u[k]);
    for (int i = 0; i < qp.dims.ng[k]; ++i)
      if (qp.soft[k](i) > 0.0) f += qp.soft[k](i) * (s.s_lg[k](i) + s.s_ug[k](i));
  }
  return f;
}

struct KktResiduals {
  double stationarity = 0.0;     ///< Lagrangian gradient w.r.t. x_1..N, u_0..N and the slacks
  double equality = 0.0;         ///< dynamics and x_0 = x0
  double inequality = 0.0;       ///< bound, row and slack-sign violations
  double dual = 0.0;             ///< negative multipliers, multipliers of absent constraints
  double complementarity = 0.0;  ///< max |multiplier * gap|
  std::string where;             ///< the largest entry of each kind
  double max() const {
    return std::max({stationarity, equality, inequality, dual, complementarity});
  }
};

::testing::AssertionResult sizesMatch(const OcpQpDims& d, const OcpQpSolution& s) {
  const std::size_t n = sz(d.N + 1);
  const auto vecs = {&s.x,       &s.u,      &s.pi,     &s.lam_lbx, &s.lam_ubx, &s.lam_lbu,
                     &s.lam_ubu, &s.lam_lg, &s.lam_ug, &s.s_lg,    &s.s_ug};
  for (const auto* v : vecs)
    if (v->size() != n) return ::testing::AssertionFailure() << "solution vector of wrong length";
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Index nx = d.nx[k], nu = d.nu[k], ng = d.ng[k];
    if (s.x[k].size() != nx || s.u[k].size() != nu || s.lam_lbu[k].size() != nu ||
        s.lam_ubu[k].size() != nu || s.lam_lg[k].size() != ng || s.lam_ug[k].size() != ng ||
        s.s_lg[k].size() != ng || s.s_ug[k].size() != ng ||
        (k > 0 && (s.pi[k].size() != nx || s.lam_lbx[k].size() != nx || s.lam_ubx[k].size() != nx)))
      return ::testing::AssertionFailure() << "solution stage " << k << " sized wrongly";
  }
  return ::testing::AssertionSuccess();
}

KktResiduals kktResiduals(const OcpQp& qp, const OcpQpSolution& s) {
  KktResiduals res;
  std::ostringstream where;
  const auto note = [&where](double& field, double value, const char* what, std::size_t k,
                             Eigen::Index i) {
    if (!(value <= field)) {  // NaN counts as a violation
      field = std::isnan(value) ? kInf : value;
      where << " " << what << "[" << k << "](" << i << ")=" << value;
    }
  };
  // one-sided constraint "gap >= 0" with multiplier lam: feasibility, sign, complementarity;
  // an infinite bound is an absent constraint whose multiplier must be zero
  const auto side = [&](double bound, double gap, double lam, const char* what, std::size_t k,
                        Eigen::Index i) {
    if (!std::isfinite(bound)) {
      note(res.dual, std::abs(lam), what, k, i);
      return;
    }
    note(res.inequality, -gap, what, k, i);
    note(res.dual, -lam, what, k, i);
    note(res.complementarity, std::abs(lam * gap), what, k, i);
  };
  const std::size_t N = sz(qp.dims.N);
  note(res.equality, (s.x[0] - qp.x0).lpNorm<Eigen::Infinity>(), "x0", 0, 0);
  for (std::size_t k = 0; k <= N; ++k) {
    const Eigen::VectorXd& x = s.x[k];
    const Eigen::VectorXd& u = s.u[k];
    if (k < N) {
      const Eigen::VectorXd e = qp.A[k] * x + qp.B[k] * u + qp.b[k] - s.x[k + 1];
      note(res.equality, e.lpNorm<Eigen::Infinity>(), "dynamics", k, 0);
    }
    const Eigen::VectorXd lam_g = s.lam_ug[k] - s.lam_lg[k];
    Eigen::VectorXd gu = qp.R[k] * u + qp.S[k] * x + qp.r[k] + qp.D[k].transpose() * lam_g +
                         s.lam_ubu[k] - s.lam_lbu[k];
    if (k < N) gu += qp.B[k].transpose() * s.pi[k + 1];
    note(res.stationarity, gu.lpNorm<Eigen::Infinity>(), "grad_u", k, 0);
    if (k > 0) {
      Eigen::VectorXd gx = qp.Q[k] * x + qp.S[k].transpose() * u + qp.q[k] - s.pi[k] +
                           qp.C[k].transpose() * lam_g + s.lam_ubx[k] - s.lam_lbx[k];
      if (k < N) gx += qp.A[k].transpose() * s.pi[k + 1];
      note(res.stationarity, gx.lpNorm<Eigen::Infinity>(), "grad_x", k, 0);
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        side(qp.lbx[k](i), x(i) - qp.lbx[k](i), s.lam_lbx[k](i), "lbx", k, i);
        side(qp.ubx[k](i), qp.ubx[k](i) - x(i), s.lam_ubx[k](i), "ubx", k, i);
      }
    }
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      side(qp.lbu[k](i), u(i) - qp.lbu[k](i), s.lam_lbu[k](i), "lbu", k, i);
      side(qp.ubu[k](i), qp.ubu[k](i) - u(i), s.lam_ubu[k](i), "ubu", k, i);
    }
    const Eigen::VectorXd g = qp.C[k] * x + qp.D[k] * u;
    for (Eigen::Index i = 0; i < g.size(); ++i) {
      const double rho = qp.soft[k](i), sl = s.s_lg[k](i), su = s.s_ug[k](i);
      side(qp.lg[k](i), g(i) - qp.lg[k](i) + sl, s.lam_lg[k](i), "lg", k, i);
      side(qp.ug[k](i), qp.ug[k](i) + su - g(i), s.lam_ug[k](i), "ug", k, i);
      if (rho > 0.0) {
        // slack s >= 0 with multiplier rho - lam (the slack's stationarity eliminated it)
        for (const auto& [slack, lam, what] :
             {std::tuple{sl, s.lam_lg[k](i), "s_lg"}, std::tuple{su, s.lam_ug[k](i), "s_ug"}}) {
          note(res.inequality, -slack, what, k, i);
          note(res.dual, lam - rho, what, k, i);
          note(res.complementarity, std::abs((rho - lam) * slack), what, k, i);
        }
      } else {
        note(res.inequality, std::max(std::abs(sl), std::abs(su)), "hard_row_slack", k, i);
      }
    }
  }
  res.where = where.str();
  return res;
}

// ---------------------------------------------------------------------------------------------
// the dense reference: variables w = (u_0, x_1, u_1, ..., x_N, u_N, soft-row slacks)

struct DenseQp {
  std::vector<int> ix, iu;           ///< offsets of x_k (k >= 1) and u_k in w
  std::vector<std::vector<int>> is;  ///< offset of slack pair (s_lg, s_ug) of row i, -1 if hard
  int n = 0;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double c = 0.0;
  Eigen::VectorXd w_lo, w_hi;
  Eigen::MatrixXd J;  ///< dynamics rows, then general rows (soft ones split per side)
  Eigen::VectorXd j_lo, j_hi;
};

DenseQp denseQp(const OcpQp& qp) {
  DenseQp d;
  const OcpQpDims& dm = qp.dims;
  const std::size_t N = sz(dm.N);
  d.ix.assign(N + 1, -1);
  d.iu.assign(N + 1, -1);
  d.is.resize(N + 1);
  int rows = 0;
  for (std::size_t k = 0; k <= N; ++k) {
    if (k > 0) {
      d.ix[k] = d.n;
      d.n += dm.nx[k];
      rows += dm.nx[k];
    }
    d.iu[k] = d.n;
    d.n += dm.nu[k];
  }
  for (std::size_t k = 0; k <= N; ++k) {
    d.is[k].assign(sz(dm.ng[k]), -1);
    for (int i = 0; i < dm.ng[k]; ++i) {
      rows += qp.soft[k](i) > 0.0 ? 2 : 1;
      if (qp.soft[k](i) > 0.0) {
        d.is[k][sz(i)] = d.n;
        d.n += 2;
      }
    }
  }
  d.H = Eigen::MatrixXd::Zero(d.n, d.n);
  d.g = Eigen::VectorXd::Zero(d.n);
  d.w_lo = Eigen::VectorXd::Constant(d.n, -kInf);
  d.w_hi = Eigen::VectorXd::Constant(d.n, kInf);
  d.J = Eigen::MatrixXd::Zero(rows, d.n);
  d.j_lo.resize(rows);
  d.j_hi.resize(rows);
  int row = 0;
  for (std::size_t k = 0; k <= N; ++k) {
    const int nx = dm.nx[k], nu = dm.nu[k], ox = d.ix[k], ou = d.iu[k];
    const Eigen::VectorXd& x0 = qp.x0;
    d.H.block(ou, ou, nu, nu) = qp.R[k];
    d.g.segment(ou, nu) = qp.r[k];
    d.w_lo.segment(ou, nu) = qp.lbu[k];
    d.w_hi.segment(ou, nu) = qp.ubu[k];
    if (k == 0) {  // x_0 = x0 is a constant
      d.g.segment(ou, nu) += qp.S[0] * x0;
      d.c = 0.5 * x0.dot(qp.Q[0] * x0) + qp.q[0].dot(x0);
    } else {
      d.H.block(ox, ox, nx, nx) = qp.Q[k];
      d.H.block(ou, ox, nu, nx) = qp.S[k];
      d.H.block(ox, ou, nx, nu) = qp.S[k].transpose();
      d.g.segment(ox, nx) = qp.q[k];
      d.w_lo.segment(ox, nx) = qp.lbx[k];
      d.w_hi.segment(ox, nx) = qp.ubx[k];
    }
    if (k < N) {  // x_{k+1} - A x_k - B u_k = b_k (+ A x0 at k = 0)
      const int n1 = dm.nx[k + 1];
      d.J.block(row, d.ix[k + 1], n1, n1) = Eigen::MatrixXd::Identity(n1, n1);
      d.J.block(row, ou, n1, nu) = -qp.B[k];
      Eigen::VectorXd rhs = qp.b[k];
      if (k == 0)
        rhs += qp.A[0] * x0;
      else
        d.J.block(row, ox, n1, nx) = -qp.A[k];
      d.j_lo.segment(row, n1) = rhs;
      d.j_hi.segment(row, n1) = rhs;
      row += n1;
    }
    for (int i = 0; i < dm.ng[k]; ++i) {
      const double shift = k == 0 ? qp.C[0].row(i).dot(x0) : 0.0;
      // (a block of a matrix without columns, D at the terminal node, is not taken: Eigen would
      // offset its null data pointer, undefined behaviour that UBSan reports)
      const auto coefficients = [&](int r) {
        if (k > 0 && nx > 0) d.J.block(r, ox, 1, nx) = qp.C[k].row(i);
        if (nu > 0) d.J.block(r, ou, 1, nu) = qp.D[k].row(i);
      };
      const double lo = qp.lg[k](i) - shift, hi = qp.ug[k](i) - shift;
      const int os = d.is[k][sz(i)];
      if (os < 0) {
        coefficients(row);
        d.j_lo(row) = lo;
        d.j_hi(row) = hi;
        ++row;
      } else {  // C x + D u + s_lg >= lg,  C x + D u - s_ug <= ug,  s >= 0
        const double rho = qp.soft[k](i);
        d.g(os) = d.g(os + 1) = rho;
        d.w_lo(os) = d.w_lo(os + 1) = 0.0;
        coefficients(row);
        d.J(row, os) = 1.0;
        d.j_lo(row) = lo;
        d.j_hi(row) = kInf;
        coefficients(row + 1);
        d.J(row + 1, os + 1) = -1.0;
        d.j_lo(row + 1) = -kInf;
        d.j_hi(row + 1) = hi;
        row += 2;
      }
    }
  }
  return d;
}

/// w of a primal point (x, u, slacks).
Eigen::VectorXd denseVector(const DenseQp& d, const OcpQp& qp, const OcpQpSolution& s) {
  Eigen::VectorXd w(d.n);
  for (std::size_t k = 0; k <= sz(qp.dims.N); ++k) {
    if (k > 0) w.segment(d.ix[k], qp.dims.nx[k]) = s.x[k];
    w.segment(d.iu[k], qp.dims.nu[k]) = s.u[k];
    for (int i = 0; i < qp.dims.ng[k]; ++i)
      if (d.is[k][sz(i)] >= 0) {
        w(d.is[k][sz(i)]) = s.s_lg[k](i);
        w(d.is[k][sz(i)] + 1) = s.s_ug[k](i);
      }
  }
  return w;
}

/// LICQ at a primal point: the gradients of the dynamics, of the equalities and of the
/// inequalities at their bounds (in the dense variables) are linearly independent.
bool activeRowsIndependent(const OcpQp& qp, const OcpQpSolution& s) {
  const DenseQp d = denseQp(qp);
  const Eigen::VectorXd w = denseVector(d, qp, s);
  const Eigen::VectorXd jw = d.J * w;
  const auto at = [](double v, double b) {
    return std::isfinite(b) && std::abs(v - b) <= 1e-12 * (1.0 + std::abs(b));
  };
  std::vector<Eigen::RowVectorXd> rows;
  for (Eigen::Index j = 0; j < d.J.rows(); ++j)
    if (at(jw(j), d.j_lo(j)) || at(jw(j), d.j_hi(j))) rows.push_back(d.J.row(j));
  for (Eigen::Index i = 0; i < d.n; ++i)
    if (at(w(i), d.w_lo(i)) || at(w(i), d.w_hi(i)))
      rows.push_back(Eigen::RowVectorXd::Unit(d.n, i));
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  if (m == 0) return true;
  if (m > d.n) return false;
  Eigen::MatrixXd E(m, d.n);
  for (Eigen::Index r = 0; r < m; ++r) E.row(r) = rows[sz(static_cast<int>(r))];
  Eigen::FullPivLU<Eigen::MatrixXd> lu(E);
  lu.setThreshold(1e-9);
  return lu.rank() == m;
}

class DenseQpNlp final : public Nlp {
 public:
  explicit DenseQpNlp(const DenseQp& d) : d_(d) {
    for (Eigen::Index r = 0; r < d.J.rows(); ++r)
      for (Eigen::Index c = 0; c < d.J.cols(); ++c)
        if (d.J(r, c) != 0.0) {
          jr_.push_back(static_cast<int>(r));
          jc_.push_back(static_cast<int>(c));
        }
    for (Eigen::Index r = 0; r < d.H.rows(); ++r)
      for (Eigen::Index c = 0; c <= r; ++c)
        if (d.H(r, c) != 0.0) {
          hr_.push_back(static_cast<int>(r));
          hc_.push_back(static_cast<int>(c));
        }
  }
  int numVariables() const override { return d_.n; }
  int numConstraints() const override { return static_cast<int>(d_.J.rows()); }
  void bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override {
    w_lo = d_.w_lo;
    w_hi = d_.w_hi;
    g_lo = d_.j_lo;
    g_hi = d_.j_hi;
  }
  void jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows = jr_;
    cols = jc_;
  }
  double objective(const Eigen::VectorXd& w) override {
    return 0.5 * w.dot(d_.H * w) + d_.g.dot(w) + d_.c;
  }
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) override {
    grad = d_.H * w + d_.g;
  }
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override { g = d_.J * w; }
  void jacobianValues(const Eigen::VectorXd&, Eigen::VectorXd& values) override {
    values.resize(static_cast<Eigen::Index>(jr_.size()));
    for (std::size_t e = 0; e < jr_.size(); ++e)
      values(static_cast<Eigen::Index>(e)) = d_.J(jr_[e], jc_[e]);
  }
  bool hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows = hr_;
    cols = hc_;
    return true;
  }
  void hessianValues(const Eigen::VectorXd&, double objective_factor, const Eigen::VectorXd&,
                     Eigen::VectorXd& values) override {
    values.resize(static_cast<Eigen::Index>(hr_.size()));
    for (std::size_t e = 0; e < hr_.size(); ++e)
      values(static_cast<Eigen::Index>(e)) = objective_factor * d_.H(hr_[e], hc_[e]);
  }

 private:
  const DenseQp& d_;
  std::vector<int> jr_, jc_, hr_, hc_;
};

struct Reference {
  SolveStatus status = SolveStatus::kError;  ///< Ipopt's (solved or acceptable gives a candidate)
  bool certified = false;  ///< the refined point satisfies the dense KKT conditions
  int active_set_changes = 0;
  OcpQpSolution primal;  ///< x, u, s_lg, s_ug (multipliers not filled)
  double objective = 0.0;
};

/// Lawson-Hanson non-negative least squares: min |A x - b| subject to x >= 0.
Eigen::VectorXd nonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index p = A.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p);
  std::vector<char> passive(sz(static_cast<int>(p)), 0);
  const double tol =
      1e-13 * (1.0 + A.lpNorm<Eigen::Infinity>()) * (1.0 + b.lpNorm<Eigen::Infinity>());
  const auto solvePassive = [&]() {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < p; ++j)
      if (passive[sz(static_cast<int>(j))]) idx.push_back(j);
    Eigen::MatrixXd Ap(A.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t c = 0; c < idx.size(); ++c)
      Ap.col(static_cast<Eigen::Index>(c)) = A.col(idx[c]);
    const Eigen::VectorXd zp = Ap.completeOrthogonalDecomposition().solve(b);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(p);
    for (std::size_t c = 0; c < idx.size(); ++c) z(idx[c]) = zp(static_cast<Eigen::Index>(c));
    return z;
  };
  for (int outer = 0; outer < 3 * p + 10; ++outer) {
    const Eigen::VectorXd grad = A.transpose() * (b - A * x);
    Eigen::Index j_max = -1;
    for (Eigen::Index j = 0; j < p; ++j)
      if (!passive[sz(static_cast<int>(j))] && grad(j) > tol &&
          (j_max < 0 || grad(j) > grad(j_max)))
        j_max = j;
    if (j_max < 0) break;
    passive[sz(static_cast<int>(j_max))] = 1;
    for (int inner = 0; inner < p + 1; ++inner) {
      const Eigen::VectorXd z = solvePassive();
      double alpha = 1.0;
      for (Eigen::Index j = 0; j < p; ++j)
        if (passive[sz(static_cast<int>(j))] && z(j) <= 0.0)
          alpha = std::min(alpha, x(j) / (x(j) - z(j)));
      x += alpha * (z - x);
      if (alpha >= 1.0) break;
      for (Eigen::Index j = 0; j < p; ++j)
        if (passive[sz(static_cast<int>(j))] && x(j) <= 1e-15) {
          passive[sz(static_cast<int>(j))] = 0;
          x(j) = 0.0;
        }
    }
  }
  return x;
}

// Ipopt relaxes every bound by its bound_relax_factor (1e-8, which IpoptSolver does not expose)
// and stops at its tolerance, so its point is good to about 1e-8 only. The reference therefore
// takes Ipopt's active set, solves the QP with those constraints as equalities exactly (a
// rank-revealing solve of the KKT system, so duplicated and redundant rows are fine) and
// certifies the point by the dense KKT conditions: it is feasible, and multipliers of the right
// sign exist (non-negative least squares, since with dependent active rows the minimum-norm
// multipliers may have the wrong sign where others do not). A wrong guess of the active set is
// repaired by adding the most violated constraint or dropping the most negative multiplier.
bool refineOnActiveSet(const DenseQp& d, Eigen::VectorXd& w, int& changes) {
  // every constraint as rows a w >= lo (kind -1), a w <= hi (kind +1) or a w = b (kind 0)
  struct Row {
    Eigen::Index j;  ///< row of J, or -1 - variable index
    int kind;
    double b;
  };
  std::vector<Row> rows;
  const auto add = [&rows](Eigen::Index j, double lo, double hi) {
    if (lo == hi) {
      rows.push_back({j, 0, lo});
      return;
    }
    if (std::isfinite(lo)) rows.push_back({j, -1, lo});
    if (std::isfinite(hi)) rows.push_back({j, 1, hi});
  };
  for (Eigen::Index j = 0; j < d.J.rows(); ++j) add(j, d.j_lo(j), d.j_hi(j));
  for (Eigen::Index i = 0; i < d.n; ++i) add(-1 - i, d.w_lo(i), d.w_hi(i));
  const auto rowOf = [&d](const Row& r) {
    return r.j >= 0 ? Eigen::RowVectorXd(d.J.row(r.j))
                    : Eigen::RowVectorXd(Eigen::RowVectorXd::Unit(d.n, -1 - r.j));
  };
  const auto slack = [&](const Row& r, const Eigen::VectorXd& v) {  // >= 0 when satisfied
    const double aw = rowOf(r).dot(v);
    return r.kind < 0 ? aw - r.b : r.kind > 0 ? r.b - aw : -std::abs(aw - r.b);
  };
  std::vector<char> working(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    working[i] = rows[i].kind == 0 || slack(rows[i], w) <= 1e-6 * (1.0 + std::abs(rows[i].b));
  for (changes = 0; changes < 50; ++changes) {
    std::vector<std::size_t> act;
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (working[i]) act.push_back(i);
    const Eigen::Index m = static_cast<Eigen::Index>(act.size());
    Eigen::MatrixXd E(m, d.n);
    for (Eigen::Index e = 0; e < m; ++e) E.row(e) = rowOf(rows[act[sz(static_cast<int>(e))]]);
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(d.n + m, d.n + m);
    Eigen::VectorXd rhs(d.n + m);
    K.topLeftCorner(d.n, d.n) = d.H;
    K.topRightCorner(d.n, m) = E.transpose();
    K.bottomLeftCorner(m, d.n) = E;
    rhs.head(d.n) = -d.g;
    for (Eigen::Index e = 0; e < m; ++e) rhs(d.n + e) = rows[act[sz(static_cast<int>(e))]].b;
    // H w + g + E^T lambda = 0, E w = e (minimum-norm solution of a singular, consistent system)
    const Eigen::VectorXd z = K.completeOrthogonalDecomposition().solve(rhs);
    if (!((K * z - rhs).lpNorm<Eigen::Infinity>() <= 1e-9 * (1.0 + rhs.lpNorm<Eigen::Infinity>())))
      return false;  // the working set is contradictory
    const Eigen::VectorXd v = z.head(d.n);
    // the most violated constraint outside the working set
    double worst_violation = 0.0;
    std::size_t add_row = rows.size();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (working[i]) continue;
      const double viol = -slack(rows[i], v) / (1.0 + std::abs(rows[i].b));
      if (viol > 1e-11 && viol > worst_violation) {
        worst_violation = viol;
        add_row = i;
      }
    }
    if (add_row < rows.size()) {
      working[add_row] = 1;
      continue;
    }
    // H v + g = sum over the working set of mu_i (-+ a_i), mu >= 0 on inequalities
    Eigen::MatrixXd cols(d.n, 2 * m);
    for (Eigen::Index e = 0; e < m; ++e) {
      const int kind = rows[act[sz(static_cast<int>(e))]].kind;
      cols.col(2 * e) = (kind < 0 ? 1.0 : -1.0) * E.row(e).transpose();
      cols.col(2 * e + 1) =
          kind == 0 ? Eigen::VectorXd(E.row(e).transpose()) : Eigen::VectorXd::Zero(d.n);
    }
    const Eigen::VectorXd grad = d.H * v + d.g;
    const Eigen::VectorXd mu = nonNegativeLeastSquares(cols, grad);
    if ((cols * mu - grad).lpNorm<Eigen::Infinity>() <=
        1e-10 * (1.0 + d.g.lpNorm<Eigen::Infinity>())) {
      w = v;
      return true;
    }
    // drop the most negative (minimum-norm) multiplier
    double worst_multiplier = 0.0;
    std::size_t drop_row = rows.size();
    for (Eigen::Index e = 0; e < m; ++e) {
      const Row& r = rows[act[sz(static_cast<int>(e))]];
      const double mult = r.kind < 0 ? -z(d.n + e) : z(d.n + e);  // >= 0 for an inequality
      if (r.kind != 0 && mult < worst_multiplier) {
        worst_multiplier = mult;
        drop_row = act[sz(static_cast<int>(e))];
      }
    }
    if (drop_row == rows.size()) return false;
    working[drop_row] = 0;
  }
  return false;
}

Reference denseReference(const OcpQp& qp) {
  const DenseQp d = denseQp(qp);
  DenseQpNlp nlp(d);
  NlpSolverSettings settings;
  settings.tolerance = 1e-12;
  settings.constraint_tolerance = 1e-12;
  settings.max_iterations = 3000;
  settings.max_cpu_time_s = 60.0;
  settings.warm_start = false;
  IpoptSolver ipopt(settings);
  NlpPoint start;
  start.w = Eigen::VectorXd::Zero(d.n);
  NlpSolveResult r = ipopt.solve(nlp, start);
  Reference ref;
  ref.status = r.status;
  Eigen::VectorXd w = r.point.w;
  if (r.ok()) ref.certified = refineOnActiveSet(d, w, ref.active_set_changes);
  if (!ref.certified) {
    // with linearly dependent rows (duplicates) Ipopt may report success at a point that is not
    // optimal (its dual infeasibility is scaled by multipliers that diverge along the dependent
    // rows); restarted from that point with zero multipliers it gets there
    settings.warm_start = true;
    IpoptSolver restart(settings);
    start.w = r.point.w;
    start.lambda_g = Eigen::VectorXd::Zero(nlp.numConstraints());
    start.z_lo = start.z_hi = Eigen::VectorXd::Zero(d.n);
    r = restart.solve(nlp, start);
    ref.status = r.status;
    w = r.point.w;
    if (r.ok()) ref.certified = refineOnActiveSet(d, w, ref.active_set_changes);
  }
  ref.objective = nlp.objective(w);
  ref.primal = sizedSolution(qp.dims);
  OcpQpSolution& s = ref.primal;
  s.x[0] = qp.x0;
  for (std::size_t k = 0; k <= sz(qp.dims.N); ++k) {
    if (k > 0) s.x[k] = w.segment(d.ix[k], qp.dims.nx[k]);
    s.u[k] = w.segment(d.iu[k], qp.dims.nu[k]);
    for (int i = 0; i < qp.dims.ng[k]; ++i)
      if (d.is[k][sz(i)] >= 0) {
        s.s_lg[k](i) = w(d.is[k][sz(i)]);
        s.s_ug[k](i) = w(d.is[k][sz(i)] + 1);
      }
  }
  return ref;
}

// ---------------------------------------------------------------------------------------------
// comparisons

bool near(double a, double b, double tol) {
  return std::abs(a - b) <= tol * (1.0 + std::abs(b));
}

/// x_1..N, u_0..N and the slacks of a and b agree to tol relative to 1 + |b|.
::testing::AssertionResult primalNear(const OcpQp& qp, const OcpQpSolution& a,
                                      const OcpQpSolution& b, double tol) {
  for (std::size_t k = 0; k <= sz(qp.dims.N); ++k) {
    const auto check = [&](const Eigen::VectorXd& va, const Eigen::VectorXd& vb,
                           const char* what) -> ::testing::AssertionResult {
      if (va.size() != vb.size())
        return ::testing::AssertionFailure() << what << "[" << k << "] size mismatch";
      for (Eigen::Index i = 0; i < va.size(); ++i)
        if (!near(va(i), vb(i), tol))
          return ::testing::AssertionFailure()
                 << what << "[" << k << "](" << i << ") = " << va(i) << " vs " << vb(i)
                 << " (difference " << va(i) - vb(i) << ")";
      return ::testing::AssertionSuccess();
    };
    for (const auto& ok : {k > 0 ? check(a.x[k], b.x[k], "x") : ::testing::AssertionSuccess(),
                           check(a.u[k], b.u[k], "u"), check(a.s_lg[k], b.s_lg[k], "s_lg"),
                           check(a.s_ug[k], b.s_ug[k], "s_ug")})
      if (!ok) return ok;
  }
  return ::testing::AssertionSuccess();
}

std::string describe(const OcpQpDims& d) {
  std::ostringstream os;
  os << "N=" << d.N << " nx/nu/ng=";
  for (std::size_t k = 0; k <= sz(d.N); ++k)
    os << (k ? " " : "") << d.nx[k] << "/" << d.nu[k] << "/" << d.ng[k];
  return os.str();
}

std::string describe(const OcpQpResult& r) {
  std::ostringstream os;
  os << toString(r.status) << " after " << r.iterations << " iterations, objective " << r.objective
     << ", residuals " << r.res_stationarity << " " << r.res_equality << " " << r.res_inequality
     << " mu " << r.mu;
  return os.str();
}

struct Solved {
  OcpQpResult result;
  OcpQpSolution sol;
};

Solved solveQp(const OcpQp& qp, const OcpQpSettings& settings = {}) {
  OcpQpIpm solver(qp.dims, settings);
  Solved s{{}, OcpQpSolution(qp.dims)};
  s.result = solver.solve(qp, s.sol);
  EXPECT_GE(s.result.iterations, 0);
  EXPECT_LE(s.result.iterations, settings.max_iterations);
  return s;
}

/// The solver solves qp, meets the KKT conditions and its own tolerances, and agrees with the
/// dense reference in objective and (if `unique`) in the primal point.
void expectSolvedLikeReference(const OcpQp& qp, const Solved& s, const Reference& ref, bool unique,
                               const std::string& what, double primal_tol = kTol) {
  SCOPED_TRACE(what + " " + describe(qp.dims) + ": " + describe(s.result));
  ASSERT_TRUE(ref.certified) << "reference: no certified KKT point (Ipopt: " << toString(ref.status)
                             << ", " << ref.active_set_changes << " active set changes)";
  ASSERT_EQ(s.result.status, OcpQpStatus::kSolved);
  ASSERT_TRUE(sizesMatch(qp.dims, s.sol));
  const KktResiduals kkt = kktResiduals(qp, s.sol);
  EXPECT_LE(kkt.max(), kTol) << "stationarity " << kkt.stationarity << " equality " << kkt.equality
                             << " inequality " << kkt.inequality << " dual " << kkt.dual
                             << " complementarity " << kkt.complementarity << " at" << kkt.where;
  const double f = objective(qp, s.sol);
  EXPECT_TRUE(near(f, ref.objective, kTol)) << f << " vs reference " << ref.objective;
  EXPECT_TRUE(near(s.result.objective, f, 1e-12)) << s.result.objective << " vs " << f;
  EXPECT_TRUE(near(ocpQpObjective(qp, s.sol), f, 1e-12)) << ocpQpObjective(qp, s.sol);
  if (unique) {
    EXPECT_TRUE(primalNear(qp, s.sol, ref.primal, primal_tol));
  }
}

// ---------------------------------------------------------------------------------------------
// tests

TEST(OcpQp, ConstructorsSizeEveryMember) {
  std::mt19937 rng(11);
  for (int t = 0; t < 5; ++t) {
    const OcpQpDims d = randomDims(rng, {});
    const OcpQp qp(d);
    const std::size_t n = sz(d.N + 1);
    ASSERT_EQ(qp.dims.N, d.N);
    ASSERT_EQ(qp.x0.size(), d.nx[0]);
    ASSERT_EQ(qp.A.size(), n - 1);
    ASSERT_EQ(qp.B.size(), n - 1);
    ASSERT_EQ(qp.b.size(), n - 1);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      EXPECT_EQ(qp.A[k].rows(), d.nx[k + 1]);
      EXPECT_EQ(qp.A[k].cols(), d.nx[k]);
      EXPECT_EQ(qp.B[k].rows(), d.nx[k + 1]);
      EXPECT_EQ(qp.B[k].cols(), d.nu[k]);
      EXPECT_EQ(qp.b[k].size(), d.nx[k + 1]);
    }
    for (const auto* v : {&qp.Q, &qp.S, &qp.R, &qp.C, &qp.D}) ASSERT_EQ(v->size(), n);
    for (const auto* v :
         {&qp.q, &qp.r, &qp.lbx, &qp.ubx, &qp.lbu, &qp.ubu, &qp.lg, &qp.ug, &qp.soft})
      ASSERT_EQ(v->size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Index nx = d.nx[k], nu = d.nu[k], ng = d.ng[k];
      EXPECT_TRUE(qp.Q[k].rows() == nx && qp.Q[k].cols() == nx);
      EXPECT_TRUE(qp.S[k].rows() == nu && qp.S[k].cols() == nx);
      EXPECT_TRUE(qp.R[k].rows() == nu && qp.R[k].cols() == nu);
      EXPECT_TRUE(qp.C[k].rows() == ng && qp.C[k].cols() == nx);
      EXPECT_TRUE(qp.D[k].rows() == ng && qp.D[k].cols() == nu);
      EXPECT_TRUE(qp.q[k].size() == nx && qp.lbx[k].size() == nx && qp.ubx[k].size() == nx);
      EXPECT_TRUE(qp.r[k].size() == nu && qp.lbu[k].size() == nu && qp.ubu[k].size() == nu);
      EXPECT_TRUE(qp.lg[k].size() == ng && qp.ug[k].size() == ng && qp.soft[k].size() == ng);
    }
    EXPECT_TRUE(sizesMatch(d, OcpQpSolution(d)));
    OcpQpDims r;
    r.resize(d.N);
    EXPECT_EQ(r.N, d.N);
    EXPECT_EQ(r.nx, std::vector<int>(n, 0));
    EXPECT_EQ(r.nu, std::vector<int>(n, 0));
    EXPECT_EQ(r.ng, std::vector<int>(n, 0));
  }
}

// the checker itself: the planted point passes, and each kind of perturbation is caught
TEST(OcpQp, KktCheckerAcceptsPlantedPointsAndRejectsPerturbedOnes) {
  std::mt19937 rng(5);
  for (int t = 0; t < 20; ++t) {
    const PlantedQp p = randomPlantedQp(rng);
    const KktResiduals ok = kktResiduals(p.qp, p.sol);
    EXPECT_LE(ok.max(), 1e-12) << ok.where;
    const std::size_t N = sz(p.qp.dims.N);
    {
      OcpQpSolution s = p.sol;
      s.pi[N](0) += 1e-6;
      EXPECT_GT(kktResiduals(p.qp, s).stationarity, 5e-7);
    }
    {
      OcpQpSolution s = p.sol;
      s.x[N](0) += 1e-6;
      EXPECT_GT(kktResiduals(p.qp, s).equality, 5e-7);
    }
    // an active constraint's multiplier: more of it breaks stationarity; a negative one, the sign
    for (std::size_t k = 1; k <= N; ++k)
      for (Eigen::Index i = 0; i < p.sol.lam_lbx[k].size(); ++i)
        if (p.sol.lam_lbx[k](i) > 0.0) {
          OcpQpSolution s = p.sol;
          s.lam_lbx[k](i) = -1e-6;
          const KktResiduals r = kktResiduals(p.qp, s);
          EXPECT_GT(r.dual, 5e-7);
          EXPECT_GT(r.stationarity, 5e-7);
        }
    // an inactive finite bound with a multiplier breaks complementarity
    for (std::size_t k = 0; k <= N; ++k)
      for (Eigen::Index i = 0; i < p.sol.u[k].size(); ++i)
        if (std::isfinite(p.qp.ubu[k](i)) && p.sol.lam_ubu[k](i) == 0.0) {
          OcpQpSolution s = p.sol;
          s.lam_ubu[k](i) = 1e-3;
          EXPECT_GT(kktResiduals(p.qp, s).complementarity, 5e-5);
        }
    // infeasible point, multipliers of absent constraints
    for (std::size_t k = 0; k <= N; ++k)
      for (Eigen::Index i = 0; i < p.sol.u[k].size(); ++i) {
        if (std::isfinite(p.qp.lbu[k](i))) {
          OcpQpSolution s = p.sol;
          s.u[k](i) = p.qp.lbu[k](i) - 1e-6;
          EXPECT_GT(kktResiduals(p.qp, s).inequality, 5e-7);
        } else {
          OcpQpSolution s = p.sol;
          s.lam_lbu[k](i) = 1e-6;
          EXPECT_GT(kktResiduals(p.qp, s).dual, 5e-7);
        }
      }
    // a soft row's multiplier above rho, and a hard row with a slack
    for (std::size_t k = 0; k <= N; ++k)
      for (Eigen::Index i = 0; i < p.sol.lam_lg[k].size(); ++i) {
        OcpQpSolution s = p.sol;
        if (p.qp.soft[k](i) > 0.0) {
          s.lam_lg[k](i) = p.qp.soft[k](i) + 1e-6;
          EXPECT_GT(kktResiduals(p.qp, s).dual, 5e-7);
        } else {
          s.s_ug[k](i) = 1e-6;
          EXPECT_GT(kktResiduals(p.qp, s).inequality, 5e-7);
        }
      }
  }
}

// the acceptance test of the solver: random strictly convex OCP QPs of varying stage dimensions,
// with hard, soft, equality, active and absent constraints
// (seeds 5 and 6: the sparse QPs, with zero trailing rows and columns of A and zeros outside a
// span of every row of C and D)
TEST(OcpQp, MatchesDenseReferenceOnRandomFeasible) {
  int instances = 0, active = 0, soft_violated = 0, equalities = 0, stage_N_inputs = 0;
  for (const unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    std::mt19937 rng(seed);
    RandomQpOptions o;
    o.sparse = seed >= 5;
    for (int t = 0; t < 15; ++t) {
      const PlantedQp p = randomPlantedQp(rng, o);
      const OcpQp& qp = p.qp;
      const std::string what = "seed " + std::to_string(seed) + " instance " + std::to_string(t);
      // the reference is right: it finds the planted point
      const Reference ref = denseReference(qp);
      ASSERT_TRUE(ref.certified) << what << " (Ipopt: " << toString(ref.status) << ")";
      ASSERT_TRUE(primalNear(qp, ref.primal, p.sol, 1e-10)) << what << " (reference)";
      ASSERT_TRUE(near(ref.objective, objective(qp, p.sol), 1e-12)) << what << " (reference)";

      const OcpQp copy = qp;
      const Solved s = solveQp(qp);
      expectSolvedLikeReference(qp, s, ref, true, what);
      EXPECT_TRUE(primalNear(qp, s.sol, p.sol, kTol)) << what << " (planted point)";
      // inputs untouched
      EXPECT_EQ(qp.x0, copy.x0);
      for (std::size_t k = 0; k <= sz(qp.dims.N); ++k)
        EXPECT_TRUE(qp.q[k] == copy.q[k] && qp.lbx[k] == copy.lbx[k] && qp.ug[k] == copy.ug[k] &&
                    qp.soft[k] == copy.soft[k] && qp.R[k] == copy.R[k]);

      ++instances;
      stage_N_inputs += qp.dims.nu[sz(qp.dims.N)] > 0;
      for (std::size_t k = 0; k <= sz(qp.dims.N); ++k) {
        active += static_cast<int>((p.sol.lam_lbu[k].array() > 0).count() +
                                   (p.sol.lam_ubx[k].array() > 0).count());
        soft_violated += static_cast<int>((p.sol.s_lg[k].array() > 0).count() +
                                          (p.sol.s_ug[k].array() > 0).count());
        equalities += static_cast<int>((p.qp.lg[k].array() == p.qp.ug[k].array()).count());
      }
    }
  }
  // the instances exercise what they claim to
  EXPECT_EQ(instances, 90);
  EXPECT_GT(active, 50);
  EXPECT_GT(soft_violated, 10);
  EXPECT_GT(equalities, 10);
  EXPECT_GT(stage_N_inputs, 10);
}

// kSolved means the tolerances of the settings are met by the reported residuals, which are the
// ones the header defines (infinity norm of the Lagrangian gradient, of the dynamics and of the
// inequality residual, mean complementarity): checked on the nondegenerate random QPs
TEST(OcpQp, SolvedMeansTheReportedResidualsMeetTheTolerances) {
  const OcpQpSettings tol;
  int solved = 0;
  for (const unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937 rng(seed);
    for (int t = 0; t < 15; ++t) {
      const PlantedQp p = randomPlantedQp(rng);
      const Solved s = solveQp(p.qp);
      if (s.result.status != OcpQpStatus::kSolved) continue;  // the test above fails then
      ++solved;
      SCOPED_TRACE("seed " + std::to_string(seed) + " instance " + std::to_string(t) + " " +
                   describe(p.qp.dims) + ": " + describe(s.result));
      // the tolerances are relative to the scales the result reports (header: OcpQpResult)
      const OcpQpResult& r = s.result;
      for (const double sc :
           {r.scale_stationarity, r.scale_equality, r.scale_inequality, r.scale_complementarity}) {
        EXPECT_GE(sc, 1.0);
        EXPECT_TRUE(std::isfinite(sc));
      }
      EXPECT_LE(r.res_stationarity, tol.tol_stationarity * r.scale_stationarity);
      EXPECT_LE(r.res_equality, tol.tol_equality * r.scale_equality);
      EXPECT_LE(r.res_inequality, tol.tol_inequality * r.scale_inequality);
      EXPECT_LE(r.mu, tol.tol_complementarity * r.scale_complementarity);
      // and they are the residuals of the returned point
      const KktResiduals kkt = kktResiduals(p.qp, s.sol);
      EXPECT_LE(kkt.stationarity, 10.0 * tol.tol_stationarity * r.scale_stationarity);
      EXPECT_LE(kkt.equality, 10.0 * tol.tol_equality * r.scale_equality);
      EXPECT_LE(kkt.inequality, 10.0 * tol.tol_inequality * r.scale_inequality);
    }
  }
  EXPECT_GT(solved, 0);
}

// one solver object for many QPs of the same dimensions: nothing of a previous solve leaks
TEST(OcpQp, ReusedSolverMatchesFreshSolves) {
  std::mt19937 rng(21);
  RandomQpOptions o;
  const OcpQpDims d = randomDims(rng, o);
  OcpQpIpm solver(d);
  OcpQpSolution sol(d);
  for (int t = 0; t < 6; ++t) {
    const PlantedQp p = plantedQp(d, rng, o);
    const OcpQpResult r = solver.solve(p.qp, sol);
    ASSERT_EQ(r.status, OcpQpStatus::kSolved) << describe(r);
    EXPECT_TRUE(primalNear(p.qp, sol, p.sol, kTol)) << "instance " << t;
    const Solved fresh = solveQp(p.qp);
    EXPECT_EQ(fresh.result.iterations, r.iterations);
    EXPECT_TRUE(primalNear(p.qp, sol, fresh.sol, 1e-12)) << "instance " << t;
  }
  // the same QP twice gives the same result
  const PlantedQp p = plantedQp(d, rng, o);
  const OcpQpResult r1 = solver.solve(p.qp, sol);
  const OcpQpSolution s1 = sol;
  const OcpQpResult r2 = solver.solve(p.qp, sol);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ(r1.objective, r2.objective);
  EXPECT_TRUE(primalNear(p.qp, sol, s1, 0.0));
}

// bounds on x_0 are ignored (x_0 is fixed), even when x0 violates them
TEST(OcpQp, InitialStateBoundsAreIgnored) {
  std::mt19937 rng(8);
  for (int t = 0; t < 5; ++t) {
    PlantedQp p = randomPlantedQp(rng);
    p.qp.lbx[0] = (p.qp.x0.array() + 1.0).matrix();
    p.qp.ubx[0] = (p.qp.x0.array() - 1.0).matrix();  // lbx > ubx: no x_0 could satisfy them
    const Solved a = solveQp(p.qp);
    ASSERT_EQ(a.result.status, OcpQpStatus::kSolved) << describe(a.result);
    p.qp.lbx[0].setConstant(-kInf);
    p.qp.ubx[0].setConstant(kInf);
    const Solved b = solveQp(p.qp);
    ASSERT_EQ(b.result.status, OcpQpStatus::kSolved) << describe(b.result);
    EXPECT_TRUE(primalNear(p.qp, a.sol, p.sol, kTol));
    EXPECT_TRUE(primalNear(p.qp, b.sol, p.sol, kTol));
    EXPECT_TRUE(a.sol.x[0] == p.qp.x0);
  }
}

// duplicated rows, redundant equalities, weakly active constraints, LP-like stages, nu = 0,
// N = 1: solved, objective like the reference, primal too (the solutions are unique)
TEST(OcpQp, DegenerateProblemsAreSolved) {
  std::mt19937 rng(31);
  RandomQpOptions o;
  o.N_max = 5;
  o.ng_min = 2;
  // (a) duplicated rows: row 1 is row 0 (hard or soft, active or not), split multiplier
  for (int t = 0; t < 6; ++t) {
    PlantedQp p = plantStructure(randomDims(rng, o), rng, o);
    for (std::size_t k = 0; k <= sz(p.qp.dims.N); ++k) {
      for (auto* m : {&p.qp.C[k], &p.qp.D[k]})
        if (m->cols() > 0) m->row(1) = m->row(0);
      for (auto* v : {&p.qp.lg[k], &p.qp.ug[k], &p.qp.soft[k], &p.sol.s_lg[k], &p.sol.s_ug[k]})
        (*v)(1) = (*v)(0);
      for (auto* v : {&p.sol.lam_lg[k], &p.sol.lam_ug[k]}) {
        (*v)(1) = 0.25 * (*v)(0);
        (*v)(0) *= 0.75;
      }
      if (p.qp.soft[k](0) > 0.0) {  // a violated soft row carries rho on both copies
        if (p.sol.s_lg[k](0) > 0.0) p.sol.lam_lg[k].head(2).setConstant(p.qp.soft[k](0));
        if (p.sol.s_ug[k](0) > 0.0) p.sol.lam_ug[k].head(2).setConstant(p.qp.soft[k](0));
      }
    }
    plantCosts(p);
    ASSERT_LE(kktResiduals(p.qp, p.sol).max(), 1e-12);
    const Reference ref = denseReference(p.qp);
    expectSolvedLikeReference(p.qp, solveQp(p.qp), ref, true, "duplicated rows");
  }
  // (b) one equality three times over: a stage-k row through the dynamics, a stage-(k+1) row on
  // x_{k+1,0} and a box with lbx = ubx
  for (int t = 0; t < 6; ++t) {
    RandomQpOptions ob = o;
    ob.N_min = 2;
    PlantedQp p = plantStructure(randomDims(rng, ob), rng, ob);
    const std::size_t k = sz(uniformInt(rng, 0, p.qp.dims.N - 1));
    const double v = p.sol.x[k + 1](0);
    OcpQp& qp = p.qp;
    qp.C[k].row(0) = qp.A[k].row(0);
    qp.D[k].row(0) = qp.B[k].row(0);
    qp.lg[k](0) = qp.ug[k](0) = v - qp.b[k](0);
    qp.C[k + 1].row(0).setZero();
    qp.C[k + 1](0, 0) = 1.0;
    qp.D[k + 1].row(0).setZero();
    qp.lg[k + 1](0) = qp.ug[k + 1](0) = v;
    qp.soft[k](0) = qp.soft[k + 1](0) = 0.0;
    qp.lbx[k + 1](0) = qp.ubx[k + 1](0) = v;
    for (const std::size_t j : {k, k + 1}) {
      p.sol.lam_lg[j](0) = p.sol.s_lg[j](0) = p.sol.s_ug[j](0) = 0.0;
      p.sol.lam_ug[j](0) = uniform(rng, 0.0, 1.0);
    }
    p.sol.lam_lbx[k + 1](0) = 0.0;
    p.sol.lam_ubx[k + 1](0) = uniform(rng, 0.0, 1.0);
    plantCosts(p);
    ASSERT_LE(kktResiduals(qp, p.sol).max(), 1e-12);
    const Reference ref = denseReference(qp);
    expectSolvedLikeReference(qp, solveQp(qp), ref, true, "redundant equalities");
  }
  // (c) weakly active: every active constraint with a zero multiplier
  for (int t = 0; t < 6; ++t) {
    RandomQpOptions oc = o;
    oc.p_weak = 1.0;
    oc.p_active = 0.6;
    oc.p_soft_violated = 0.0;
    const PlantedQp p = randomPlantedQp(rng, oc);
    const Reference ref = denseReference(p.qp);
    // an interior point method stops with slack and multiplier of a weakly active constraint
    // both of order sqrt(mu) (their product is mu): with mu <= tol_complementarity the primal
    // point is good to a few sqrt(tol_complementarity), not to 1e-8; objective and KKT
    // residuals still are
    const double weak_tol = 10.0 * std::sqrt(OcpQpSettings{}.tol_complementarity);
    expectSolvedLikeReference(p.qp, solveQp(p.qp), ref, true, "weakly active", weak_tol);
  }
  // (d) LP-like stages: zero stage Hessian, every variable of the stage boxed on both sides, the
  // inputs at a vertex (the optimum stays unique); in the last instances every stage is LP-like
  for (int t = 0; t < 8; ++t) {
    PlantedQp p = plantStructure(randomDims(rng, o), rng, o);
    OcpQp& qp = p.qp;
    for (std::size_t k = 0; k <= sz(qp.dims.N); ++k) {
      if (t < 5 && coin(rng, 0.5)) continue;
      qp.Q[k].setZero();
      qp.S[k].setZero();
      qp.R[k].setZero();
      for (int i = 0; i < qp.dims.nu[k]; ++i) {
        const bool at_lb = coin(rng, 0.5);
        qp.lbu[k](i) = p.sol.u[k](i) - (at_lb ? 0.0 : uniform(rng, 0.1, 1.0));
        qp.ubu[k](i) = p.sol.u[k](i) + (at_lb ? uniform(rng, 0.1, 1.0) : 0.0);
        p.sol.lam_lbu[k](i) = at_lb ? uniform(rng, 0.2, 2.0) : 0.0;
        p.sol.lam_ubu[k](i) = at_lb ? 0.0 : uniform(rng, 0.2, 2.0);
      }
      if (k == 0) continue;
      for (int i = 0; i < qp.dims.nx[k]; ++i) {
        if (!std::isfinite(qp.lbx[k](i))) qp.lbx[k](i) = p.sol.x[k](i) - uniform(rng, 0.1, 1.0);
        if (!std::isfinite(qp.ubx[k](i))) qp.ubx[k](i) = p.sol.x[k](i) + uniform(rng, 0.1, 1.0);
      }
    }
    plantCosts(p);
    ASSERT_LE(kktResiduals(qp, p.sol).max(), 1e-12);
    const Reference ref = denseReference(qp);
    const Solved s = solveQp(qp);
    expectSolvedLikeReference(qp, s, ref, true, "LP-like stages");
    EXPECT_TRUE(primalNear(qp, s.sol, p.sol, kTol)) << "LP-like stages (planted point)";
  }
  // (e) no inputs on some or all stages (all: x is fixed by the dynamics), (f) N = 1
  for (int t = 0; t < 8; ++t) {
    RandomQpOptions oe = o;
    oe.ng_min = 0;
    oe.require_licq = false;  // bounds active on states the dynamics fix
    if (t >= 4) oe.N_min = oe.N_max = 1;
    OcpQpDims d = randomDims(rng, oe);
    for (std::size_t k = 0; k <= sz(d.N); ++k)
      if (t % 4 == 0 || coin(rng, 0.5)) d.nu[k] = 0;
    PlantedQp p = plantStructure(d, rng, oe);
    plantCosts(p);
    const Reference ref = denseReference(p.qp);
    const Solved s = solveQp(p.qp);
    expectSolvedLikeReference(p.qp, s, ref, true, t >= 4 ? "N = 1" : "nu = 0 stages");
    EXPECT_TRUE(primalNear(p.qp, s.sol, p.sol, kTol)) << "(planted point)";
  }
}

// a base for the infeasible and unbounded QPs: a nondegenerate planted QP with N >= 2, inputs on
// every stage before N and finite, inactive input bounds on stage 0
PlantedQp baseQp(std::mt19937& rng) {
  RandomQpOptions o;
  o.N_min = 2;
  o.N_max = 5;
  o.nu_min = 1;
  o.ng_min = 2;
  o.nx_min = 2;
  const OcpQpDims d = randomDims(rng, o);
  for (;;) {
    PlantedQp p = plantStructure(d, rng, o);
    p.qp.lbu[0] = (p.sol.u[0].array() - 1.0).matrix();
    p.qp.ubu[0] = (p.sol.u[0].array() + 1.0).matrix();
    p.sol.lam_lbu[0].setZero();
    p.sol.lam_ubu[0].setZero();
    plantCosts(p);
    if (activeRowsIndependent(p.qp, p.sol)) return p;
  }
}

// max over u_0 in its box of row . (A_0 x0 + B_0 u_0 + b_0)
double maxReachable(const OcpQp& qp, const Eigen::RowVectorXd& row) {
  double m = row.dot(qp.A[0] * qp.x0 + qp.b[0]);
  const Eigen::RowVectorXd rb = row * qp.B[0];
  for (Eigen::Index j = 0; j < rb.size(); ++j)
    m += std::max(rb(j) * qp.lbu[0](j), rb(j) * qp.ubu[0](j));
  return m;
}

void expectInfeasible(const OcpQp& qp, const std::string& what) {
  const Solved s = solveQp(qp);
  EXPECT_EQ(s.result.status, OcpQpStatus::kInfeasible)
      << what << " " << describe(qp.dims) << ": " << describe(s.result);
}

TEST(OcpQp, InfeasibleProblemsAreReportedAndSofteningSolvesThem) {
  std::mt19937 rng(41);
  constexpr double kRho = 1e3;
  for (int t = 0; t < 4; ++t) {
    // (a) a box on x_1 that no input in its box reaches from x0
    {
      PlantedQp p = baseQp(rng);
      const Eigen::RowVectorXd e0 = Eigen::RowVectorXd::Unit(p.qp.dims.nx[1], 0);
      p.qp.lbx[1](0) = maxReachable(p.qp, e0) + 0.5;
      p.qp.ubx[1](0) = p.qp.lbx[1](0) + 1.0;
      expectInfeasible(p.qp, "unreachable box on x_1");
    }
    // (b) a general row on x_1 with lg above everything reachable; softened, it takes the slack
    {
      PlantedQp p = baseQp(rng);
      OcpQp& qp = p.qp;
      const Eigen::RowVectorXd c = randomMatrix(1, qp.dims.nx[1], rng);
      qp.C[1].row(0) = c;
      qp.D[1].row(0).setZero();
      qp.lg[1](0) = maxReachable(qp, c) + 0.5;
      qp.ug[1](0) = kInf;
      qp.soft[1](0) = 0.0;
      expectInfeasible(qp, "general row above reach");
      qp.soft[1](0) = kRho;
      const Solved s = solveQp(qp);
      expectSolvedLikeReference(qp, s, denseReference(qp), true, "softened row above reach");
      EXPECT_GE(s.sol.s_lg[1](0), 0.5 - kTol);
    }
    // (c) an equality row on x_1 contradicting the dynamics and a stage-0 equality row; softened
    {
      PlantedQp p = baseQp(rng);
      OcpQp& qp = p.qp;
      const double v = uniform(rng, -1.0, 1.0);
      qp.C[0].row(0) = qp.A[0].row(0);
      qp.D[0].row(0) = qp.B[0].row(0);
      qp.lg[0](0) = qp.ug[0](0) = v;  // x_{1,0} = v + b_0(0)
      qp.soft[0](0) = 0.0;
      qp.C[1].row(0).setZero();
      qp.C[1](0, 0) = 1.0;
      qp.D[1].row(0).setZero();
      qp.lg[1](0) = qp.ug[1](0) = v + qp.b[0](0) + 0.3;
      qp.soft[1](0) = 0.0;
      // keep the rest feasible for x_{1,0} = v + b_0(0): no other constraint on x_1 or x_2.., free
      for (std::size_t k = 1; k <= sz(qp.dims.N); ++k) {
        qp.lbx[k].setConstant(-kInf);
        qp.ubx[k].setConstant(kInf);
        for (int i = k == 1 ? 1 : 0; i < qp.dims.ng[k]; ++i) {
          qp.lg[k](i) = -kInf;
          qp.ug[k](i) = kInf;
        }
      }
      for (int i = 1; i < qp.dims.ng[0]; ++i) {
        qp.lg[0](i) = -kInf;
        qp.ug[0](i) = kInf;
      }
      qp.lbu[0].setConstant(-kInf);
      qp.ubu[0].setConstant(kInf);
      expectInfeasible(qp, "equality row against the dynamics");
      qp.soft[1](0) = kRho;
      const Solved s = solveQp(qp);
      expectSolvedLikeReference(qp, s, denseReference(qp), true, "softened equality row");
      EXPECT_NEAR(s.sol.s_lg[1](0), 0.3, kTol);  // x_{1,0} is 0.3 below lg = ug
      EXPECT_NEAR(s.sol.s_ug[1](0), 0.0, kTol);
    }
    // (d) two contradicting equalities on the same inputs of a stage; softened
    {
      PlantedQp p = baseQp(rng);
      OcpQp& qp = p.qp;
      const std::size_t k = sz(uniformInt(rng, 0, qp.dims.N - 1));
      qp.C[k].row(1) = qp.C[k].row(0);
      qp.D[k].row(1) = qp.D[k].row(0);
      qp.lg[k](0) = qp.ug[k](0) = uniform(rng, -1.0, 1.0);
      qp.lg[k](1) = qp.ug[k](1) = qp.lg[k](0) - 0.4;
      qp.soft[k].head(2).setZero();
      expectInfeasible(qp, "contradicting equalities");
    }
  }
}

// A soft state bound (OcpQp::soft_x) is the soft general row e_j^T x_k with the same side: on a
// QP whose hard box no input reaches, the same solution, objective and slack (the row checked
// against the dense reference and the KKT conditions).
TEST(OcpQp, SoftStateBoundsEqualSoftRowsOnTheSameState) {
  std::mt19937 rng(43);
  constexpr double kRho = 1e3;
  for (int t = 0; t < 4; ++t) {
    PlantedQp p = baseQp(rng);
    OcpQp box = p.qp;
    const std::size_t n = sz(box.dims.N + 1);
    const int nx1 = box.dims.nx[1];
    const int j = uniformInt(rng, 0, nx1 - 1);
    const double lo = maxReachable(box, Eigen::RowVectorXd::Unit(nx1, j)) + 0.5;
    box.soft_x.assign(n, Eigen::VectorXd());
    for (std::size_t k = 0; k < n; ++k) box.soft_x[k] = Eigen::VectorXd::Zero(box.dims.nx[k]);
    box.lbx[1](j) = lo;  // x_1,j >= lo: out of reach of every u_0 in its box
    box.ubx[1](j) = kInf;
    box.C[1].row(0).setZero();  // row 0 of stage 1 absent: it carries the bound in `row`
    box.D[1].row(0).setZero();
    box.lg[1](0) = -kInf;
    box.ug[1](0) = kInf;
    box.soft[1](0) = 0.0;
    expectInfeasible(box, "unreachable hard state bound");
    OcpQp row = box;
    box.soft_x[1](j) = kRho;
    row.lbx[1](j) = -kInf;
    row.C[1](0, j) = 1.0;
    row.lg[1](0) = lo;
    row.soft[1](0) = kRho;
    const Solved sb = solveQp(box), sr = solveQp(row);
    expectSolvedLikeReference(row, sr, denseReference(row), true, "soft row on x_1,j");
    ASSERT_EQ(sb.result.status, OcpQpStatus::kSolved) << describe(sb.result);
    EXPECT_GE(sb.sol.s_lbx[1](j), 0.5 - kTol);
    EXPECT_NEAR(sb.sol.s_lbx[1](j), sr.sol.s_lg[1](0), kTol);
    EXPECT_EQ(sb.sol.s_ubx[1](j), 0.0);  // no upper side
    EXPECT_TRUE(near(sb.result.objective, sr.result.objective, kTol))
        << sb.result.objective << " vs " << sr.result.objective;
    EXPECT_TRUE(near(ocpQpObjective(box, sb.sol), sb.result.objective, 1e-12));
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_LT((sb.sol.u[k] - sr.sol.u[k]).cwiseAbs().maxCoeff(), 1e-7) << "stage " << k;
      if (k > 0) {
        EXPECT_LT((sb.sol.x[k] - sr.sol.x[k]).cwiseAbs().maxCoeff(), 1e-7) << k;
      }
    }
    // the violated side's multiplier is the penalty (exact L1: rho per unit of violation)
    EXPECT_NEAR(sb.sol.lam_lbx[1](j), kRho, 1e-6 * kRho);
  }
}

TEST(OcpQp, SoftenedContradictingEqualitiesTakeUpTheirGap) {
  // two soft equalities 0.4 apart on the same quantity c = C x + D u: the slacks take up at least
  // the gap (exactly 0.4 when c can lie in [-0.2, 0.2], more when hard constraints push c out)
  std::mt19937 rng(43);
  for (int t = 0; t < 4; ++t) {
    PlantedQp p = baseQp(rng);
    OcpQp& qp = p.qp;
    const std::size_t k = sz(qp.dims.N);
    qp.C[k].row(1) = qp.C[k].row(0);
    qp.D[k].row(1) = qp.D[k].row(0);
    qp.lg[k](0) = qp.ug[k](0) = 0.2;
    qp.lg[k](1) = qp.ug[k](1) = -0.2;
    for (int i = 2; i < qp.dims.ng[k]; ++i) {
      qp.lg[k](i) = -kInf;
      qp.ug[k](i) = kInf;
    }
    qp.soft[k].head(2).setZero();
    expectInfeasible(qp, "contradicting equalities at stage N");
    qp.soft[k].head(2).setConstant(1e3);
    const Solved s = solveQp(qp);
    const Reference ref = denseReference(qp);
    // the penalty is flat for c in [-0.2, 0.2], the rest strictly convex: unique
    expectSolvedLikeReference(qp, s, ref, true, "softened equalities");
    const auto gap = [k](const OcpQpSolution& x) {
      return x.s_lg[k](0) + x.s_ug[k](0) + x.s_lg[k](1) + x.s_ug[k](1);
    };
    EXPECT_GE(gap(s.sol), 0.4 - kTol);
    EXPECT_NEAR(gap(s.sol), gap(ref.primal), kTol);
  }
}

// ---------------------------------------------------------------------------------------------
// unbounded and bounded LP-like directions

enum class Direction { kStageNInput, kStageInput, kInputCombination };

// a feasible QP with a direction of zero curvature and decreasing cost that no constraint stops
// (bounded = false), or stopped by one bound (bounded = true)
OcpQp lpLikeDirectionQp(std::mt19937& rng, Direction dir, bool bounded) {
  PlantedQp p = baseQp(rng);
  OcpQp& qp = p.qp;
  OcpQpSolution& s = p.sol;
  const std::size_t N = sz(qp.dims.N);
  if (dir == Direction::kStageNInput) {
    // stage N gets one more input u_N,j: no dynamics, zero Hessian row, cost r = 1, bounded
    // above only (or also below)
    OcpQp big = qp;
    const int j = qp.dims.nu[N];
    big.dims.nu[N] = j + 1;
    big.S[N] = Eigen::MatrixXd::Zero(j + 1, qp.dims.nx[N]);
    big.S[N].topRows(j) = qp.S[N];
    big.R[N] = Eigen::MatrixXd::Zero(j + 1, j + 1);
    big.R[N].topLeftCorner(j, j) = qp.R[N];
    big.D[N] = Eigen::MatrixXd::Zero(qp.dims.ng[N], j + 1);
    big.D[N].leftCols(j) = qp.D[N];
    for (auto* v : {&big.r[N], &big.lbu[N], &big.ubu[N]}) v->conservativeResize(j + 1);
    big.r[N](j) = 1.0;
    big.lbu[N](j) = bounded ? -2.0 : -kInf;
    big.ubu[N](j) = bounded && coin(rng, 0.5) ? kInf : 3.0;
    return big;
  }
  const std::size_t k = sz(uniformInt(rng, 0, qp.dims.N - 1));
  if (dir == Direction::kStageInput) {
    // u_k,0 moves nothing (zero B, S, D columns, zero R row) and costs r = -0.5 per unit
    const Eigen::Index j = 0;
    const Eigen::VectorXd xk1 = qp.A[k] * s.x[k] + qp.B[k] * s.u[k] + qp.b[k];
    qp.B[k].col(j).setZero();
    qp.b[k] = xk1 - qp.A[k] * s.x[k] - qp.B[k] * s.u[k];  // the planted trajectory stays
    const Eigen::VectorXd gk = qp.C[k] * s.x[k] + qp.D[k] * s.u[k];
    qp.D[k].col(j).setZero();
    const Eigen::VectorXd shift = qp.C[k] * s.x[k] + qp.D[k] * s.u[k] - gk;
    qp.lg[k] += shift;
    qp.ug[k] += shift;
    qp.S[k].row(j).setZero();
    qp.R[k].row(j).setZero();
    qp.R[k].col(j).setZero();
    qp.r[k](j) = -0.5;
    qp.lbu[k](j) = coin(rng, 0.5) ? -kInf : s.u[k](j) - 1.0;
    qp.ubu[k](j) = bounded ? s.u[k](j) + 2.0 : kInf;
    return qp;
  }
  // u_k,0 - u_k,1 moves nothing: equal B, D and S columns/rows, R with null vector (1, -1);
  // cost decreasing along (-1, 1), bounded from above on u_k,0 and below on u_k,1 only
  if (qp.dims.nu[k] < 2) return lpLikeDirectionQp(rng, dir, bounded);
  const Eigen::VectorXd xk1 = qp.A[k] * s.x[k] + qp.B[k] * s.u[k] + qp.b[k];
  const Eigen::VectorXd gk = qp.C[k] * s.x[k] + qp.D[k] * s.u[k];
  qp.B[k].col(1) = qp.B[k].col(0);
  qp.D[k].col(1) = qp.D[k].col(0);
  qp.b[k] = xk1 - qp.A[k] * s.x[k] - qp.B[k] * s.u[k];
  const Eigen::VectorXd shift = qp.C[k] * s.x[k] + qp.D[k] * s.u[k] - gk;
  qp.lg[k] += shift;
  qp.ug[k] += shift;
  qp.S[k].row(1) = qp.S[k].row(0);
  // R = M + a a^T with M's first two rows/columns equal (so (1, -1) is a null vector of R)
  // R(i, j) = M(phi(i), phi(j)) with phi(1) = 0: u^T R u = w^T M w, w = (u_0 + u_1, 0, u_2..)
  const int nu = qp.dims.nu[k];
  const Eigen::MatrixXd G = randomMatrix(nu, nu, rng);
  Eigen::MatrixXd M = G * G.transpose() + 0.2 * Eigen::MatrixXd::Identity(nu, nu);
  M.row(1) = M.row(0);
  M.col(1) = M.col(0);
  qp.R[k] = M;
  // [Q S^T; S R] stays PSD with null space (0, (1, -1, 0..)) only: S x lies in range(R) (equal
  // rows 0 and 1), and Q + S^T R^+ S has Schur complement Q > 0
  qp.Q[k] += qp.S[k].transpose() * M.completeOrthogonalDecomposition().pseudoInverse() * qp.S[k];
  qp.r[k](0) += 0.7;  // r^T (1, -1) = 0.7 + (r_0 - r_1): make it a clear descent along (-1, 1)
  qp.r[k](1) = qp.r[k](0) - 0.7;
  qp.lbu[k](0) = bounded ? s.u[k](0) - 1.5 : -kInf;
  qp.ubu[k](0) = s.u[k](0) + 1.0;
  qp.lbu[k](1) = s.u[k](1) - 1.0;
  qp.ubu[k](1) = kInf;
  return qp;
}

TEST(OcpQp, UnboundedProblemsAreReported) {
  std::mt19937 rng(51);
  for (int t = 0; t < 4; ++t)
    for (const Direction dir :
         {Direction::kStageNInput, Direction::kStageInput, Direction::kInputCombination}) {
      const OcpQp qp = lpLikeDirectionQp(rng, dir, false);
      const Solved s = solveQp(qp);
      EXPECT_EQ(s.result.status, OcpQpStatus::kUnbounded)
          << "direction " << static_cast<int>(dir) << " " << describe(qp.dims) << ": "
          << describe(s.result);
    }
}

TEST(OcpQp, BoundedLpLikeDirectionsAreSolved) {
  std::mt19937 rng(52);
  for (int t = 0; t < 4; ++t)
    for (const Direction dir :
         {Direction::kStageNInput, Direction::kStageInput, Direction::kInputCombination}) {
      const OcpQp qp = lpLikeDirectionQp(rng, dir, true);
      const Solved s = solveQp(qp);
      expectSolvedLikeReference(qp, s, denseReference(qp), true,
                                "direction " + std::to_string(static_cast<int>(dir)));
    }
}

// ---------------------------------------------------------------------------------------------
// allocations and statistics

// a planted QP with every constraint kind: finite, infinite and active bounds, hard, soft
// (satisfied and violated) and equality rows, inputs at stage N
PlantedQp allKindsQp() {
  std::mt19937 rng(61);
  RandomQpOptions o;
  o.N_min = 6;
  o.ng_min = 2;
  o.p_soft = 0.5;
  for (;;) {
    OcpQpDims d = randomDims(rng, o);
    d.nu[sz(d.N)] = 2;
    PlantedQp p = plantedQp(d, rng, o);
    int soft_ok = 0, soft_violated = 0, hard = 0, eq = 0, inf = 0, active = 0;
    for (std::size_t k = 0; k <= sz(d.N); ++k) {
      for (int i = 0; i < d.ng[k]; ++i) {
        const bool soft = p.qp.soft[k](i) > 0.0;
        const bool violated = p.sol.s_lg[k](i) + p.sol.s_ug[k](i) > 0.0;
        soft_ok += soft && !violated;
        soft_violated += soft && violated;
        hard += !soft;
        eq += p.qp.lg[k](i) == p.qp.ug[k](i);
      }
      inf += static_cast<int>((!p.qp.ubu[k].array().isFinite()).count());
      active += static_cast<int>((p.sol.lam_lbu[k].array() > 0.0).count());
    }
    if (soft_ok && soft_violated && hard && eq && inf && active) return p;
  }
}

TEST(OcpQp, SolveDoesNotAllocateAfterSetup) {
  if (!test::kCountsMalloc)
    std::cout << "note: malloc is not counted in this build (sanitizer), operator new is\n";
  {  // the counter sees operator new and (Eigen's) malloc in this binary
    static void* volatile sink = nullptr;
    test::CountAllocations guard;
    auto p = std::make_unique<int>(1);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(64);
    sink = p.get();
    sink = v.data();
    EXPECT_NE(sink, nullptr);
    EXPECT_GE(guard.newCount(), 1);
    EXPECT_GE(guard.count(), test::kCountsMalloc ? 2 : 1);
  }
  PlantedQp p = allKindsQp();
  std::mt19937 rng(62);
  OcpQpIpm solver(p.qp.dims);
  OcpQpSolution sol(p.qp.dims);
  OcpQpResult r1, r2;
  long n1 = -1, n2 = -1;
  {
    test::CountAllocations guard;
    r1 = solver.solve(p.qp, sol);
    n1 = guard.count();
  }
  EXPECT_EQ(n1, 0);
  EXPECT_EQ(r1.status, OcpQpStatus::kSolved) << describe(r1);
  EXPECT_TRUE(primalNear(p.qp, sol, p.sol, kTol));
  // a second solve on new data of the same dimensions
  for (std::size_t k = 0; k <= sz(p.qp.dims.N); ++k)
    p.qp.r[k] += randomVector(p.qp.dims.nu[k], rng, 0.1);
  {
    test::CountAllocations guard;
    r2 = solver.solve(p.qp, sol);
    n2 = guard.count();
  }
  EXPECT_EQ(n2, 0);
  EXPECT_EQ(r2.status, OcpQpStatus::kSolved) << describe(r2);
}

// the infeasible, unbounded and iteration-limit exits do not allocate either
TEST(OcpQp, FailingSolvesDoNotAllocate) {
  std::mt19937 rng(63);
  PlantedQp p = baseQp(rng);
  const Eigen::RowVectorXd e0 = Eigen::RowVectorXd::Unit(p.qp.dims.nx[1], 0);
  p.qp.lbx[1](0) = maxReachable(p.qp, e0) + 0.5;
  p.qp.ubx[1](0) = kInf;
  const OcpQp unbounded = lpLikeDirectionQp(rng, Direction::kStageInput, false);
  struct Case {
    const OcpQp* qp;
    int max_iterations;
    OcpQpStatus expected;
  };
  const PlantedQp hard = allKindsQp();
  for (const Case& c :
       {Case{&p.qp, 60, OcpQpStatus::kInfeasible}, Case{&unbounded, 60, OcpQpStatus::kUnbounded},
        Case{&hard.qp, 2, OcpQpStatus::kMaxIterations}}) {
    OcpQpSettings settings;
    settings.max_iterations = c.max_iterations;
    OcpQpIpm solver(c.qp->dims, settings);
    OcpQpSolution sol(c.qp->dims);
    OcpQpResult r;
    long n = -1;
    {
      test::CountAllocations guard;
      r = solver.solve(*c.qp, sol);
      n = guard.count();
    }
    EXPECT_EQ(n, 0) << toString(c.expected);
    EXPECT_EQ(r.status, c.expected) << describe(r);
  }
}

TEST(OcpQp, IterationLimitIsReportedAndRespected) {
  const PlantedQp p = allKindsQp();
  const Solved full = solveQp(p.qp);
  ASSERT_EQ(full.result.status, OcpQpStatus::kSolved) << describe(full.result);
  EXPECT_GT(full.result.iterations, 2);
  EXPECT_GE(full.result.solve_time_s, 0.0);
  OcpQpSettings settings;
  settings.max_iterations = 2;
  const Solved cut = solveQp(p.qp, settings);
  EXPECT_EQ(cut.result.status, OcpQpStatus::kMaxIterations) << describe(cut.result);
  EXPECT_EQ(cut.result.iterations, 2);
  EXPECT_FALSE(cut.result.ok());
  // the settings of a constructed solver can be changed in place
  OcpQpIpm solver(p.qp.dims);
  solver.settings().max_iterations = 2;
  OcpQpSolution sol(p.qp.dims);
  EXPECT_EQ(solver.solve(p.qp, sol).status, OcpQpStatus::kMaxIterations);
  solver.settings().max_iterations = 60;
  const OcpQpResult again = solver.solve(p.qp, sol);
  EXPECT_EQ(again.status, OcpQpStatus::kSolved);
  EXPECT_EQ(again.iterations, full.result.iterations);
}

TEST(OcpQp, StatusNamesAreDistinct) {
  const std::vector<OcpQpStatus> all = {OcpQpStatus::kSolved, OcpQpStatus::kMaxIterations,
                                        OcpQpStatus::kInfeasible, OcpQpStatus::kUnbounded,
                                        OcpQpStatus::kNumericalError};
  for (std::size_t a = 0; a < all.size(); ++a) {
    ASSERT_NE(toString(all[a]), nullptr);
    EXPECT_GT(std::string(toString(all[a])).size(), 0u);
    for (std::size_t b = 0; b < a; ++b)
      EXPECT_NE(std::string(toString(all[a])), std::string(toString(all[b])));
  }
}

}  // namespace
}  // namespace cotrans
