// Sequential quadratic programming for multiple-shooting optimal control problems, with the
// structure-exploiting interior point QP solver of solver/ocp_qp.hpp.
//
// Each iteration linearizes the Nlp at w (exact constraint Jacobians, the Nlp's Hessian: Gauss-
// Newton for cotrans's OCPs, regularized to keep the QP strictly convex) and solves for the step
// in the stage-wise form the Nlp declares through Nlp::ocpLayout:
//   min 1/2 dw^T H dw + grad f^T dw  s.t.  g_lo <= g(w) + J dw <= g_hi, w_lo <= w + dw <= w_hi.
// Rows that couple u_{k-1} with stage k (input-rate limits) are handled by carrying u_{k-1} as
// part of the QP state of stage k. Rows and bounds may be softened with an exact L1 penalty
// through slack variables: those the Nlp declares soft (Nlp::softPenalties, per row and per
// variable bound; the QP's OcpQp::soft, soft_x, soft_u) and, with SqpSettings::soft_penalty,
// every general inequality row. Then the QP is feasible whatever the linearization (as long as
// its hard rows and bounds can be met), and its solution is the hard one whenever the
// multipliers stay below the penalties. The merit function carries sum rho |violation| of the
// softened rows and bounds; a result reports their violation apart (soft_violation,
// hard_violation); inequality_violation and the convergence test leave them out.
//
// Two modes:
//  - kFull: iterate to convergence (step and constraint tolerances), globalized by a backtracking
//    line search on the L1 merit function f + nu |c_hard|_1 + sum_soft rho |c_soft|.
//  - kRealTime: one full step per call (the real-time iteration of Diehl, Bock and Schloeder,
//    2005), split into `prepare` (linearize at the shifted guess: every derivative evaluation,
//    before the measured state is needed) and `feedback` (the QP from the measured state).
// Allocation: every work array is sized at the first solve of an Nlp of given dimensions; later
// solves do not touch the heap inside the solver (the Nlp's own evaluations are its business).
#pragma once

#include <memory>
#include <string>

#include "cotrans/solver/nlp.hpp"
#include "cotrans/solver/ocp_qp.hpp"

