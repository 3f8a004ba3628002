// A smooth nonlinear program and the solver interface every NLP solver implements.
//   min_w f(w)  s.t.  g_lo <= g(w) <= g_hi,  w_lo <= w <= w_hi
// with a constraint Jacobian of fixed sparsity. Equalities have g_lo = g_hi.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace cotrans {

/// The stage-wise structure of a multiple-shooting optimal control problem inside an Nlp, for
/// structure-exploiting solvers (solver/sqp_solver.hpp). Stage k = 0..N owns the contiguous
/// variables x_k (x_start[k], x_size[k]) and u_k (u_start[k], u_size[k]); u_N may hold extra
/// variables (slacks of a soft terminal set). Rows init_row .. init_row + x_size[0] - 1 read
/// g = x_0 - x_0,measured; rows dyn_row[k] .. + x_size[k+1] - 1 read g = Phi_k(x_k, u_k) -
/// x_{k+1}. Every other row may depend on the variables of one stage k and on u_{k-1}.
struct OcpLayout {
  int N = 0;
  std::vector<int> x_start, x_size, u_start, u_size;  ///< k = 0..N
  int init_row = 0;
  std::vector<int> dyn_row;  ///< k = 0..N-1
};

/// The layout of w = [x_0, u_0, x_1, u_1, ..., u_{N-1}, x_N, (extra)] with nx states and nu
/// inputs per stage, `extra` trailing variables as u_N, row 0.. the initial state and the
/// dynamics rows of stage k at dyn_row0 + k nx (the layout of cotrans's OCPs).
inline OcpLayout interleavedLayout(int N, int nx, int nu, int extra, int dyn_row0) {
  OcpLayout l;
  l.N = N;
  for (int k = 0; k <= N; ++k) {
    l.x_start.push_back(k * (nx + nu));
    l.x_size.push_back(nx);
    l.u_start.push_back(k * (nx + nu) + nx);  // u_N: the extra variables after x_N
    l.u_size.push_back(k < N ? nu : extra);
  }
  l.init_row = 0;
  for (int k = 0; k < N; ++k) l.dyn_row.push_back(dyn_row0 + k * nx);
  return l;
}

