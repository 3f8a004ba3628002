#include "cotrans/solver/sqp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace cotrans {

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

enum class JacTarget : unsigned char { kInit, kDynA, kDynB, kDynNext, kGenC, kGenD };

struct JacEntry {
  JacTarget target;
  int k, i, j;  // stage, row within its block, column within its block
};

struct HessEntry {
  int k, i, j;  // stage, positions in [x~_k; u_k]
};

}  // namespace

struct SqpSolver::Impl {
  // problem structure (set up once per Nlp of given dimensions)
  Nlp* nlp = nullptr;
  int nw = 0, ng = 0;
  OcpLayout lay;
  std::vector<int> jrows, jcols, hrows, hcols;
  bool has_hessian = false;
  std::vector<int> var_stage, var_kind, var_off;  // kind 0: x, 1: u
  std::vector<int> row_kind, row_stage, row_off;  // kind 0: init, 1: dyn, 2: general
  std::vector<bool> aug;                          // stage k carries u_{k-1} in its QP state
  std::vector<JacEntry> jac;
  std::vector<HessEntry> hess;
  OcpQpDims dims;
  OcpQp qp;
  OcpQpIpm ipm;
  OcpQpSolution sol;
  std::vector<Eigen::MatrixXd> Hb;
  std::vector<Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>> eig;
  std::vector<Eigen::VectorXd> eval_clip;
  std::vector<Eigen::MatrixXd> VD;  // eigenvectors times clipped eigenvalues
  // evaluations and iterates
  Eigen::VectorXd w_lo, w_hi, g_lo, g_hi;
  Eigen::VectorXd w, grad, g, jv, hv, lam, z_lo, z_hi, dw, lam_qp, w_t, g_t, x0_meas;
  std::vector<Eigen::VectorXd> phi;  // rollout: Phi_k, sized as x_{k+1}
  double f = 0.0;
  bool prepared = false;
  // exact L1 penalties of the rows and bounds (0: hard): the Nlp's (softPenalties), with
  // SqpSettings::soft_penalty on every general inequality row; updated at every linearization
  Eigen::VectorXd rho_g, rho_w, nlp_rho_g, nlp_rho_w;
  bool any_soft = false;        ///< some row or bound is soft (rho > 0)
  bool any_soft_bound = false;  ///< some variable bound is soft
  NlpPoint rescue_start;        ///< real-time mode: where a rescue starts (sized once)
  bool rti_ready = false;       ///< real-time mode: the last result was usable, iterate from it

  void setup(Nlp& p, const SqpSettings& settings);
  // the steps of setup
  void mapVariables();
  void mapRows(Nlp& p);
  void scatterJacobian();
  void scatterHessian(Nlp& p);
  void sizeWorkspaces(const SqpSettings& settings);
  /// rho_g, rho_w from the Nlp and the settings (no allocation once sized)
  void updatePenalties(Nlp& p, const SqpSettings& settings);
  /// false when a value, gradient, row, Jacobian or Hessian entry, or a bound is NaN (or a value
  /// is infinite): a numerical failure of the NLP's model there, which the caller reports as
  /// SolveStatus::kError (no QP is built from it)
  bool linearize(Nlp& p, const SqpSettings& settings);
  bool linearization_finite = true;  ///< of the last prepare()
  // linearize's steps: the constraint Jacobian's entries into the QP's stage matrices, the
  // Hessian's into its convexified blocks, the gradient, bounds and residuals into its vectors
  void fillStageMatrices();
  void assembleHessianBlocks(const SqpSettings& settings);
  void fillVectorsAndBounds();
  // solveFull's steps
  /// The merit penalty's floor: the largest multiplier of a hard row or bound of the QP.
  double largestHardMultiplier() const;
  /// sum rho s over the QP's slacks of the softened rows and bounds.
  double softSlackPenalty() const;
  /// Backtracking on the exact-penalty merit f + nu |hard violation| + sum rho |soft
  /// violation| from phi0 along dw (Armijo on `slope`): the step length; w_t, g_t at the trial
  /// taken.
  double lineSearch(Nlp& nlp, double nu, double phi0, double slope, const SqpSettings& settings);
  void stepFromQp();
  bool rollout(Nlp& p, double defect_threshold, NlpSolveResult& res);
  double stationarity();
  /// Largest violation of a hard variable bound or a hard inequality row (softened ones
  /// excluded).
  double inequalityViolation(const Eigen::VectorXd& wv, const Eigen::VectorXd& gv) const;
  /// The violations a result reports at (wv, gv): constraint (every row and bound), hard, soft
  /// and inequality (hard bounds and inequality rows).
  void report(const Eigen::VectorXd& wv, const Eigen::VectorXd& gv, NlpSolveResult& res) const;
  /// A real-time feedback without a step (the prepared linearization was not finite): status
  /// kError, the prepared point reported
  void finishWithoutStep(Nlp& p, NlpSolveResult& res);
  /// The current primal-dual point into res.point.
  void storePoint(NlpSolveResult& res) const {
    res.point.w = w;
    res.point.lambda_g = lam;
    res.point.z_lo = z_lo;
    res.point.z_hi = z_hi;
  }
  /// A real-time result is usable: dynamics defects within rti_violation_tolerance, bounds and
  /// inequality rows within rti_inequality_tolerance. Rows and bounds the NLP softens
  /// (Nlp::softPenalties) are left out, as in usableSolve: judged with them, an iterate whose
  /// soft follower input rows were violated was never usable, and every such sample ran a
  /// rescue to the iteration limit (generated seed 26: 50 iterations, then a plan whose first
  /// input took the leader's arm speed to 1.005 against 1).
  static bool rtiUsable(const NlpSolveResult& r, const SqpSettings& s) {
    return r.ok() && r.hard_violation <= s.rti_violation_tolerance &&
           r.inequality_violation <= s.rti_inequality_tolerance;
  }
  /// Largest violation of bounds and rows (softened ones excluded when soft_rows is false),
  /// with the L1 sum of the hard violations and the penalty-weighted L1 sum of the softened ones
  /// (sum rho |violation|, the exact-penalty term of the merit function).
  double violation(const Eigen::VectorXd& wv, const Eigen::VectorXd& gv, bool soft_rows,
                   double* hard_l1, double* soft_l1) const;
  bool isSoftRow(int row) const { return any_soft && rho_g(row) > 0.0; }
  bool isSoftBound(int v) const { return any_soft_bound && rho_w(v) > 0.0; }
};

