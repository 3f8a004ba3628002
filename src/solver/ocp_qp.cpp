#include "cotrans/solver/ocp_qp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cotrans {

void OcpQpDims::resize(int horizon) {
  if (horizon < 0) throw std::invalid_argument("ocp qp: horizon must be >= 0");
  N = horizon;
  nx.assign(static_cast<std::size_t>(N + 1), 0);
  nu.assign(static_cast<std::size_t>(N + 1), 0);
  ng.assign(static_cast<std::size_t>(N + 1), 0);
}

namespace {

void checkDims(const OcpQpDims& d) {
  const auto n = static_cast<std::size_t>(d.N + 1);
  if (d.N < 0 || d.nx.size() != n || d.nu.size() != n || d.ng.size() != n)
    throw std::invalid_argument("ocp qp: dims need N >= 0 and N + 1 entries of nx, nu, ng");
  for (std::size_t k = 0; k < n; ++k)
    if (d.nx[k] < 0 || d.nu[k] < 0 || d.ng[k] < 0)
      throw std::invalid_argument("ocp qp: negative dimension");
}

constexpr double kInf = std::numeric_limits<double>::infinity();

double infNorm(const Eigen::VectorXd& v) {
  return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff();
}

// the penalty of bound j of stage k (0: hard, also for vectors a hand-filled QP left empty)
double softOf(const std::vector<Eigen::VectorXd>& rho, std::size_t k, int j) {
  return k < rho.size() && j < rho[k].size() ? rho[k](j) : 0.0;
}

}  // namespace

OcpQp::OcpQp(const OcpQpDims& d) : dims(d) {
  checkDims(d);
  const auto n = static_cast<std::size_t>(d.N + 1);
  x0 = Eigen::VectorXd::Zero(d.nx[0]);
  A.resize(static_cast<std::size_t>(d.N));
  B.resize(static_cast<std::size_t>(d.N));
  b.resize(static_cast<std::size_t>(d.N));
  for (std::size_t k = 0; k + 1 < n; ++k) {
    A[k] = Eigen::MatrixXd::Zero(d.nx[k + 1], d.nx[k]);
    B[k] = Eigen::MatrixXd::Zero(d.nx[k + 1], d.nu[k]);
    b[k] = Eigen::VectorXd::Zero(d.nx[k + 1]);
  }
  Q.resize(n), S.resize(n), R.resize(n), q.resize(n), r.resize(n);
  lbx.resize(n), ubx.resize(n), lbu.resize(n), ubu.resize(n);
  C.resize(n), D.resize(n), lg.resize(n), ug.resize(n), soft.resize(n);
  soft_x.resize(n), soft_u.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int nx = d.nx[k], nu = d.nu[k], ng = d.ng[k];
    Q[k] = Eigen::MatrixXd::Zero(nx, nx);
    S[k] = Eigen::MatrixXd::Zero(nu, nx);
    R[k] = Eigen::MatrixXd::Zero(nu, nu);
    q[k] = Eigen::VectorXd::Zero(nx);
    r[k] = Eigen::VectorXd::Zero(nu);
    lbx[k] = Eigen::VectorXd::Constant(nx, -kInf);
    ubx[k] = Eigen::VectorXd::Constant(nx, kInf);
    lbu[k] = Eigen::VectorXd::Constant(nu, -kInf);
    ubu[k] = Eigen::VectorXd::Constant(nu, kInf);
    C[k] = Eigen::MatrixXd::Zero(ng, nx);
    D[k] = Eigen::MatrixXd::Zero(ng, nu);
    lg[k] = Eigen::VectorXd::Constant(ng, -kInf);
    ug[k] = Eigen::VectorXd::Constant(ng, kInf);
    soft[k] = Eigen::VectorXd::Zero(ng);
    soft_x[k] = Eigen::VectorXd::Zero(nx);
    soft_u[k] = Eigen::VectorXd::Zero(nu);
  }
}

OcpQpSolution::OcpQpSolution(const OcpQpDims& d) {
  checkDims(d);
  const auto n = static_cast<std::size_t>(d.N + 1);
  x.resize(n), u.resize(n), pi.resize(n);
  lam_lbx.resize(n), lam_ubx.resize(n), lam_lbu.resize(n), lam_ubu.resize(n);
  lam_lg.resize(n), lam_ug.resize(n), s_lg.resize(n), s_ug.resize(n);
  s_lbx.resize(n), s_ubx.resize(n), s_lbu.resize(n), s_ubu.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = Eigen::VectorXd::Zero(d.nx[k]);
    u[k] = Eigen::VectorXd::Zero(d.nu[k]);
    pi[k] = Eigen::VectorXd::Zero(d.nx[k]);
    lam_lbx[k] = lam_ubx[k] = Eigen::VectorXd::Zero(d.nx[k]);
    lam_lbu[k] = lam_ubu[k] = Eigen::VectorXd::Zero(d.nu[k]);
    lam_lg[k] = lam_ug[k] = s_lg[k] = s_ug[k] = Eigen::VectorXd::Zero(d.ng[k]);
    s_lbx[k] = s_ubx[k] = Eigen::VectorXd::Zero(d.nx[k]);
    s_lbu[k] = s_ubu[k] = Eigen::VectorXd::Zero(d.nu[k]);
  }
}

const char* toString(OcpQpStatus s) {
  switch (s) {
    case OcpQpStatus::kSolved:
      return "solved";
    case OcpQpStatus::kAcceptable:
      return "acceptable";
    case OcpQpStatus::kMaxIterations:
      return "max_iterations";
    case OcpQpStatus::kInfeasible:
      return "infeasible";
    case OcpQpStatus::kUnbounded:
      return "unbounded";
    case OcpQpStatus::kNumericalError:
      return "numerical_error";
  }
  return "unknown";
}

double ocpQpObjective(const OcpQp& qp, const OcpQpSolution& sol) {
  double f = 0.0;
  for (int k = 0; k <= qp.dims.N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const Eigen::VectorXd& x = sol.x[kk];
    const Eigen::VectorXd& u = sol.u[kk];
    f += 0.5 * x.dot(qp.Q[kk] * x) + 0.5 * u.dot(qp.R[kk] * u) + u.dot(qp.S[kk] * x) +
         qp.q[kk].dot(x) + qp.r[kk].dot(u);
    f += qp.soft[kk].dot(sol.s_lg[kk] + sol.s_ug[kk]);
    auto box = [&](const std::vector<Eigen::VectorXd>& rho, const std::vector<Eigen::VectorXd>& lo,
                   const std::vector<Eigen::VectorXd>& up) {
      if (rho.size() > kk && lo.size() > kk && up.size() > kk && rho[kk].size() > 0 &&
          rho[kk].size() == lo[kk].size() && rho[kk].size() == up[kk].size())
        f += rho[kk].dot(lo[kk] + up[kk]);
    };
    if (k > 0) box(qp.soft_x, sol.s_lbx, sol.s_ubx);
    box(qp.soft_u, sol.s_lbu, sol.s_ubu);
  }
  return f;
}