class Nlp {
 public:
  virtual ~Nlp() = default;
  virtual int numVariables() const = 0;
  virtual int numConstraints() const = 0;
  virtual void bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
                      Eigen::VectorXd& g_hi) const = 0;
  /// (row, column) of every structurally nonzero Jacobian entry; fixed for the NLP's lifetime.
  virtual void jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const = 0;
  virtual double objective(const Eigen::VectorXd& w) = 0;
  virtual void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) = 0;
  virtual void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) = 0;
  /// Jacobian values in the order of jacobianStructure().
  virtual void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) = 0;
  /// Optional Hessian of the Lagrangian (lower triangle). An NLP that returns false from
  /// hessianStructure leaves the Hessian to the solver's quasi-Newton approximation. An
  /// approximation (Gauss-Newton) may be returned; it must be positive semi-definite.
  virtual bool hessianStructure(std::vector<int>& /*rows*/, std::vector<int>& /*cols*/) const {
    return false;
  }
  virtual void hessianValues(const Eigen::VectorXd& /*w*/, double /*objective_factor*/,
                             const Eigen::VectorXd& /*lambda*/, Eigen::VectorXd& /*values*/) {}
  /// Everything one SQP iteration needs at w, in one call: objective, gradient, constraints,
  /// Jacobian values (jacobianStructure order) and Hessian values (hessianStructure order; left
  /// alone when hessianStructure returns false). The default calls the separate evaluations. An
  /// NLP whose values fall out of its derivative passes (forward-mode AD yields both) overrides
  /// it to evaluate once.
  virtual void linearization(const Eigen::VectorXd& w, double objective_factor,
                             const Eigen::VectorXd& lambda, double& f, Eigen::VectorXd& grad,
                             Eigen::VectorXd& g, Eigen::VectorXd& jac, Eigen::VectorXd& hess) {
    f = objective(w);
    objectiveGradient(w, grad);
    constraints(w, g);
    jacobianValues(w, jac);
    hessianValues(w, objective_factor, lambda, hess);
  }
  /// The objective and the constraints at w in one call (a trial point, a reported point). The
  /// default calls the two; an NLP whose evaluations are independent tasks overrides it to run
  /// them in one parallel pass. The same values as the separate calls, bit for bit.
  virtual void evaluate(const Eigen::VectorXd& w, double& f, Eigen::VectorXd& g) {
    f = objective(w);
    constraints(w, g);
  }
  /// Soft constraints with exact L1 penalties. An NLP may declare a penalty rho_g(r) >= 0 per
  /// constraint row (dim numConstraints) and rho_w(v) >= 0 per variable's bounds (dim
  /// numVariables); 0 keeps the row or bound hard. Every solver then solves the exact-penalty
  /// problem in which a soft row g_lo <= g(w) <= g_hi reads
  ///   g_lo <= g(w) - p + n <= g_hi,  p, n >= 0,  cost + rho_g (p + n)
  /// (elastic variables p, n; a soft bound w_lo <= w_v <= w_hi the same with w_v for g). Its
  /// solution is the hard problem's whenever that is feasible with multipliers below the
  /// penalties (an exact penalty), and it exists whenever the hard rows and bounds can be met.
  /// Returns false (the default: nothing soft; rho_g, rho_w are left alone) or true with both
  /// vectors filled (resized to their dims). The penalties may change between solves (e.g. an
  /// OCP's recovery mode, AgentOcp::setRecovery) but not during one. Solvers report softened
  /// violations apart (NlpSolveResult::soft_violation). The SQP (solver/sqp_solver.hpp) takes soft
  /// inequality or equality rows other than the initial-state and dynamics rows, and soft bounds
  /// of any variable but x_0 (which has none); Ipopt takes any, through ElasticNlp.
  virtual bool softPenalties(Eigen::VectorXd& /*rho_g*/, Eigen::VectorXd& /*rho_w*/) const {
    return false;
  }
  /// The optimal-control structure of the NLP; false if it has none.
  virtual bool ocpLayout(OcpLayout& /*layout*/) const { return false; }
  /// With an OcpLayout: phi = Phi_k(x_k, u_k), the state the dynamics rows of stage k
  /// (k = 0..N-1) ask x_{k+1} to equal, at w; phi has the size of x_{k+1}. False: not provided.
  virtual bool stageTransition(int /*k*/, const Eigen::VectorXd& /*w*/, Eigen::VectorXd& /*phi*/) {
    return false;
  }
};

struct NlpSolverSettings {
  int max_iterations = 200;
  double tolerance = 1e-6;  ///< KKT tolerance
  double constraint_tolerance = 1e-6;
  double max_cpu_time_s = 5.0;
  bool warm_start = true;  ///< start from the given primal and dual point
  int print_level = 0;     ///< solver's own output (0: none)
};

enum class SolveStatus { kSolved, kAcceptable, kInfeasible, kMaxIterations, kError };
const char* toString(SolveStatus s);
/// The status named by toString; none for any other text.
std::optional<SolveStatus> solveStatusFromString(std::string_view text);

/// Primal and dual point of an NLP (duals of g and of the lower/upper variable bounds).
struct NlpPoint {
  Eigen::VectorXd w, lambda_g, z_lo, z_hi;
};

struct NlpSolveResult {
  SolveStatus status = SolveStatus::kError;
  int iterations = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;  ///< max bound/constraint violation at the result
  double solve_time_s = 0.0;
  /// Real-time iterations: the part computed before the measured state is needed (linearizing
  /// at the shifted guess) and after it (the QP); both are inside solve_time_s.
  double preparation_time_s = 0.0, feedback_time_s = 0.0;
  int qp_iterations = 0;  ///< structure-exploiting solvers: interior point iterations in all
  /// The SQP: QPs solved a second time with SqpSettings::qp_retry after a numerical error.
  int qp_retries = 0;
  /// Real-time SQP: the stages whose successor states were simulated again from the QP's
  /// inputs (SqpSettings::rti_rollout; 0: none).
  int rollout_stages = 0;
  /// Dual infeasibility |grad f + J^T lambda_g - z_lo + z_hi|_inf of the reported multipliers:
  /// Ipopt's unscaled dual infeasibility at its last iterate; the SQP's at its last
  /// linearization point with the multipliers of the last QP.
  double stationarity = 0.0;
  /// The largest constraint violation a usable result may have: the solver's tolerance for a
  /// converged solve, a looser one for a real-time iteration, which does not converge per sample.
  double violation_tolerance = 1e-6;
  /// The largest violation of a variable bound or an inequality row at the result (the rows
  /// the applied plan must respect), and the most a usable result may have. Solvers that judge
  /// every row by violation_tolerance leave the tolerance infinite; a real-time iteration,
  /// whose dynamics defects may stay up to violation_tolerance, holds its inequalities to
  /// SqpSettings::rti_inequality_tolerance.
  double inequality_violation = 0.0;
  double inequality_tolerance = std::numeric_limits<double>::infinity();
  /// With soft rows or bounds (Nlp::softPenalties): the largest violation of a softened row or
  /// bound, and the largest of every other (hard) row and bound. constraint_violation is the
  /// larger of the two; inequality_violation excludes the softened ones. Without any soft row:
  /// soft_violation = 0 and hard_violation = constraint_violation.
  double soft_violation = 0.0;
  double hard_violation = 0.0;
  NlpPoint point;
  bool ok() const { return status == SolveStatus::kSolved || status == SolveStatus::kAcceptable; }
};