void SqpSolver::Impl::setup(Nlp& p, const SqpSettings& settings) {
  nlp = &p;
  nw = p.numVariables();
  ng = p.numConstraints();
  if (!p.ocpLayout(lay))
    throw std::invalid_argument("sqp: the NLP declares no optimal-control layout (ocpLayout)");
  const int N = lay.N;
  const auto n1 = static_cast<std::size_t>(N + 1);
  if (N < 1 || lay.x_start.size() != n1 || lay.x_size.size() != n1 || lay.u_start.size() != n1 ||
      lay.u_size.size() != n1 || lay.dyn_row.size() != static_cast<std::size_t>(N))
    throw std::invalid_argument("sqp: malformed OcpLayout");
  mapVariables();
  mapRows(p);
  scatterJacobian();
  scatterHessian(p);
  sizeWorkspaces(settings);
  p.bounds(w_lo, w_hi, g_lo, g_hi);
  updatePenalties(p, settings);
  prepared = false;
}

// each variable's stage, kind (0: x, 1: u) and offset in its block
void SqpSolver::Impl::mapVariables() {
  const int N = lay.N;
  var_stage.assign(static_cast<std::size_t>(nw), -1);
  var_kind.assign(static_cast<std::size_t>(nw), 0);
  var_off.assign(static_cast<std::size_t>(nw), 0);
  auto claim = [&](int start, int size, int k, int kind) {
    for (int j = 0; j < size; ++j) {
      const int v = start + j;
      if (v < 0 || v >= nw || var_stage[static_cast<std::size_t>(v)] >= 0)
        throw std::invalid_argument("sqp: OcpLayout variable blocks overlap or leave the NLP");
      var_stage[static_cast<std::size_t>(v)] = k;
      var_kind[static_cast<std::size_t>(v)] = kind;
      var_off[static_cast<std::size_t>(v)] = j;
    }
  };
  for (int k = 0; k <= N; ++k) {
    claim(lay.x_start[static_cast<std::size_t>(k)], lay.x_size[static_cast<std::size_t>(k)], k, 0);
    claim(lay.u_start[static_cast<std::size_t>(k)], lay.u_size[static_cast<std::size_t>(k)], k, 1);
  }
  for (int v = 0; v < nw; ++v)
    if (var_stage[static_cast<std::size_t>(v)] < 0)
      throw std::invalid_argument("sqp: variable " + std::to_string(v) + " is in no stage");
}

// each row's kind (0: initial state, 1: dynamics, 2: general) and stage: a general row in the
// stage of the latest variable it touches (a u_{k-1} carried into stage k's QP state); the QP's
// dimensions
void SqpSolver::Impl::mapRows(Nlp& p) {
  const int N = lay.N;
  const auto n1 = static_cast<std::size_t>(N + 1);
  row_kind.assign(static_cast<std::size_t>(ng), 2);
  row_stage.assign(static_cast<std::size_t>(ng), -1);
  row_off.assign(static_cast<std::size_t>(ng), 0);
  auto claimRows = [&](int start, int size, int kind, int k) {
    for (int i = 0; i < size; ++i) {
      const int r = start + i;
      if (r < 0 || r >= ng || row_stage[static_cast<std::size_t>(r)] >= 0)
        throw std::invalid_argument("sqp: OcpLayout rows overlap or leave the NLP");
      row_kind[static_cast<std::size_t>(r)] = kind;
      row_stage[static_cast<std::size_t>(r)] = k;
      row_off[static_cast<std::size_t>(r)] = i;
    }
  };
  claimRows(lay.init_row, lay.x_size[0], 0, 0);
  for (int k = 0; k < N; ++k)
    claimRows(lay.dyn_row[static_cast<std::size_t>(k)], lay.x_size[static_cast<std::size_t>(k + 1)],
              1, k);
  p.jacobianStructure(jrows, jcols);
  // general rows: the stage of the latest variable they touch
  std::vector<int> gstage(static_cast<std::size_t>(ng), 0);
  for (std::size_t e = 0; e < jrows.size(); ++e) {
    const auto r = static_cast<std::size_t>(jrows[e]);
    if (row_kind[r] == 2)
      gstage[r] = std::max(gstage[r], var_stage[static_cast<std::size_t>(jcols[e])]);
  }
  aug.assign(n1, false);
  for (std::size_t e = 0; e < jrows.size(); ++e) {
    const auto r = static_cast<std::size_t>(jrows[e]);
    const auto c = static_cast<std::size_t>(jcols[e]);
    if (row_kind[r] != 2) continue;
    const int s = gstage[r];
    if (var_stage[c] == s) continue;
    if (var_stage[c] == s - 1 && var_kind[c] == 1)
      aug[static_cast<std::size_t>(s)] = true;
    else
      throw std::invalid_argument("sqp: row " + std::to_string(r) +
                                  " couples stages beyond u_{k-1} and stage k");
  }
  dims.resize(N);
  for (int k = 0; k <= N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    dims.nx[kk] = lay.x_size[kk] + (aug[kk] ? lay.u_size[kk - 1] : 0);
    dims.nu[kk] = lay.u_size[kk];
  }
  for (int r = 0; r < ng; ++r)
    if (row_kind[static_cast<std::size_t>(r)] == 2) {
      const auto s = static_cast<std::size_t>(gstage[static_cast<std::size_t>(r)]);
      row_stage[static_cast<std::size_t>(r)] = static_cast<int>(s);
      row_off[static_cast<std::size_t>(r)] = dims.ng[s]++;
    }
}