// One stage's iterate and work arrays. The one-sided inequalities of a stage are numbered
// i = 0..2M-1, M = nu + nx + ng: [lbu | lbx | lg | ubu | ubx | ug]; inequality i reads
// c_i = sgn_i a_i^T v - beta_i (+ s_i on soft rows) = t_i >= 0 with a_i a unit vector (boxes)
// or a row [C_r D_r], sgn = +1 (lower side, beta = lower bound) or -1 (beta = -upper bound).
struct OcpQpIpm::Stage {
  int nx = 0, nu = 0, ng = 0, nx1 = 0, M = 0;
  // iterate
  Eigen::VectorXd x, u, pi;  // pi: multiplier of the dynamics that define x (k >= 1)
  Eigen::VectorXd t, lam, s, nu_s;
  Eigen::Array<bool, Eigen::Dynamic, 1> active, is_soft;
  // hard equality (lower = upper bound): the lower slot carries it with a free multiplier y in
  // lam, no slack, and a primal-dual regularized Newton row a^T dv - delta dy = -r (the upper
  // slot is inactive)
  Eigen::Array<bool, Eigen::Dynamic, 1> is_eq;
  Eigen::VectorXd beta, rho;  // beta_i; rho_i of soft inequalities
  // residuals
  Eigen::VectorXd r_u, r_x, r_dyn, r_p, r_s, rc, rc2, gval;
  // Newton system
  Eigen::VectorXd W, geff, gnet;  // gnet: a net value per general row (scratch)
  Eigen::MatrixXd Rt, St, Qt;
  // sparsity of this QP's data, found once per solve: A's nonzero entries lie in its leading
  // a_rows x a_cols block (a carried input's zero rows and columns), general row r's nonzero
  // entries of C in columns [c_lo(r), c_hi(r)) and of D in [d_lo(r), d_hi(r)) (a path row does
  // not touch the inputs, a rate row only its input and the carried one)
  int a_rows = 0, a_cols = 0;
  Eigen::ArrayXi c_lo, c_hi, d_lo, d_hi;
  Eigen::VectorXd rt, qt;
  Eigen::MatrixXd P, L, K, Sb, Qb, PA, PB;
  Eigen::VectorXd p, kk, Pb, rb, qb, tmp_nx1, tmp_nu;
  // directions
  Eigen::VectorXd dx, du, dpi, dt, dlam, ds, dnu, adv, gdir;
  Eigen::VectorXd dt_aff, dlam_aff, ds_aff, dnu_aff;
  // the last iterate, restored if a step turns out non-finite
  Eigen::VectorXd bx, bu, bpi, bt, blam, bs, bnu;
  void backup() { bx = x, bu = u, bpi = pi, bt = t, blam = lam, bs = s, bnu = nu_s; }
  void restore() { x = bx, u = bu, pi = bpi, t = bt, lam = blam, s = bs, nu_s = bnu; }
};

OcpQpIpm::OcpQpIpm() = default;
OcpQpIpm::~OcpQpIpm() = default;
OcpQpIpm::OcpQpIpm(OcpQpIpm&&) noexcept = default;
OcpQpIpm& OcpQpIpm::operator=(OcpQpIpm&&) noexcept = default;

OcpQpIpm::OcpQpIpm(const OcpQpDims& dims, const OcpQpSettings& settings) {
  setup(dims, settings);
}

void OcpQpIpm::setup(const OcpQpDims& dims, const OcpQpSettings& settings) {
  checkDims(dims);
  for (int k = 0; k < dims.N; ++k)
    if (dims.nx[static_cast<std::size_t>(k + 1)] < 0)
      throw std::invalid_argument("ocp qp: bad state dimension");
  dims_ = dims;
  settings_ = settings;
  st_.assign(static_cast<std::size_t>(dims.N + 1), Stage{});
  for (int k = 0; k <= dims.N; ++k) {
    Stage& s = st_[static_cast<std::size_t>(k)];
    s.nx = dims.nx[static_cast<std::size_t>(k)];
    s.nu = dims.nu[static_cast<std::size_t>(k)];
    s.ng = dims.ng[static_cast<std::size_t>(k)];
    s.nx1 = k < dims.N ? dims.nx[static_cast<std::size_t>(k + 1)] : 0;
    s.M = s.nu + s.nx + s.ng;
    const int nI = 2 * s.M;
    s.x.setZero(s.nx), s.u.setZero(s.nu), s.pi.setZero(s.nx);
    for (Eigen::VectorXd* v :
         {&s.t,   &s.lam, &s.s,   &s.nu_s,   &s.beta,     &s.rho,    &s.r_p,
          &s.r_s, &s.rc,  &s.rc2, &s.W,      &s.geff,     &s.dt,     &s.dlam,
          &s.ds,  &s.dnu, &s.adv, &s.dt_aff, &s.dlam_aff, &s.ds_aff, &s.dnu_aff})
      v->setZero(nI);
    s.active.setConstant(nI, false);
    s.is_soft.setConstant(nI, false);
    s.is_eq.setConstant(nI, false);
    s.r_u.setZero(s.nu), s.r_x.setZero(s.nx), s.r_dyn.setZero(s.nx1);
    s.gval.setZero(s.ng), s.gdir.setZero(s.ng), s.gnet.setZero(s.ng);
    s.Rt.setZero(s.nu, s.nu), s.St.setZero(s.nu, s.nx), s.Qt.setZero(s.nx, s.nx);
    s.c_lo.setZero(s.ng), s.c_hi.setZero(s.ng), s.d_lo.setZero(s.ng), s.d_hi.setZero(s.ng);
    s.rt.setZero(s.nu), s.qt.setZero(s.nx);
    s.P.setZero(s.nx, s.nx), s.L.setZero(s.nu, s.nu), s.K.setZero(s.nu, s.nx);
    s.Sb.setZero(s.nu, s.nx), s.Qb.setZero(s.nx, s.nx);
    s.PA.setZero(s.nx1, s.nx), s.PB.setZero(s.nx1, s.nu);
    s.p.setZero(s.nx), s.kk.setZero(s.nu), s.Pb.setZero(s.nx1), s.rb.setZero(s.nu);
    s.qb.setZero(s.nx), s.tmp_nx1.setZero(s.nx1), s.tmp_nu.setZero(s.nu);
    s.dx.setZero(s.nx), s.du.setZero(s.nu), s.dpi.setZero(s.nx);
    s.bx.setZero(s.nx), s.bu.setZero(s.nu), s.bpi.setZero(s.nx);
    for (Eigen::VectorXd* v : {&s.bt, &s.blam, &s.bs, &s.bnu}) v->setZero(nI);
  }
}

namespace {

// In-place Cholesky of the lower triangle of A (A = L L^T); a pivot below `floor` (relative)
// is replaced by it, which regularizes a singular direction instead of failing. Returns false
// on a non-finite entry.
bool choleskyInPlace(Eigen::MatrixXd& A, double floor) {
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index c = 0; c < j; ++c) d -= A(j, c) * A(j, c);
    const double lim = floor * (1.0 + std::abs(A(j, j)));
    if (!std::isfinite(d)) return false;
    if (d < lim) d = lim;
    const double ljj = std::sqrt(d);
    A(j, j) = ljj;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = A(i, j);
      for (Eigen::Index c = 0; c < j; ++c) v -= A(i, c) * A(j, c);
      A(i, j) = v / ljj;
    }
  }
  return true;
}