/// The largest violations of the bounds and rows at w (g = g(w)), split by the penalties of
/// Nlp::softPenalties (empty vectors: everything hard): hard = over rows and bounds with rho 0,
/// soft = over those with rho > 0.
void splitViolation(const Eigen::VectorXd& w, const Eigen::VectorXd& g, const Eigen::VectorXd& w_lo,
                    const Eigen::VectorXd& w_hi, const Eigen::VectorXd& g_lo,
                    const Eigen::VectorXd& g_hi, const Eigen::VectorXd& rho_g,
                    const Eigen::VectorXd& rho_w, double& hard, double& soft);

/// The exact-penalty (elastic) form of an Nlp with soft rows or bounds (Nlp::softPenalties), as
/// an Nlp every solver can take: variables [w; p, n of every soft row; p, n of every soft bound],
/// rows [g(w) with -p + n on the soft rows; w_v - p + n for every soft bound, within the bounds
/// of w_v] (the soft variables keep no bound of their own), cost f(w) + sum rho (p + n), p, n >=
/// 0. The Hessian is the wrapped NLP's (the added terms are linear). No OcpLayout (the added
/// columns belong to no stage): for solvers that do not need one (Ipopt). The penalties are read
/// when it is built.
class ElasticNlp final : public Nlp {
 public:
  explicit ElasticNlp(Nlp& base);
  /// Rows and bounds the penalties soften (false: a plain copy of the base NLP).
  bool anySoft() const { return !soft_rows_.empty() || !soft_vars_.empty(); }
  int numVariables() const override { return n_ + 2 * ns(); }
  int numConstraints() const override { return m_ + static_cast<int>(soft_vars_.size()); }
  void bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override;
  void jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const override;
  double objective(const Eigen::VectorXd& w) override;
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) override;
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override;
  void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) override;
  bool hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const override;
  void hessianValues(const Eigen::VectorXd& w, double objective_factor,
                     const Eigen::VectorXd& lambda, Eigen::VectorXd& values) override;
  /// A point of the elastic NLP from one of the base: the elastic variables at the smallest
  /// values that meet their rows at w (p = max(0, g - g_hi), n = max(0, g_lo - g)), the duals
  /// of the base rows and bounds kept (those of a softened bound move to its row), the rest 0.
  NlpPoint lift(const NlpPoint& base_point);
  /// The base NLP's part of an elastic point (w, the duals of its rows and bounds; a softened
  /// bound's from its row: z_lo = max(-lambda, 0), z_hi = max(lambda, 0)).
  NlpPoint project(const NlpPoint& elastic_point) const;
  const Eigen::VectorXd& rowPenalties() const { return rho_g_; }
  const Eigen::VectorXd& boundPenalties() const { return rho_w_; }

 private:
  int ns() const { return static_cast<int>(soft_rows_.size() + soft_vars_.size()); }
  void baseOf(const Eigen::VectorXd& w);  // w_ = the base variables of w
  Nlp& base_;
  int n_ = 0, m_ = 0;
  Eigen::VectorXd rho_g_, rho_w_;
  std::vector<int> soft_rows_, soft_vars_;  // the softened rows and variables of the base
  std::vector<int> brows_, bcols_;          // the base Jacobian's structure
  Eigen::VectorXd w_, gb_, jb_;
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  /// Solves from `start` (its duals are used when warm starting and sized right).
  virtual NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) = 0;
};

}  // namespace cotrans