namespace cotrans {

enum class SqpMode { kFull, kRealTime };

struct SqpSettings {
  SqpMode mode = SqpMode::kFull;
  int max_iterations = 50;       ///< full SQP
  double tol_step = 1e-9;        ///< converged when |dw|_inf <= tol_step (1 + |w|_inf) ...
  double tol_constraint = 1e-8;  ///< ... and every constraint and bound holds to this
  /// Added to the diagonal of every stage Hessian block (Levenberg-Marquardt): keeps the QP
  /// strictly convex on the directions the Gauss-Newton Hessian does not see.
  double regularization = 1e-8;
  /// Clip the eigenvalues of every stage Hessian block at `regularization` (for an indefinite,
  /// e.g. exact, Hessian); otherwise the block is only shifted by it. Eigen's eigensolver
  /// allocates: with this setting a solve is not allocation-free.
  bool project_hessian = false;
  /// L1 penalty of softened inequality rows (0: every row hard). Bounds and equalities stay hard
  /// unless the Nlp softens them (Nlp::softPenalties; a row softened by both takes the larger).
  double soft_penalty = 0.0;
  double armijo = 1e-4;               ///< sufficient decrease of the merit function
  double backtracking = 0.5;          ///< step reduction per trial
  double min_step = 1e-6;             ///< smallest line search step
  double merit_penalty_margin = 1.1;  ///< nu >= margin * |multipliers|_inf
  /// Dynamics defects a real-time iterate may keep and still be usable: they are the next
  /// iteration's to close, and do not change the applied input.
  double rti_violation_tolerance = 1e-2;
  /// Violation of a variable bound or an inequality row (path constraints, input rates, the
  /// terminal set) a real-time iterate may keep and still be usable. These are what the
  /// applied plan must respect: an iterate beyond it is simulated again (rti_rollout) and, if
  /// still beyond, rescued by full SQP iterations. A single absolute tolerance for every row
  /// let iterates through whose det(J J^T) row was 100% below its bound 0.01 (docs/solvers.md).
  double rti_inequality_tolerance = 1e-6;
  /// Real-time mode: when an iterate is not usable, continue from it with full SQP iterations
  /// (line search) within the same call instead of reporting it, until an iterate is usable
  /// (violation at most rti_violation_tolerance; usually after one more iteration) or, with
  /// rti_rescue_converge, until the full SQP converges. The call then reports the iterations
  /// of both.
  bool rti_rescue = true;
  bool rti_rescue_converge = false;
  /// Real-time mode: when an iterate is not usable because of dynamics defects above
  /// rti_violation_tolerance (or inequality rows above rti_inequality_tolerance), first
  /// simulate its states again with the model from the first
  /// such stage on, with the QP's inputs (Nlp::stageTransition): x_{k+1} = Phi_k(x_k, u_k).
  /// The inputs, and so the applied one, stay those of the real-time iteration; the states
  /// become a trajectory of the model; every row and bound is evaluated again there. The
  /// rescue follows only if that iterate is still not usable.
  bool rti_rollout = true;
  /// The QPs: an SQP step needs less accuracy than a stand-alone QP (its own step tolerance is
  /// 1e-9), so the interior point stops at relative residuals 1e-10 (complementarity 1e-11).
  OcpQpSettings qp = [] {
    OcpQpSettings q;
    q.tol_stationarity = 1e-10;
    q.tol_complementarity = 1e-11;
    return q;
  }();
  /// The QPs of real-time iterations: one Newton-type step per sample, whose linearization
  /// error is far above these relative residuals (stationarity 1e-8, complementarity 1e-9).
  /// The full SQP, and a real-time rescue's iterations, use `qp`.
  OcpQpSettings qp_real_time = [] {
    OcpQpSettings q;
    q.tol_stationarity = 1e-8;
    q.tol_complementarity = 1e-9;
    return q;
  }();
  /// A QP of the full SQP (or of a real-time rescue) that ends in a numerical error is solved
  /// once more with these settings before the SQP gives up: near-degenerate active sets at the
  /// end of the central path overflow the Riccati factorization before residuals of 1e-10 are
  /// met, while the step the SQP needs is long known (generated seed 1's leader under `sqp`:
  /// numerical errors from t = 2.0 s, then infeasible, braking into its singularity; with the
  /// retry every QP solves). Counted in NlpSolveResult::qp_retries. Its default: qp_real_time's
  /// tolerances.
  OcpQpSettings qp_retry = [] {
    OcpQpSettings q;
    q.tol_stationarity = 1e-8;
    q.tol_complementarity = 1e-9;
    return q;
  }();
  bool retry_failed_qp = true;
};

class SqpSolver final : public NlpSolver {
 public:
  explicit SqpSolver(const SqpSettings& settings = {});
  ~SqpSolver() override;
  std::string name() const override { return settings_.mode == SqpMode::kFull ? "sqp" : "sqp-rti"; }
  SqpSettings& settings() { return settings_; }

  /// Full mode: SQP to convergence from `start`. Real-time mode: prepare(start) then feedback()
  /// with the measured state the Nlp holds (its initial-state rows at the start point); the
  /// first solve, and the first after a result that was not usable (QP failure or a violation
  /// above rti_violation_tolerance), runs the full SQP instead, as an RTI scheme must start from
  /// a converged solution.
  NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) override;
  /// The same into `out`, whose vectors are reused: no heap allocation once `out` has been
  /// filled by an earlier solve of the same Nlp.
  void solve(Nlp& nlp, const NlpPoint& start, NlpSolveResult& out);

  /// Real-time iteration, preparation phase: linearize `nlp` at `guess` (w; duals optional).
  void prepare(Nlp& nlp, const NlpPoint& guess);
  /// Real-time iteration, feedback phase: the QP step for the initial state x0 (dim x_size[0])
  /// from the last preparation; the result point is guess + step.
  NlpSolveResult feedback(Nlp& nlp, const Eigen::VectorXd& x0);
  void feedback(Nlp& nlp, const Eigen::VectorXd& x0, NlpSolveResult& out);
  /// The last QP (for tests and diagnostics).
  const OcpQp& lastQp() const;

 private:
  /// Full SQP from `start`. stop_violation >= 0: stop at the first iterate whose violation is
  /// at most it (a real-time rescue), reported with that tolerance.
  void solveFull(Nlp& nlp, const NlpPoint& start, NlpSolveResult& out,
                 double stop_violation = -1.0);
  struct Impl;
  SqpSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cotrans