// X <- (L L^T)^-1 X for the Cholesky factor in the lower triangle of L.
template <class Mat>
void cholSolveInPlace(const Eigen::MatrixXd& L, Mat& X) {
  const Eigen::Index n = L.rows();
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) {
      double v = X(i, c);
      for (Eigen::Index j = 0; j < i; ++j) v -= L(i, j) * X(j, c);
      X(i, c) = v / L(i, i);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      double v = X(i, c);
      for (Eigen::Index j = i + 1; j < n; ++j) v -= L(j, i) * X(j, c);
      X(i, c) = v / L(i, i);
    }
  }
}

}  // namespace

// Slot j (of M = nu + nx + ng) of a stage's stacked [u; x; C x + D u]: an input, a state or a
// general row value.
double OcpQpIpm::slotValue(const Stage& s, int j, const Eigen::VectorXd& u,
                           const Eigen::VectorXd& x, const Eigen::VectorXd& g) {
  if (j < s.nu) return u(j);
  if (j < s.nu + s.nx) return x(j - s.nu);
  return g(j - s.nu - s.nx);
}

// Residuals of the current iterate (stationarity, dynamics, inequalities) and the values
// a_i^T v of every inequality.
void OcpQpIpm::computeResiduals(const OcpQp& qp) {
  const int N = dims_.N;
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    // stationarity without the inequality terms
    s.r_u.noalias() = qp.R[kk] * s.u;
    s.r_u.noalias() += qp.S[kk] * s.x;
    s.r_u += qp.r[kk];
    s.r_x.noalias() = qp.Q[kk] * s.x;
    s.r_x.noalias() += qp.S[kk].transpose() * s.u;
    s.r_x += qp.q[kk];
    s.r_x -= s.pi;
    if (k < N) {
      const Stage& n1 = st_[kk + 1];
      s.r_u.noalias() += qp.B[kk].transpose() * n1.pi;
      s.r_x.noalias() += qp.A[kk].transpose() * n1.pi;
      s.r_dyn.noalias() = qp.A[kk] * s.x;
      s.r_dyn.noalias() += qp.B[kk] * s.u;
      s.r_dyn += qp.b[kk] - n1.x;
    }
    s.gval.noalias() = qp.C[kk] * s.x;
    s.gval.noalias() += qp.D[kk] * s.u;
    const int M = s.M;
    for (int i = 0; i < 2 * M; ++i) {
      if (!s.active(i)) continue;
      const int j = i % M;
      const double sgn = i < M ? 1.0 : -1.0;
      const double av = slotValue(s, j, s.u, s.x, s.gval);
      s.r_p(i) = sgn * av - s.beta(i) + (s.is_soft(i) ? s.s(i) : 0.0) - (s.is_eq(i) ? 0.0 : s.t(i));
      const double sl = sgn * s.lam(i);
      if (j < s.nu)
        s.r_u(j) -= sl;
      else if (j < s.nu + s.nx)
        s.r_x(j - s.nu) -= sl;
      if (s.is_soft(i)) s.r_s(i) = s.rho(i) - s.lam(i) - s.nu_s(i);
    }
    // general rows: - C^T (lam_lg - lam_ug), - D^T (...)
    if (s.ng > 0) {
      for (int r = 0; r < s.ng; ++r) {
        const int il = s.nu + s.nx + r, iu = M + il;
        s.gnet(r) = (s.active(il) ? s.lam(il) : 0.0) - (s.active(iu) ? s.lam(iu) : 0.0);
      }
      s.r_x.noalias() -= qp.C[kk].transpose() * s.gnet;
      s.r_u.noalias() -= qp.D[kk].transpose() * s.gnet;
    }
    if (k == 0) s.r_x.setZero();  // x_0 is fixed: no stationarity condition
  }
}

// Riccati factorization of the reduced Newton matrix for the current weights W.
bool OcpQpIpm::factorize(const OcpQp& qp) {
  const int N = dims_.N;
  for (int k = N; k >= 0; --k) {
    Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    const int M = s.M;
    // reduced Hessian: H + sum W a a^T
    s.Rt = qp.R[kk];
    s.St = qp.S[kk];
    s.Qt = qp.Q[kk];
    for (int j = 0; j < s.nu; ++j) s.Rt(j, j) += s.W(j) + s.W(M + j);
    for (int j = 0; j < s.nx; ++j) s.Qt(j, j) += s.W(s.nu + j) + s.W(M + s.nu + j);
    if (s.ng > 0) {
      // [Qt St^T; St Rt] += sum_r w_r [c_r; d_r] [c_r; d_r]^T, each row over its nonzero spans
      const Eigen::MatrixXd& C = qp.C[kk];
      const Eigen::MatrixXd& D = qp.D[kk];
      for (int r = 0; r < s.ng; ++r) {
        const double w = s.W(s.nu + s.nx + r) + s.W(M + s.nu + s.nx + r);
        if (w == 0.0) continue;
        const int c0 = s.c_lo(r), c1 = s.c_hi(r), d0 = s.d_lo(r), d1 = s.d_hi(r);
        for (int j = c0; j < c1; ++j) {
          const double wc = w * C(r, j);
          for (int i = c0; i < c1; ++i) s.Qt(i, j) += wc * C(r, i);
          for (int i = d0; i < d1; ++i) s.St(i, j) += wc * D(r, i);
        }
        for (int j = d0; j < d1; ++j) {
          const double wd = w * D(r, j);
          for (int i = d0; i < d1; ++i) s.Rt(i, j) += wd * D(r, i);
        }
      }
    }
    // Rbar = Rt + B^T P B, Sbar = St + B^T P A, Qbar = Qt + A^T P A: A over its nonzero block
    // (small products: coefficient-based, lazyProduct, without GEMM's blocking and packing)
    s.L = s.Rt;
    s.Sb = s.St;
    s.Qb = s.Qt;
    if (k < N) {
      const Stage& n1 = st_[kk + 1];
      const int ra = s.a_rows, ca = s.a_cols;
      const auto A = qp.A[kk].topLeftCorner(ra, ca);
      auto PA = s.PA.leftCols(ca);
      PA.noalias() = n1.P.leftCols(ra).lazyProduct(A);
      s.PB.noalias() = n1.P.lazyProduct(qp.B[kk]);
      s.L.noalias() += qp.B[kk].transpose().lazyProduct(s.PB);
      s.Sb.leftCols(ca).noalias() += qp.B[kk].transpose().lazyProduct(PA);
      if (k > 0) s.Qb.topLeftCorner(ca, ca).noalias() += A.transpose().lazyProduct(PA.topRows(ra));
    }
    for (int j = 0; j < s.nu; ++j) s.L(j, j) += settings_.regularization;
    if (!choleskyInPlace(s.L, 1e-14)) return false;
    // K = -Rbar^-1 Sbar; P = Qbar + Sbar^T K
    s.K = s.Sb;
    cholSolveInPlace(s.L, s.K);
    s.K = -s.K;
    if (k > 0) {
      s.P = s.Qb;
      s.P.noalias() += s.Sb.transpose().lazyProduct(s.K);
      for (int i = 0; i < s.nx; ++i)
        for (int j = 0; j < i; ++j) {
          const double v = 0.5 * (s.P(i, j) + s.P(j, i));
          s.P(i, j) = v;
          s.P(j, i) = v;
        }
      if (!s.P.allFinite()) return false;
    }
  }
  return true;
}