// where each Jacobian entry goes in the QP
void SqpSolver::Impl::scatterJacobian() {
  jac.clear();
  jac.reserve(jrows.size());
  for (std::size_t e = 0; e < jrows.size(); ++e) {
    const auto r = static_cast<std::size_t>(jrows[e]);
    const auto c = static_cast<std::size_t>(jcols[e]);
    const int rk = row_stage[r], ro = row_off[r];
    const int vk = var_stage[c], vo = var_off[c], kind = var_kind[c];
    JacEntry je{JacTarget::kInit, rk, ro, vo};
    auto bad = [&]() {
      throw std::invalid_argument("sqp: Jacobian entry (" + std::to_string(r) + ", " +
                                  std::to_string(c) + ") does not fit the OcpLayout");
    };
    if (row_kind[r] == 0) {
      if (vk != 0 || kind != 0 || vo != ro) bad();
      je.target = JacTarget::kInit;
    } else if (row_kind[r] == 1) {
      if (vk == rk && kind == 0)
        je.target = JacTarget::kDynA;
      else if (vk == rk && kind == 1)
        je.target = JacTarget::kDynB;
      else if (vk == rk + 1 && kind == 0 && vo == ro)
        je.target = JacTarget::kDynNext;
      else
        bad();
    } else {
      if (vk == rk) {
        je.target = kind == 0 ? JacTarget::kGenC : JacTarget::kGenD;
      } else {  // u_{k-1}, carried in the QP state of stage k after x_k
        je.target = JacTarget::kGenC;
        je.j = lay.x_size[static_cast<std::size_t>(rk)] + vo;
      }
    }
    jac.push_back(je);
  }
}

// where each Hessian entry goes in its stage's block
void SqpSolver::Impl::scatterHessian(Nlp& p) {
  has_hessian = p.hessianStructure(hrows, hcols);
  if (!has_hessian)
    throw std::invalid_argument("sqp: the NLP provides no Hessian (Gauss-Newton or exact)");
  hess.clear();
  for (std::size_t e = 0; e < hrows.size(); ++e) {
    const auto a = static_cast<std::size_t>(hrows[e]);
    const auto b = static_cast<std::size_t>(hcols[e]);
    if (var_stage[a] != var_stage[b])
      throw std::invalid_argument("sqp: Hessian couples stages (" + std::to_string(a) + ", " +
                                  std::to_string(b) + ")");
    const auto k = static_cast<std::size_t>(var_stage[a]);
    auto pos = [&](std::size_t v) {
      return var_kind[v] == 0 ? var_off[v] : dims.nx[k] + var_off[v];
    };
    hess.push_back({static_cast<int>(k), pos(a), pos(b)});
  }
}

// the QP, its solver and every work vector, sized once
void SqpSolver::Impl::sizeWorkspaces(const SqpSettings& settings) {
  const int N = lay.N;
  const auto n1 = static_cast<std::size_t>(N + 1);
  qp = OcpQp(dims);
  ipm.setup(dims, settings.qp);
  sol = OcpQpSolution(dims);
  Hb.resize(n1);
  eig.clear();
  eval_clip.resize(n1);
  VD.resize(n1);
  for (std::size_t k = 0; k < n1; ++k) {
    const int n = dims.nx[k] + dims.nu[k];
    Hb[k].setZero(n, n);
    eig.emplace_back(n);
    eval_clip[k].setZero(n);
    VD[k].setZero(n, n);
  }
  for (Eigen::VectorXd* v : {&w, &grad, &dw, &z_lo, &z_hi, &w_t}) v->setZero(nw);
  for (Eigen::VectorXd* v : {&g, &lam, &lam_qp, &g_t}) v->setZero(ng);
  // sized once: a rescue copies the real-time iterate into it without allocating
  for (Eigen::VectorXd* v : {&rescue_start.w, &rescue_start.z_lo, &rescue_start.z_hi})
    v->setZero(nw);
  rescue_start.lambda_g.setZero(ng);
  x0_meas.setZero(lay.x_size[0]);
  phi.resize(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k)
    phi[static_cast<std::size_t>(k)].setZero(lay.x_size[static_cast<std::size_t>(k + 1)]);
  jv.setZero(static_cast<Eigen::Index>(jrows.size()));
  hv.setZero(static_cast<Eigen::Index>(hrows.size()));
  rho_g.setZero(ng);
  rho_w.setZero(nw);
  nlp_rho_g.setZero(ng);
  nlp_rho_w.setZero(nw);
}

