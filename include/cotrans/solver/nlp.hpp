// A smooth nonlinear program and the solver interface every NLP solver implements.
//   min_w f(w)  s.t.  g_lo <= g(w) <= g_hi,  w_lo <= w <= w_hi
// with a constraint Jacobian of fixed sparsity. Equalities have g_lo = g_hi.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace cotrans {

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
  NlpPoint point;
  bool ok() const { return status == SolveStatus::kSolved || status == SolveStatus::kAcceptable; }
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  /// Solves from `start` (its duals are used when warm starting and sized right).
  virtual NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) = 0;
};

}  // namespace cotrans