// Stage k's right-hand sides of the weights: geff per inequality, then the reduced gradient
// rt, qt (with the general rows' net geff through C^T and D^T).
void OcpQpIpm::reducedGradient(const OcpQp& qp, int k) {
  Stage& s = st_[static_cast<std::size_t>(k)];
  const auto kk = static_cast<std::size_t>(k);
  const int M = s.M;
  s.rt = s.r_u;
  s.qt = s.r_x;
  for (int i = 0; i < 2 * M; ++i) {
    if (!s.active(i)) {
      s.geff(i) = 0.0;
      continue;
    }
    if (s.is_eq(i)) {
      s.geff(i) = s.r_p(i) / settings_.equality_regularization;
      const int je = i % M;
      const double ge = s.geff(i);
      if (je < s.nu)
        s.rt(je) += ge;
      else if (je < s.nu + s.nx)
        s.qt(je - s.nu) += ge;
      continue;
    }
    const double W1 = s.lam(i) / s.t(i);
    const double rt = (s.rc(i) + s.lam(i) * s.r_p(i)) / s.t(i);
    if (s.is_soft(i)) {
      const double W2 = s.nu_s(i) / s.s(i);
      const double c = s.r_s(i) + rt + s.rc2(i) / s.s(i);
      s.geff(i) = rt - W1 * c / (W1 + W2);
    } else {
      s.geff(i) = rt;
    }
    const int j = i % M;
    const double g = (i < M ? 1.0 : -1.0) * s.geff(i);
    if (j < s.nu)
      s.rt(j) += g;
    else if (j < s.nu + s.nx)
      s.qt(j - s.nu) += g;
  }
  if (s.ng > 0) {
    for (int r = 0; r < s.ng; ++r) {
      const int il = s.nu + s.nx + r, iu = M + il;
      s.gnet(r) = s.geff(il) - s.geff(iu);
    }
    s.qt.noalias() += qp.C[kk].transpose() * s.gnet;
    s.rt.noalias() += qp.D[kk].transpose() * s.gnet;
  }
}

// Stage k of the backward vector sweep (stage k + 1 done): rbar = rt + B^T (p + P b),
// qbar = qt + A^T (p + P b), the feedforward kk = -Rbar^-1 rbar and p = qbar + K^T rbar.
void OcpQpIpm::backwardVectorStep(const OcpQp& qp, int k) {
  const int N = dims_.N;
  Stage& s = st_[static_cast<std::size_t>(k)];
  const auto kk = static_cast<std::size_t>(k);
  s.rb = s.rt;
  s.qb = s.qt;
  if (k < N) {
    const Stage& n1 = st_[kk + 1];
    s.Pb = n1.p;
    s.Pb.noalias() += n1.P * s.r_dyn;
    s.rb.noalias() += qp.B[kk].transpose() * s.Pb;
    if (k > 0) s.qb.noalias() += qp.A[kk].transpose() * s.Pb;
  }
  s.kk = s.rb;
  cholSolveInPlace(s.L, s.kk);
  s.kk = -s.kk;
  if (k > 0) {
    s.p = s.qb;
    s.p.noalias() += s.K.transpose() * s.rb;
  }
}

// Stage k's inequality directions from its du, dx: the slots' values, then dlam, dt, ds, dnu.
void OcpQpIpm::inequalityDirections(const OcpQp& qp, int k) {
  Stage& s = st_[static_cast<std::size_t>(k)];
  const auto kk = static_cast<std::size_t>(k);
  s.gdir.noalias() = qp.C[kk] * s.dx;
  s.gdir.noalias() += qp.D[kk] * s.du;
  const int M = s.M;
  for (int i = 0; i < 2 * M; ++i) {
    if (!s.active(i)) continue;
    const int j = i % M;
    const double sgn = i < M ? 1.0 : -1.0;
    const double ad = sgn * slotValue(s, j, s.du, s.dx, s.gdir);
    s.adv(i) = ad;
    if (s.is_eq(i)) {
      s.dlam(i) = -(ad + s.r_p(i)) / settings_.equality_regularization;
      s.dt(i) = s.ds(i) = s.dnu(i) = 0.0;
      continue;
    }
    const double W1 = s.lam(i) / s.t(i);
    const double rt = (s.rc(i) + s.lam(i) * s.r_p(i)) / s.t(i);
    if (s.is_soft(i)) {
      const double W2 = s.nu_s(i) / s.s(i);
      const double c = s.r_s(i) + rt + s.rc2(i) / s.s(i);
      s.ds(i) = -(c + W1 * ad) / (W1 + W2);
      s.dnu(i) = -(s.rc2(i) + s.nu_s(i) * s.ds(i)) / s.s(i);
    } else {
      s.ds(i) = 0.0;
      s.dnu(i) = 0.0;
    }
    s.dt(i) = ad + s.ds(i) + s.r_p(i);
    s.dlam(i) = -(s.rc(i) + s.lam(i) * s.dt(i)) / s.t(i);
  }
}

// Solves the Newton system for the complementarity right-hand sides rc, rc2 already set and
// recovers every direction.
void OcpQpIpm::solveDirection(const OcpQp& qp, bool /*corrector*/, double /*sigma_mu*/) {
  const int N = dims_.N;
  // backward: each stage's reduced gradient, then its step of the vector sweep
  for (int k = N; k >= 0; --k) {
    reducedGradient(qp, k);
    backwardVectorStep(qp, k);
  }
  // forward sweep
  st_[0].dx.setZero();
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    s.du = s.kk;
    s.du.noalias() += s.K * s.dx;
    if (k < N) {
      Stage& n1 = st_[kk + 1];
      n1.dx = s.r_dyn;
      n1.dx.noalias() += qp.A[kk] * s.dx;
      n1.dx.noalias() += qp.B[kk] * s.du;
      n1.dpi = n1.p;
      n1.dpi.noalias() += n1.P * n1.dx;
    }
    inequalityDirections(qp, k);
  }
}

// Largest step in (0, 1] keeping t, lam, s, nu nonnegative.
double OcpQpIpm::maxStep() const {
  double a = 1.0;
  auto limit = [&a](double v, double dv) {
    if (dv < 0.0) a = std::min(a, -v / dv);
  };
  for (const Stage& s : st_)
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i) || s.is_eq(i)) continue;
      limit(s.t(i), s.dt(i));
      limit(s.lam(i), s.dlam(i));
      if (s.is_soft(i)) {
        limit(s.s(i), s.ds(i));
        limit(s.nu_s(i), s.dnu(i));
      }
    }
  return a;
}