void SqpSolver::Impl::updatePenalties(Nlp& p, const SqpSettings& settings) {
  const bool from_nlp = p.softPenalties(nlp_rho_g, nlp_rho_w);
  if (from_nlp && (nlp_rho_g.size() != ng || nlp_rho_w.size() != nw))
    throw std::invalid_argument("sqp: softPenalties returned vectors of the wrong size");
  any_soft = any_soft_bound = false;
  for (int r = 0; r < ng; ++r) {
    const auto rr = static_cast<std::size_t>(r);
    double rho = from_nlp ? nlp_rho_g(r) : 0.0;
    if (!(rho >= 0.0) || !std::isfinite(rho))
      throw std::invalid_argument("sqp: soft penalties must be finite and non-negative");
    if (rho > 0.0 && row_kind[rr] != 2)
      throw std::invalid_argument("sqp: the initial-state and dynamics rows cannot be soft (row " +
                                  std::to_string(r) + ")");
    if (settings.soft_penalty > 0.0 && row_kind[rr] == 2 && g_lo(r) < g_hi(r))
      rho = std::max(rho, settings.soft_penalty);
    rho_g(r) = rho;
    any_soft = any_soft || rho > 0.0;
  }
  for (int v = 0; v < nw; ++v) {
    const auto vv = static_cast<std::size_t>(v);
    double rho = from_nlp ? nlp_rho_w(v) : 0.0;
    if (!(rho >= 0.0) || !std::isfinite(rho))
      throw std::invalid_argument("sqp: soft penalties must be finite and non-negative");
    if (var_kind[vv] == 0 && var_stage[vv] == 0) rho = 0.0;  // x_0 is fixed: it has no bounds
    rho_w(v) = rho;
    any_soft_bound = any_soft_bound || rho > 0.0;
  }
  any_soft = any_soft || any_soft_bound;
}

// Evaluates f, grad f, g, J, H at w and fills the QP (qp.x0 = -(x_0 - x0_measured)).
bool SqpSolver::Impl::linearize(Nlp& p, const SqpSettings& settings) {
  p.bounds(w_lo, w_hi, g_lo, g_hi);
  updatePenalties(p, settings);
  p.linearization(w, 1.0, lam, f, grad, g, jv, hv);
  if (jv.size() != static_cast<Eigen::Index>(jac.size()) ||
      hv.size() != static_cast<Eigen::Index>(hess.size()) || g.size() != ng || grad.size() != nw)
    throw std::runtime_error("sqp: the NLP's evaluations changed size");
  // bounds may be infinite, never NaN; everything evaluated must be finite
  if (!std::isfinite(f) || !grad.allFinite() || !g.allFinite() || !jv.allFinite() ||
      !hv.allFinite() || w_lo.hasNaN() || w_hi.hasNaN() || g_lo.hasNaN() || g_hi.hasNaN())
    return false;
  fillStageMatrices();
  assembleHessianBlocks(settings);
  fillVectorsAndBounds();
  return true;
}

void SqpSolver::Impl::fillStageMatrices() {
  const int N = lay.N;
  for (int k = 0; k <= N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (k < N) {
      qp.A[kk].setZero();
      qp.B[kk].setZero();
    }
    qp.C[kk].setZero();
    qp.D[kk].setZero();
    Hb[kk].setZero();
  }
  for (std::size_t e = 0; e < jac.size(); ++e) {
    const JacEntry& je = jac[e];
    const double v = jv(static_cast<Eigen::Index>(e));
    const auto k = static_cast<std::size_t>(je.k);
    switch (je.target) {
      case JacTarget::kInit:
        if (v != 1.0) throw std::runtime_error("sqp: initial-state rows must read x_0 - x0");
        break;
      case JacTarget::kDynNext:
        if (v != -1.0) throw std::runtime_error("sqp: dynamics rows must read Phi - x_{k+1}");
        break;
      case JacTarget::kDynA:
        qp.A[k](je.i, je.j) = v;
        break;
      case JacTarget::kDynB:
        qp.B[k](je.i, je.j) = v;
        break;
      case JacTarget::kGenC:
        qp.C[k](je.i, je.j) = v;
        break;
      case JacTarget::kGenD:
        qp.D[k](je.i, je.j) = v;
        break;
    }
  }
  // carried inputs: u_k moves into the state of stage k + 1
  for (int k = 0; k < N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (!aug[kk + 1]) continue;
    const int off = lay.x_size[kk + 1];
    for (int j = 0; j < lay.u_size[kk]; ++j) qp.B[kk](off + j, j) = 1.0;
  }
}