double OcpQpIpm::objectiveValue(const OcpQp& qp) const {
  double f = 0.0;
  for (int k = 0; k <= dims_.N; ++k) {
    const Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    for (int i = 0; i < s.nx; ++i) {
      f += qp.q[kk](i) * s.x(i);
      for (int j = 0; j < s.nx; ++j) f += 0.5 * s.x(i) * qp.Q[kk](i, j) * s.x(j);
    }
    for (int i = 0; i < s.nu; ++i) {
      f += qp.r[kk](i) * s.u(i);
      for (int j = 0; j < s.nu; ++j) f += 0.5 * s.u(i) * qp.R[kk](i, j) * s.u(j);
      for (int j = 0; j < s.nx; ++j) f += s.u(i) * qp.S[kk](i, j) * s.x(j);
    }
    for (int i = 0; i < 2 * s.M; ++i)
      if (s.active(i) && s.is_soft(i)) f += s.rho(i) * s.s(i);
  }
  return f;
}

// The last primal direction d = (du, dx) as a ray of unbounded descent: H d = 0, g^T d < 0,
// homogeneous dynamics and every inequality nondecreasing along d (relative tolerances).
bool OcpQpIpm::unboundedDirection(const OcpQp& qp) const {
  double dn = 0.0;
  for (const Stage& s : st_) dn = std::max({dn, infNorm(s.dx), infNorm(s.du)});
  if (!(dn > 0.0) || !std::isfinite(dn)) return false;
  const double tol = 1e-6;
  double slope = 0.0, hscale = 1.0;
  for (int k = 0; k <= dims_.N; ++k) {
    const Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    const double c = 1.0 / dn;
    hscale = std::max({hscale, qp.Q[kk].size() ? qp.Q[kk].cwiseAbs().maxCoeff() : 0.0,
                       qp.R[kk].size() ? qp.R[kk].cwiseAbs().maxCoeff() : 0.0});
    for (int i = 0; i < s.nu; ++i) {
      double h = 0.0;
      for (int j = 0; j < s.nu; ++j) h += qp.R[kk](i, j) * s.du(j) * c;
      for (int j = 0; j < s.nx; ++j) h += qp.S[kk](i, j) * s.dx(j) * c;
      if (std::abs(h) > tol * hscale) return false;
      slope += qp.r[kk](i) * s.du(i) * c;
    }
    for (int i = 0; i < s.nx; ++i) {
      double h = 0.0;
      for (int j = 0; j < s.nx; ++j) h += qp.Q[kk](i, j) * s.dx(j) * c;
      for (int j = 0; j < s.nu; ++j) h += qp.S[kk](j, i) * s.du(j) * c;
      if (std::abs(h) > tol * hscale) return false;
      slope += qp.q[kk](i) * s.dx(i) * c;
    }
    if (k < dims_.N) {
      const Stage& n1 = st_[kk + 1];
      for (int i = 0; i < s.nx1; ++i) {
        double e = -n1.dx(i) * c;
        for (int j = 0; j < s.nx; ++j) e += qp.A[kk](i, j) * s.dx(j) * c;
        for (int j = 0; j < s.nu; ++j) e += qp.B[kk](i, j) * s.du(j) * c;
        if (std::abs(e) > tol) return false;  // a ray keeps the dynamics homogeneous
      }
    }
    for (int i = 0; i < 2 * s.M; ++i)
      if (s.active(i) && !s.is_soft(i) &&
          (s.adv(i) * c < -tol || (s.is_eq(i) && std::abs(s.adv(i) * c) > tol)))
        return false;
  }
  return slope < -tol;
}

// Farkas certificate from diverging multipliers: with y = (lam, pi) / |y|, the inequality and
// dynamics terms of the stationarity cancel (sum lam a + E^T pi = 0) while
// lam^T beta + pi^T e > 0, which no feasible point allows.
bool OcpQpIpm::infeasibilityCertificate(const OcpQp& qp) const {
  double yn = 0.0;
  for (const Stage& s : st_) {
    yn = std::max(yn, infNorm(s.pi));
    for (int i = 0; i < 2 * s.M; ++i)
      if (s.active(i)) yn = std::max(yn, std::abs(s.lam(i)));
  }
  if (!(yn > 0.0) || !std::isfinite(yn)) return false;
  const double c = 1.0 / yn;
  const double tol = 1e-6;
  double value = 0.0;
  for (int k = 0; k <= dims_.N; ++k) {
    const Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    const int M = s.M;
    // u rows: sum_i sgn lam a_u + B^T pi_{k+1} ; x rows (k >= 1): ... + A^T pi_{k+1} - pi_k
    for (int j = 0; j < s.nu; ++j) {
      double v = 0.0;
      if (s.active(j)) v += s.lam(j);
      if (s.active(M + j)) v -= s.lam(M + j);
      for (int r = 0; r < s.ng; ++r) {
        const int il = s.nu + s.nx + r, iu = M + il;
        v += qp.D[kk](r, j) * ((s.active(il) ? s.lam(il) : 0.0) - (s.active(iu) ? s.lam(iu) : 0.0));
      }
      if (k < dims_.N) v -= qp.B[kk].col(j).dot(st_[kk + 1].pi);
      if (std::abs(v * c) > tol) return false;
    }
    if (k > 0)
      for (int j = 0; j < s.nx; ++j) {
        double v = 0.0;
        if (s.active(s.nu + j)) v += s.lam(s.nu + j);
        if (s.active(M + s.nu + j)) v -= s.lam(M + s.nu + j);
        for (int r = 0; r < s.ng; ++r) {
          const int il = s.nu + s.nx + r, iu = M + il;
          v += qp.C[kk](r, j) *
               ((s.active(il) ? s.lam(il) : 0.0) - (s.active(iu) ? s.lam(iu) : 0.0));
        }
        if (k < dims_.N) v -= qp.A[kk].col(j).dot(st_[kk + 1].pi);
        v += s.pi(j);
        if (std::abs(v * c) > tol) return false;
      }
    for (int i = 0; i < 2 * M; ++i) {
      if (!s.active(i)) continue;
      double beta = s.beta(i);
      if (k == 0) {  // x_0 is a constant: its part of a general row moves into beta
        const int j = i % M;
        if (j >= s.nu + s.nx) {
          const double sgn = i < M ? 1.0 : -1.0;
          beta -= sgn * qp.C[kk].row(j - s.nu - s.nx).dot(qp.x0);
        }
      }
      value += s.lam(i) * c * beta;
    }
    if (k < dims_.N) {
      const Stage& n1 = st_[kk + 1];
      for (int i = 0; i < s.nx1; ++i) {
        double e = qp.b[kk](i);
        if (k == 0) e += qp.A[kk].row(i).dot(qp.x0);
        value += n1.pi(i) * c * e;
      }
    }
  }
  return value > tol;
}

// The data's scales for the relative stopping tests that need no iterate: 1 + |x0| for the
// dynamics and the largest entries of [C D] and [A B], which scale the multiplier terms of the
// stationarity (the other scales start at 1 and grow in initialiseIterate).
OcpQpIpm::DataScales OcpQpIpm::dataScales(const OcpQp& qp) const {
  const int N = dims_.N;
  DataScales sc;
  sc.eq = infNorm(qp.x0) + 1.0;
  for (int k = 0; k <= N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (qp.C[kk].size() > 0) sc.mat_c = std::max(sc.mat_c, qp.C[kk].cwiseAbs().maxCoeff());
    if (qp.D[kk].size() > 0) sc.mat_c = std::max(sc.mat_c, qp.D[kk].cwiseAbs().maxCoeff());
    if (k < N && qp.A[kk].size() > 0) sc.mat_a = std::max(sc.mat_a, qp.A[kk].cwiseAbs().maxCoeff());
    if (k < N && qp.B[kk].size() > 0) sc.mat_a = std::max(sc.mat_a, qp.B[kk].cwiseAbs().maxCoeff());
  }
  return sc;
}

// The data's sparsity for the factorization (Stage::a_rows, a_cols, c_lo, c_hi, d_lo, d_hi):
// A's nonzero block and each general row's nonzero spans of C and D.
void OcpQpIpm::findSparsity(const OcpQp& qp) {
  const int N = dims_.N;
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    s.a_rows = s.a_cols = 0;
    if (k < N)
      for (Eigen::Index c = 0; c < qp.A[kk].cols(); ++c)
        for (Eigen::Index r = 0; r < qp.A[kk].rows(); ++r)
          if (qp.A[kk](r, c) != 0.0) {
            s.a_rows = std::max(s.a_rows, static_cast<int>(r) + 1);
            s.a_cols = static_cast<int>(c) + 1;
          }
    for (int r = 0; r < s.ng; ++r) {
      auto span = [r](const Eigen::MatrixXd& X, int& lo, int& hi) {
        lo = static_cast<int>(X.cols());
        hi = 0;
        for (Eigen::Index c = 0; c < X.cols(); ++c)
          if (X(r, c) != 0.0) {
            lo = std::min(lo, static_cast<int>(c));
            hi = static_cast<int>(c) + 1;
          }
        if (hi == 0) lo = 0;
      };
      span(qp.C[kk], s.c_lo(r), s.c_hi(r));
      span(qp.D[kk], s.d_lo(r), s.d_hi(r));
    }
  }
}

// The initial iterate: x by the dynamics with u = 0, pi = 0, every inequality slot classified
// (initialiseSlots) and its slacks and multipliers set (initialiseSlacks); counts n_ineq_ and
// grows the scales of the stationarity, the dynamics, the inequalities and the penalties.
void OcpQpIpm::initialiseIterate(const OcpQp& qp, DataScales& sc) {
  const int N = dims_.N;
  int n_comp = 0;
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    if (k == 0) s.x = qp.x0;
    s.u.setZero();
    if (k < N) {
      Stage& n1 = st_[kk + 1];
      n1.x.noalias() = qp.A[kk] * s.x;
      n1.x += qp.b[kk];
      sc.eq = std::max(sc.eq, 1.0 + infNorm(qp.b[kk]));
    }
    s.pi.setZero();
    sc.stat = std::max({sc.stat, 1.0 + infNorm(qp.q[kk]), 1.0 + infNorm(qp.r[kk])});
    n_comp += initialiseSlots(qp, k, sc);
    // general rows at stage 0 act on x = x0 (a constant: dx_0 = 0) and on u_0
  }
  n_ineq_ = n_comp;
  initialiseSlacks(qp);
}

// Classifies the inequality slots of stage k (active: a finite bound; soft: a positive
// penalty; equality: a hard row or bound with equal sides, carried by the lower slot), sets
// beta, rho and the inactive slots' values, and grows the inequality and penalty scales.
// Returns the number of complementarity pairs of the stage (a soft slot has two).
int OcpQpIpm::initialiseSlots(const OcpQp& qp, int k, DataScales& sc) {
  Stage& s = st_[static_cast<std::size_t>(k)];
  const auto kk = static_cast<std::size_t>(k);
  const int M = s.M;
  int n_comp = 0;
  for (int i = 0; i < 2 * M; ++i) {
    const int j = i % M;
    const bool lower = i < M;
    double bound;
    bool soft = false;
    double rho = 0.0;  // the L1 penalty of a soft slot
    if (j < s.nu) {
      bound = lower ? qp.lbu[kk](j) : qp.ubu[kk](j);
      rho = softOf(qp.soft_u, kk, j);
    } else if (j < s.nu + s.nx) {
      bound =
          k == 0 ? (lower ? -kInf : kInf) : (lower ? qp.lbx[kk](j - s.nu) : qp.ubx[kk](j - s.nu));
      if (k > 0) rho = softOf(qp.soft_x, kk, j - s.nu);
    } else {
      const int r = j - s.nu - s.nx;
      bound = lower ? qp.lg[kk](r) : qp.ug[kk](r);
      rho = qp.soft[kk](r);
    }
    soft = rho > 0.0;
    if (std::isnan(bound)) throw std::invalid_argument("ocp qp: NaN bound");
    s.active(i) = std::isfinite(bound);
    s.is_soft(i) = s.active(i) && soft;
    // a hard two-sided constraint with equal sides is an equality, carried by the lower slot
    s.is_eq(i) = false;
    if (s.active(i) && !soft) {
      double other;
      if (j < s.nu)
        other = lower ? qp.ubu[kk](j) : qp.lbu[kk](j);
      else if (j < s.nu + s.nx)
        other = lower ? qp.ubx[kk](j - s.nu) : qp.lbx[kk](j - s.nu);
      else
        other = lower ? qp.ug[kk](j - s.nu - s.nx) : qp.lg[kk](j - s.nu - s.nx);
      if (other == bound) {
        if (lower) {
          s.is_eq(i) = true;
        } else {
          s.active(i) = false;  // the lower slot has it
        }
      }
    }
    if (!s.active(i)) {
      s.t(i) = 1.0, s.lam(i) = 0.0, s.s(i) = 1.0, s.nu_s(i) = 0.0, s.W(i) = 0.0, s.r_p(i) = 0.0;
      s.r_s(i) = 0.0, s.dt(i) = s.dlam(i) = s.ds(i) = s.dnu(i) = s.adv(i) = 0.0;
      continue;
    }
    if (!s.is_eq(i)) ++n_comp;
    if (s.is_soft(i)) {
      ++n_comp;
      s.rho(i) = rho;
      sc.rho = std::max(sc.rho, 1.0 + s.rho(i));
    }
    s.beta(i) = lower ? bound : -bound;
    s.t(i) = 0.0;  // r_p below is then the constraint value at the initial point
    s.s(i) = 0.0;
    sc.in = std::max(sc.in, 1.0 + std::abs(bound));
  }
  return n_comp;
}