void SqpSolver::Impl::assembleHessianBlocks(const SqpSettings& settings) {
  const int N = lay.N;
  // Hessian blocks, regularized (or projected) to strict convexity
  for (std::size_t e = 0; e < hess.size(); ++e) {
    const HessEntry& he = hess[e];
    const double v = hv(static_cast<Eigen::Index>(e));
    Eigen::MatrixXd& H = Hb[static_cast<std::size_t>(he.k)];
    H(he.i, he.j) += v;
    if (he.i != he.j) H(he.j, he.i) += v;
  }
  for (int k = 0; k <= N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    Eigen::MatrixXd& H = Hb[kk];
    const int nx = dims.nx[kk], nu = dims.nu[kk];
    if (settings.project_hessian && H.rows() > 0) {
      eig[kk].compute(H);
      eval_clip[kk] = eig[kk].eigenvalues().cwiseMax(settings.regularization);
      VD[kk].noalias() = eig[kk].eigenvectors() * eval_clip[kk].asDiagonal();
      H.noalias() = VD[kk] * eig[kk].eigenvectors().transpose();
    } else {
      H.diagonal().array() += settings.regularization;
    }
    qp.Q[kk] = H.topLeftCorner(nx, nx);
    qp.S[kk] = H.bottomLeftCorner(nu, nx);
    qp.R[kk] = H.bottomRightCorner(nu, nu);
    qp.q[kk].setZero();
    qp.r[kk].setZero();
    qp.lbx[kk].setConstant(-std::numeric_limits<double>::infinity());
    qp.ubx[kk].setConstant(std::numeric_limits<double>::infinity());
    if (k < N) qp.b[kk].setZero();
  }
}

void SqpSolver::Impl::fillVectorsAndBounds() {
  for (int v = 0; v < nw; ++v) {
    const auto vv = static_cast<std::size_t>(v);
    const auto k = static_cast<std::size_t>(var_stage[vv]);
    const int o = var_off[vv];
    if (var_kind[vv] == 0) {
      qp.q[k](o) = grad(v);
      if (k > 0) {
        qp.lbx[k](o) = w_lo(v) - w(v);
        qp.ubx[k](o) = w_hi(v) - w(v);
        qp.soft_x[k](o) = rho_w(v);
      }
    } else {
      qp.r[k](o) = grad(v);
      qp.lbu[k](o) = w_lo(v) - w(v);
      qp.ubu[k](o) = w_hi(v) - w(v);
      qp.soft_u[k](o) = rho_w(v);
    }
  }
  for (int r = 0; r < ng; ++r) {
    const auto rr = static_cast<std::size_t>(r);
    const auto k = static_cast<std::size_t>(row_stage[rr]);
    const int o = row_off[rr];
    switch (row_kind[rr]) {
      case 0:
        qp.x0(o) = -g(r);
        break;
      case 1:
        qp.b[k](o) = g(r);
        break;
      default:
        qp.lg[k](o) = g_lo(r) - g(r);
        qp.ug[k](o) = g_hi(r) - g(r);
        qp.soft[k](o) = rho_g(r);
        break;
    }
  }
}

// dw and the multipliers of the NLP from the QP solution.
void SqpSolver::Impl::stepFromQp() {
  for (int v = 0; v < nw; ++v) {
    const auto vv = static_cast<std::size_t>(v);
    const auto k = static_cast<std::size_t>(var_stage[vv]);
    const int o = var_off[vv];
    if (var_kind[vv] == 0) {
      dw(v) = k == 0 ? qp.x0(o) : sol.x[k](o);
      z_lo(v) = k == 0 ? 0.0 : sol.lam_lbx[k](o);
      z_hi(v) = k == 0 ? 0.0 : sol.lam_ubx[k](o);
    } else {
      dw(v) = sol.u[k](o);
      z_lo(v) = sol.lam_lbu[k](o);
      z_hi(v) = sol.lam_ubu[k](o);
    }
  }
  // initial-state rows: the multiplier that closes the stationarity of x_0
  const int nx0 = dims.nx[0];
  for (int i = 0; i < nx0; ++i) {
    double s = qp.q[0](i);
    s += qp.Q[0].row(i).dot(sol.x[0]);
    s += qp.S[0].col(i).dot(sol.u[0]);
    if (lay.N > 0) s += qp.A[0].col(i).dot(sol.pi[1]);
    for (int r = 0; r < dims.ng[0]; ++r) s += qp.C[0](r, i) * (sol.lam_ug[0](r) - sol.lam_lg[0](r));
    lam_qp(lay.init_row + i) = -s;
  }
  for (int r = 0; r < ng; ++r) {
    const auto rr = static_cast<std::size_t>(r);
    const auto k = static_cast<std::size_t>(row_stage[rr]);
    const int o = row_off[rr];
    if (row_kind[rr] == 1)
      lam_qp(r) = sol.pi[k + 1](o);
    else if (row_kind[rr] == 2)
      lam_qp(r) = sol.lam_ug[k](o) - sol.lam_lg[k](o);
  }
}

// The real-time iterate at w (g_t = g(w)) with its states simulated again from the first stage
// whose dynamics defect exceeds defect_threshold: x_{k+1} = Phi_k(x_k, u_k) from there on,
// the inputs unchanged. Updates w, g_t and the reported point; false (nothing changed) if no
// dynamics defect is above the threshold or the Nlp provides no stageTransition.
bool SqpSolver::Impl::rollout(Nlp& p, double defect_threshold, NlpSolveResult& res) {
  const int N = lay.N;
  int first = -1;
  for (int k = 0; k < N && first < 0; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const int r0 = lay.dyn_row[kk], n = lay.x_size[kk + 1];
    for (int i = 0; i < n; ++i)
      if (std::abs(g_t(r0 + i)) > defect_threshold) {
        first = k;
        break;
      }
  }
  if (first < 0) return false;
  for (int k = first; k < N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (!p.stageTransition(k, w, phi[kk])) {
      if (k == first) return false;
      throw std::runtime_error("sqp: stageTransition is provided for some stages only");
    }
    if (phi[kk].size() != lay.x_size[kk + 1])
      throw std::runtime_error("sqp: stageTransition returned a state of the wrong size");
    w.segment(lay.x_start[kk + 1], lay.x_size[kk + 1]) = phi[kk];
  }
  res.rollout_stages = N - first;
  p.evaluate(w, res.objective, g_t);
  report(w, g_t, res);
  res.point.w = w;
  return true;
}

double SqpSolver::Impl::inequalityViolation(const Eigen::VectorXd& wv,
                                            const Eigen::VectorXd& gv) const {
  double mx = 0.0;
  for (int v = 0; v < nw; ++v) {
    if (isSoftBound(v)) continue;  // softened
    mx = std::max({mx, w_lo(v) - wv(v), wv(v) - w_hi(v)});
  }
  for (int r = 0; r < ng; ++r) {
    if (row_kind[static_cast<std::size_t>(r)] != 2) continue;
    if (isSoftRow(r)) continue;  // softened
    mx = std::max({mx, g_lo(r) - gv(r), gv(r) - g_hi(r)});
  }
  return std::isnan(mx) ? std::numeric_limits<double>::infinity() : mx;
}

void SqpSolver::Impl::report(const Eigen::VectorXd& wv, const Eigen::VectorXd& gv,
                             NlpSolveResult& res) const {
  res.constraint_violation = violation(wv, gv, true, nullptr, nullptr);
  res.inequality_violation = inequalityViolation(wv, gv);
  if (any_soft) {
    splitViolation(wv, gv, w_lo, w_hi, g_lo, g_hi, rho_g, rho_w, res.hard_violation,
                   res.soft_violation);
  } else {
    res.hard_violation = res.constraint_violation;
    res.soft_violation = 0.0;
  }
}

// |grad f + J^T lambda_qp - z_lo + z_hi|_inf at the last linearization (grad, jv), with the
// multipliers of the last QP: the KKT stationarity of the NLP there.
double SqpSolver::Impl::stationarity() {
  w_t = grad - z_lo + z_hi;  // w_t is free here: a work vector of size nw
  for (std::size_t e = 0; e < jrows.size(); ++e)
    w_t(jcols[e]) += jv(static_cast<Eigen::Index>(e)) * lam_qp(jrows[e]);
  return w_t.cwiseAbs().maxCoeff();
}

// Largest violation of bounds and rows (softened rows excluded when soft_rows is false), with
// the L1 sums of the hard and the softened violations.
double SqpSolver::Impl::violation(const Eigen::VectorXd& wv, const Eigen::VectorXd& gv,
                                  bool soft_rows, double* hard_l1, double* soft_l1) const {
  double mx = 0.0, h1 = 0.0, s1 = 0.0;
  for (int v = 0; v < nw; ++v) {
    const double d = std::max({0.0, w_lo(v) - wv(v), wv(v) - w_hi(v)});
    const bool soft = isSoftBound(v);
    if (soft)
      s1 += rho_w(v) * d;
    else
      h1 += d;
    if (!soft || soft_rows) mx = std::max(mx, d);
  }
  for (int r = 0; r < ng; ++r) {
    const double d = std::max({0.0, g_lo(r) - gv(r), gv(r) - g_hi(r)});
    const bool soft = isSoftRow(r);
    if (soft)
      s1 += rho_g(r) * d;
    else
      h1 += d;
    if (!soft || soft_rows) mx = std::max(mx, d);
  }
  if (hard_l1 != nullptr) *hard_l1 = h1;
  if (soft_l1 != nullptr) *soft_l1 = s1;
  return mx;
}