// Slacks and multipliers of the active inequalities from the initial primal point: t (and s
// of a soft slot) covers the constraint value, at least init_slack, lam = init_slack and nu
// balances the penalty; an equality's multiplier starts at 0.
void OcpQpIpm::initialiseSlacks(const OcpQp& qp) {
  const OcpQpSettings& cfg = settings_;
  computeResiduals(qp);
  for (Stage& s : st_)
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i)) continue;
      const double c = s.r_p(i) + s.t(i);  // constraint value at the initial point (s = 0)
      if (s.is_eq(i)) {
        s.t(i) = 1.0;  // unused
        s.lam(i) = 0.0;
        continue;
      }
      if (s.is_soft(i)) {
        s.s(i) = std::max(cfg.init_slack, -c + cfg.init_slack);
        s.nu_s(i) = std::max(s.rho(i) - cfg.init_slack, cfg.init_slack);  // rho - lam - nu = 0
        s.t(i) = std::max(c + s.s(i), cfg.init_slack);
      } else {
        s.t(i) = std::max(c, cfg.init_slack);
      }
      s.lam(i) = cfg.init_slack;
    }
}

// Norms of the residuals that computeResiduals left in the stages, the mean complementarity
// and the largest primal values and multipliers (stat_scale is left to the caller).
OcpQpIpm::IterateMeasures OcpQpIpm::measureIterate() const {
  IterateMeasures m;
  double comp = 0.0;
  for (const Stage& s : st_) {
    m.rs = std::max({m.rs, infNorm(s.r_u), infNorm(s.r_x)});
    m.re = std::max(m.re, infNorm(s.r_dyn));
    m.vmax = std::max({m.vmax, infNorm(s.x), infNorm(s.u)});
    m.pmax = std::max(m.pmax, infNorm(s.pi));
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i)) continue;
      m.ri = std::max(m.ri, std::abs(s.r_p(i)));
      m.lmax = std::max(m.lmax, std::abs(s.lam(i)));
      if (s.is_eq(i)) {
        m.lnet = std::max(m.lnet, std::abs(s.lam(i)));
        continue;
      }
      comp += s.lam(i) * s.t(i);
      if (i < s.M)
        m.lnet = std::max(m.lnet, std::abs(s.lam(i) - (s.active(s.M + i) ? s.lam(s.M + i) : 0.0)));
      else if (!s.active(i - s.M))
        m.lnet = std::max(m.lnet, s.lam(i));
      if (s.is_soft(i)) {
        m.rs = std::max(m.rs, std::abs(s.r_s(i)));
        comp += s.nu_s(i) * s.s(i);
      }
    }
  }
  m.mu = n_ineq_ > 0 ? comp / n_ineq_ : 0.0;
  return m;
}

// The iteration count, residuals and scales of iterate `it` into `res`.
void OcpQpIpm::recordIterate(int it, const IterateMeasures& m, const DataScales& sc,
                             OcpQpResult& res) const {
  res.iterations = it;
  res.res_stationarity = m.rs;
  res.res_equality = m.re;
  res.res_inequality = m.ri;
  res.mu = m.mu;
  res.scale_stationarity = m.stat_scale;
  res.scale_equality = sc.eq;
  res.scale_inequality = sc.in;
  res.scale_complementarity = sc.stat;
}

// Whether every residual is within `factor` times its tolerance times its scale.
bool OcpQpIpm::withinTolerances(const IterateMeasures& m, const DataScales& sc,
                                double factor) const {
  const OcpQpSettings& cfg = settings_;
  return m.rs <= factor * cfg.tol_stationarity * m.stat_scale &&
         m.re <= factor * cfg.tol_equality * sc.eq && m.ri <= factor * cfg.tol_inequality * sc.in &&
         m.mu <= factor * cfg.tol_complementarity * sc.stat;
}

// The tests that end the iteration at iterate `it`, in order: converged (kSolved; kAcceptable
// with 1e4 times the tolerances after a restored step), a restored iterate that is not
// (kNumericalError), infeasible or unbounded (detectInfeasibleOrUnbounded), the iteration
// limit (kInfeasible with a certificate, else `status` is kept). True when it ends.
bool OcpQpIpm::terminationTest(const OcpQp& qp, int it, bool restored, const IterateMeasures& m,
                               const DataScales& sc, OcpQpStatus& status) const {
  if (withinTolerances(m, sc, restored ? 1e4 : 1.0)) {
    status = restored ? OcpQpStatus::kAcceptable : OcpQpStatus::kSolved;
    return true;
  }
  if (restored) {
    status = OcpQpStatus::kNumericalError;
    return true;
  }
  if (detectInfeasibleOrUnbounded(qp, it, m, sc, status)) return true;
  if (it >= settings_.max_iterations) {
    if (infeasibilityCertificate(qp)) status = OcpQpStatus::kInfeasible;
    return true;
  }
  return false;
}

// Diverging multipliers with a Farkas certificate: kInfeasible; diverging primal variables
// (after the first iterate): kUnbounded with a ray of unbounded descent, else
// kNumericalError. True when either ends the iteration.
bool OcpQpIpm::detectInfeasibleOrUnbounded(const OcpQp& qp, int it, const IterateMeasures& m,
                                           const DataScales& sc, OcpQpStatus& status) const {
  if (m.lmax > 1e-5 * settings_.divergence * sc.stat && infeasibilityCertificate(qp)) {
    status = OcpQpStatus::kInfeasible;
    return true;
  }
  if (it > 0 && m.vmax > settings_.divergence) {
    status = unboundedDirection(qp) ? OcpQpStatus::kUnbounded : OcpQpStatus::kNumericalError;
    return true;
  }
  return false;
}

// The barrier weights W of the Newton matrix: lam / t, combined in series with nu / s on a
// soft slot, 1 / equality_regularization on an equality.
void OcpQpIpm::newtonWeights() {
  for (Stage& s : st_)
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i)) continue;
      if (s.is_eq(i)) {
        s.W(i) = 1.0 / settings_.equality_regularization;
        continue;
      }
      const double W1 = s.lam(i) / s.t(i);
      if (s.is_soft(i)) {
        const double W2 = s.nu_s(i) / s.s(i);
        s.W(i) = W1 * W2 / (W1 + W2);
      } else {
        s.W(i) = W1;
      }
    }
}

// Predictor: the affine-scaling direction (complementarity right-hand sides lam t and nu s).
void OcpQpIpm::predictorDirection(const OcpQp& qp) {
  for (Stage& s : st_)
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i) || s.is_eq(i)) continue;
      s.rc(i) = s.lam(i) * s.t(i);
      s.rc2(i) = s.is_soft(i) ? s.nu_s(i) * s.s(i) : 0.0;
    }
  solveDirection(qp, false, 0.0);
}

// Corrector (Mehrotra): the centring target sigma mu from the predictor's complementarity
// after its longest step (kept central while stationarity or feasibility lag far behind), and
// the direction with centring plus the predictor's second-order term. Needs n_ineq_ > 0.
void OcpQpIpm::correctorDirection(const OcpQp& qp, const IterateMeasures& m, const DataScales& sc) {
  const double a_aff = maxStep();
  double comp_aff = 0.0;
  for (Stage& s : st_)
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i) || s.is_eq(i)) continue;
      comp_aff += (s.lam(i) + a_aff * s.dlam(i)) * (s.t(i) + a_aff * s.dt(i));
      if (s.is_soft(i)) comp_aff += (s.nu_s(i) + a_aff * s.dnu(i)) * (s.s(i) + a_aff * s.ds(i));
      s.dt_aff(i) = s.dt(i), s.dlam_aff(i) = s.dlam(i);
      s.ds_aff(i) = s.ds(i), s.dnu_aff(i) = s.dnu(i);
    }
  const double mu_aff = comp_aff / n_ineq_;
  const double sigma = std::clamp(std::pow(mu_aff / std::max(m.mu, 1e-300), 3.0), 0.0, 1.0);
  // safeguard: while stationarity or feasibility lag far behind complementarity, stay
  // central (a variable pinned at its bound with mu ~ 0 would stall the method)
  const double lag = std::max(m.rs / m.stat_scale, m.ri / sc.in);
  double target = sigma * m.mu;
  if (lag > 1e3 * m.mu / sc.stat) target = std::max(0.5 * m.mu, 1e-2 * lag * sc.stat);
  // corrector: centring plus the second-order term of the complementarity
  for (Stage& s : st_)
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i) || s.is_eq(i)) continue;
      s.rc(i) = s.lam(i) * s.t(i) + s.dlam_aff(i) * s.dt_aff(i) - target;
      if (s.is_soft(i)) s.rc2(i) = s.nu_s(i) * s.s(i) + s.dnu_aff(i) * s.ds_aff(i) - target;
    }
  solveDirection(qp, true, target);
}

// The step along the last direction: fraction_to_boundary of the longest step that keeps the
// slacks and multipliers nonnegative (at most 1), after a backup of the iterate.
void OcpQpIpm::takeStep() {
  const double alpha =
      n_ineq_ > 0 ? std::min(1.0, settings_.fraction_to_boundary * maxStep()) : 1.0;
  for (std::size_t k = 0; k < st_.size(); ++k) {
    Stage& s = st_[k];
    s.backup();
    if (k > 0) {
      s.x += alpha * s.dx;
      s.pi += alpha * s.dpi;
    }
    s.u += alpha * s.du;
    for (int i = 0; i < 2 * s.M; ++i) {
      if (!s.active(i)) continue;
      s.lam(i) += alpha * s.dlam(i);
      if (s.is_eq(i)) continue;
      s.t(i) += alpha * s.dt(i);
      if (s.is_soft(i)) {
        s.s(i) += alpha * s.ds(i);
        s.nu_s(i) += alpha * s.dnu(i);
      }
    }
  }
}

// The iterate into `sol`: primal values, multipliers per side of every row and bound (an
// equality's free multiplier split into its two sides) and the slacks of the soft ones.
void OcpQpIpm::fillSolution(OcpQpSolution& sol) const {
  for (int k = 0; k <= dims_.N; ++k) {
    const Stage& s = st_[static_cast<std::size_t>(k)];
    const auto kk = static_cast<std::size_t>(k);
    const int M = s.M;
    sol.x[kk] = s.x;
    sol.u[kk] = s.u;
    sol.pi[kk] = s.pi;
    // an equality's free multiplier y (lower slot) is reported as lam_lo - lam_up = y
    auto lamOf = [&](int i) {
      if (i < M && s.is_eq(i)) return std::max(s.lam(i), 0.0);
      if (i >= M && s.is_eq(i - M)) return std::max(-s.lam(i - M), 0.0);
      return s.active(i) ? s.lam(i) : 0.0;
    };
    auto slackOf = [&](int i) { return s.is_soft(i) ? s.s(i) : 0.0; };
    for (int j = 0; j < s.nu; ++j) {
      sol.lam_lbu[kk](j) = lamOf(j);
      sol.lam_ubu[kk](j) = lamOf(M + j);
    }
    for (int j = 0; j < s.nx; ++j) {
      sol.lam_lbx[kk](j) = lamOf(s.nu + j);
      sol.lam_ubx[kk](j) = lamOf(M + s.nu + j);
    }
    if (sol.s_lbu.size() > kk && sol.s_ubu.size() > kk && sol.s_lbu[kk].size() == s.nu &&
        sol.s_ubu[kk].size() == s.nu)
      for (int j = 0; j < s.nu; ++j) {
        sol.s_lbu[kk](j) = slackOf(j);
        sol.s_ubu[kk](j) = slackOf(M + j);
      }
    if (sol.s_lbx.size() > kk && sol.s_ubx.size() > kk && sol.s_lbx[kk].size() == s.nx &&
        sol.s_ubx[kk].size() == s.nx)
      for (int j = 0; j < s.nx; ++j) {
        sol.s_lbx[kk](j) = slackOf(s.nu + j);
        sol.s_ubx[kk](j) = slackOf(M + s.nu + j);
      }
    for (int r = 0; r < s.ng; ++r) {
      const int il = s.nu + s.nx + r;
      sol.lam_lg[kk](r) = lamOf(il);
      sol.lam_ug[kk](r) = lamOf(M + il);
      sol.s_lg[kk](r) = slackOf(il);
      sol.s_ug[kk](r) = slackOf(M + il);
    }
  }
}

OcpQpResult OcpQpIpm::solve(const OcpQp& qp, OcpQpSolution& sol) {
  const auto t_start = std::chrono::steady_clock::now();
  OcpQpResult res;
  const int N = dims_.N;
  if (qp.dims.N != N || sol.x.size() != static_cast<std::size_t>(N + 1))
    throw std::invalid_argument("ocp qp: QP or solution of other dimensions than the solver's");
  DataScales sc = dataScales(qp);
  findSparsity(qp);
  initialiseIterate(qp, sc);
  res.status = OcpQpStatus::kMaxIterations;
  bool restored = false;
  for (int it = 0;; ++it) {
    computeResiduals(qp);
    IterateMeasures m = measureIterate();
    if (!std::isfinite(m.rs + m.re + m.ri + m.mu)) {
      if (it == 0 || restored) {
        res.status = OcpQpStatus::kNumericalError;
        break;
      }
      // the last step overflowed (multipliers or slacks hitting 0 or infinity at the end of
      // the path): back to the last iterate, which is accepted if it is nearly optimal
      for (Stage& s : st_) s.restore();
      restored = true;
      --it;
      continue;
    }
    // stationarity relative to the size of its terms (net multipliers: the two sides of an
    // equality row may both grow while their difference, the true multiplier, stays put)
    m.stat_scale = std::max({sc.stat, sc.rho, m.lnet * sc.mat_c, m.pmax * sc.mat_a});
    recordIterate(it, m, sc, res);
    if (terminationTest(qp, it, restored, m, sc, res.status)) break;
    newtonWeights();
    if (!factorize(qp)) {
      // barrier weights overflow the factorization at the very end of the path: the iterate is
      // kept if it is nearly optimal (as after an overflowing step)
      res.status =
          withinTolerances(m, sc, 1e4) ? OcpQpStatus::kAcceptable : OcpQpStatus::kNumericalError;
      break;
    }
    predictorDirection(qp);
    if (n_ineq_ > 0) correctorDirection(qp, m, sc);
    takeStep();
  }
  fillSolution(sol);
  res.objective = objectiveValue(qp);
  res.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace cotrans