namespace {

// a solve's counters before it iterates: the status, the iterations so far, no QP iterations or
// rollout, no preparation or feedback time, the stationarity not known
void startResult(NlpSolveResult& res, SolveStatus status, int iterations) {
  res.status = status;
  res.iterations = iterations;
  res.qp_iterations = 0;
  res.qp_retries = 0;
  res.rollout_stages = 0;
  res.preparation_time_s = res.feedback_time_s = 0.0;
  res.stationarity = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

void SqpSolver::Impl::finishWithoutStep(Nlp& p, NlpSolveResult& res) {
  startResult(res, SolveStatus::kError, 1);
  res.solve_time_s = 0.0;
  p.evaluate(w, res.objective, g_t);
  report(w, g_t, res);
  storePoint(res);
  prepared = false;
}

SqpSolver::SqpSolver(const SqpSettings& settings)
    : settings_(settings), impl_(std::make_unique<Impl>()) {}
SqpSolver::~SqpSolver() = default;

const OcpQp& SqpSolver::lastQp() const {
  return impl_->qp;
}

namespace {

SolveStatus fromQp(OcpQpStatus s) {
  switch (s) {
    case OcpQpStatus::kSolved:
      return SolveStatus::kSolved;
    case OcpQpStatus::kAcceptable:
      return SolveStatus::kAcceptable;
    case OcpQpStatus::kMaxIterations:
      return SolveStatus::kMaxIterations;
    case OcpQpStatus::kInfeasible:
      return SolveStatus::kInfeasible;
    default:
      return SolveStatus::kError;
  }
}

}  // namespace

void SqpSolver::prepare(Nlp& nlp, const NlpPoint& guess) {
  Impl& m = *impl_;
  if (m.nlp != &nlp || m.nw != nlp.numVariables() || m.ng != nlp.numConstraints())
    m.setup(nlp, settings_);
  if (guess.w.size() != m.nw) throw std::invalid_argument("sqp: start point of wrong size");
  m.w = guess.w;
  if (guess.lambda_g.size() == m.ng)
    m.lam = guess.lambda_g;
  else
    m.lam.setZero();
  m.linearization_finite = m.linearize(nlp, settings_);
  m.prepared = true;
}

NlpSolveResult SqpSolver::feedback(Nlp& nlp, const Eigen::VectorXd& x0) {
  NlpSolveResult res;
  feedback(nlp, x0, res);
  return res;
}

NlpSolveResult SqpSolver::solve(Nlp& nlp, const NlpPoint& start) {
  NlpSolveResult res;
  solve(nlp, start, res);
  return res;
}

void SqpSolver::feedback(Nlp& nlp, const Eigen::VectorXd& x0, NlpSolveResult& res) {
  Impl& m = *impl_;
  if (!m.prepared || m.nlp != &nlp) throw std::logic_error("sqp: feedback without prepare");
  const auto t0 = Clock::now();
  const int nx0 = m.dims.nx[0];
  if (x0.size() != nx0) throw std::invalid_argument("sqp: measured state of wrong size");
  for (int i = 0; i < nx0; ++i) m.qp.x0(i) = x0(i) - m.w(m.lay.x_start[0] + i);
  if (!m.linearization_finite) {
    // the model gave NaN at the prepared point: no QP, an error the caller falls back on
    m.finishWithoutStep(nlp, res);
    res.feedback_time_s = seconds(t0, Clock::now());
    return;
  }
  m.ipm.settings() = settings_.qp_real_time;
  const OcpQpResult qr = m.ipm.solve(m.qp, m.sol);
  res.preparation_time_s = 0.0;
  res.solve_time_s = 0.0;
  res.qp_iterations = qr.iterations;
  res.qp_retries = 0;
  res.iterations = 1;
  res.rollout_stages = 0;
  res.status = fromQp(qr.status);
  res.stationarity = std::numeric_limits<double>::quiet_NaN();
  if (qr.ok() || qr.status == OcpQpStatus::kMaxIterations) {
    m.stepFromQp();
    res.stationarity = m.stationarity();
    m.w += m.dw;
    m.lam = m.lam_qp;
  }
  const auto t1 = Clock::now();
  res.feedback_time_s = seconds(t0, t1);
  // report the new point (an evaluation outside the feedback latency)
  nlp.evaluate(m.w, res.objective, m.g_t);
  m.report(m.w, m.g_t, res);
  res.violation_tolerance = settings_.rti_violation_tolerance;
  res.inequality_tolerance = settings_.rti_inequality_tolerance;
  m.storePoint(res);
  m.prepared = false;
}

void SqpSolver::solve(Nlp& nlp, const NlpPoint& start, NlpSolveResult& res) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  if (settings_.mode == SqpMode::kRealTime && m.rti_ready && m.nlp == &nlp) {
    prepare(nlp, start);
    const auto t1 = Clock::now();
    // the measured state the NLP holds: x_0 - (x_0 - x0) from its initial-state rows
    m.x0_meas = m.w.segment(m.lay.x_start[0], m.dims.nx[0]) + m.qp.x0;
    feedback(nlp, m.x0_meas, res);
    res.preparation_time_s = seconds(t0, t1);
    res.solve_time_s = seconds(t0, Clock::now());
    m.rti_ready = Impl::rtiUsable(res, settings_);
    // not usable: the states simulated again with the QP's inputs, from the first stage with a
    // defect above the tolerance (or, when only an inequality is beyond its tolerance, from the
    // first with any defect: the rows are then judged on a trajectory of the model)
    const double defect_threshold = res.hard_violation > settings_.rti_violation_tolerance
                                        ? settings_.rti_violation_tolerance
                                        : 0.0;
    if (!m.rti_ready && res.ok() && settings_.rti_rollout &&
        m.rollout(nlp, defect_threshold, res)) {
      res.solve_time_s = seconds(t0, Clock::now());
      m.rti_ready = Impl::rtiUsable(res, settings_);
    }
    if (m.rti_ready || !settings_.rti_rescue) return;
    // the real-time iterate is not usable: converge from the same start within this call
    const double t_rti = res.solve_time_s;
    m.rescue_start.w = res.point.w;  // continue from the real-time iterate
    m.rescue_start.lambda_g = res.point.lambda_g;
    m.rescue_start.z_lo = res.point.z_lo;
    m.rescue_start.z_hi = res.point.z_hi;
    solveFull(nlp, m.rescue_start, res,
              settings_.rti_rescue_converge ? -1.0 : settings_.rti_violation_tolerance);
    res.iterations += 1;
    res.solve_time_s += t_rti;
    return;
  }
  solveFull(nlp, start, res);
}

double SqpSolver::Impl::largestHardMultiplier() const {
  double lmax = 0.0;
  for (int r = 0; r < ng; ++r)
    if (!isSoftRow(r)) lmax = std::max(lmax, std::abs(lam_qp(r)));
  if (any_soft_bound) {
    for (int v = 0; v < nw; ++v)
      if (!isSoftBound(v)) lmax = std::max({lmax, std::abs(z_lo(v)), std::abs(z_hi(v))});
  } else {
    lmax = std::max({lmax, z_lo.cwiseAbs().maxCoeff(), z_hi.cwiseAbs().maxCoeff()});
  }
  return lmax;
}

double SqpSolver::Impl::softSlackPenalty() const {
  double s_qp = 0.0;
  for (int k = 0; k <= lay.N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    s_qp += qp.soft[kk].dot(sol.s_lg[kk] + sol.s_ug[kk]);
    if (k > 0) s_qp += qp.soft_x[kk].dot(sol.s_lbx[kk] + sol.s_ubx[kk]);
    s_qp += qp.soft_u[kk].dot(sol.s_lbu[kk] + sol.s_ubu[kk]);
  }
  return s_qp;
}

double SqpSolver::Impl::lineSearch(Nlp& p, double nu, double phi0, double slope,
                                   const SqpSettings& settings) {
  double alpha = 1.0;
  for (;;) {
    w_t = w + alpha * dw;
    double ft = 0.0;
    p.evaluate(w_t, ft, g_t);
    double ht = 0.0, st = 0.0;
    violation(w_t, g_t, false, &ht, &st);
    const double phi_t = ft + nu * ht + st;
    if (std::isfinite(phi_t) && phi_t <= phi0 + settings.armijo * alpha * slope) break;
    if (alpha * settings.backtracking < settings.min_step) break;  // take the short step
    alpha *= settings.backtracking;
  }
  return alpha;
}

void SqpSolver::solveFull(Nlp& nlp, const NlpPoint& start, NlpSolveResult& res,
                          double stop_violation) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  if (m.nlp != &nlp || m.nw != nlp.numVariables() || m.ng != nlp.numConstraints())
    m.setup(nlp, settings_);
  if (start.w.size() != m.nw) throw std::invalid_argument("sqp: start point of wrong size");
  m.w = start.w;
  if (start.lambda_g.size() == m.ng)
    m.lam = start.lambda_g;
  else
    m.lam.setZero();
  startResult(res, SolveStatus::kMaxIterations, 0);
  double nu = 0.0;
  bool have_g = false;    // m.g is g(w) (a linearization at w, no step since)
  bool g_t_at_w = false;  // m.g_t is g(w) (the accepted line search trial)
  m.ipm.settings() = settings_.qp;
  for (int it = 0; it < settings_.max_iterations; ++it) {
    if (!m.linearize(nlp, settings_)) {  // NaN from the model at w: a numerical failure
      res.status = SolveStatus::kError;
      res.iterations = it + 1;
      have_g = true;
      break;
    }
    have_g = true;
    OcpQpResult qr = m.ipm.solve(m.qp, m.sol);
    if (qr.status == OcpQpStatus::kNumericalError && settings_.retry_failed_qp) {
      res.qp_iterations += qr.iterations;
      ++res.qp_retries;
      m.ipm.settings() = settings_.qp_retry;
      qr = m.ipm.solve(m.qp, m.sol);
      m.ipm.settings() = settings_.qp;
    }
    res.qp_iterations += qr.iterations;
    res.iterations = it + 1;
    if (!qr.ok() && qr.status != OcpQpStatus::kMaxIterations) {
      res.status = fromQp(qr.status);
      break;
    }
    m.stepFromQp();
    res.stationarity = m.stationarity();
    double h1 = 0.0, s1 = 0.0;  // s1: sum rho |soft violation|
    const double viol = m.violation(m.w, m.g, false, &h1, &s1);
    const double wn = m.w.cwiseAbs().maxCoeff();
    const double dn = m.dw.cwiseAbs().maxCoeff();
    if (dn <= settings_.tol_step * (1.0 + wn) && viol <= settings_.tol_constraint) {
      m.w += m.dw;
      m.lam = m.lam_qp;
      res.status = SolveStatus::kSolved;
      have_g = g_t_at_w = false;
      break;
    }
    nu = std::max(nu, settings_.merit_penalty_margin * m.largestHardMultiplier());
    // the exact-penalty term of the softened rows and bounds: sum rho |violation| now (s1) and
    // sum rho s of the QP's slacks, its linearization at the full step
    const double s_qp = m.any_soft ? m.softSlackPenalty() : 0.0;
    const double phi0 = m.f + nu * h1 + s1;
    double slope = m.grad.dot(m.dw) - nu * h1 + (s_qp - s1);
    if (!(slope < 0.0)) slope = 0.0;
    const double alpha = m.lineSearch(nlp, nu, phi0, slope, settings_);
    m.w = m.w_t;
    m.lam += alpha * (m.lam_qp - m.lam);
    have_g = false;
    g_t_at_w = true;
    // a real-time rescue: the first usable iterate is enough (g_t holds g(w)); softened rows
    // and bounds left out (rtiUsable)
    if (stop_violation >= 0.0 &&
        m.violation(m.w, m.g_t, false, nullptr, nullptr) <= stop_violation &&
        m.inequalityViolation(m.w, m.g_t) <= settings_.rti_inequality_tolerance) {
      res.status = SolveStatus::kSolved;
      break;
    }
  }
  res.objective = nlp.objective(m.w);
  if (!have_g && !g_t_at_w) nlp.constraints(m.w, m.g_t);
  m.report(m.w, have_g ? m.g : m.g_t, res);
  res.violation_tolerance = stop_violation >= 0.0 ? stop_violation : 1e-6;
  res.inequality_tolerance = stop_violation >= 0.0 ? settings_.rti_inequality_tolerance
                                                   : std::numeric_limits<double>::infinity();
  // real-time mode: the first solve, and the first after an unusable one, converge fully
  m.rti_ready = res.ok() && res.hard_violation <= res.violation_tolerance &&
                res.inequality_violation <= res.inequality_tolerance;
  m.storePoint(res);
  res.solve_time_s = seconds(t0, Clock::now());
}

}  // namespace cotrans
