// A quadratic program with the stage-wise structure of an optimal control problem, and a
// structure-exploiting primal-dual interior point solver for it (Riccati recursion on the
// Newton system, Mehrotra predictor-corrector), written for cotrans in the manner of HPIPM
// (Frison and Diehl, 2020), which is not packaged for Debian. Tested against Ipopt on the same
// QPs in dense form and against the KKT conditions (tests/solver/test_ocp_qp.cpp).
//
//   min  sum_{k=0}^{N} 1/2 [x_k; u_k]^T [Q_k S_k^T; S_k R_k] [x_k; u_k] + q_k^T x_k + r_k^T u_k
//                       + sum of rho_k,i (s_lo,k,i + s_up,k,i)            (soft rows and bounds)
//   s.t. x_{k+1} = A_k x_k + B_k u_k + b_k                                 k = 0..N-1
//        x_0 = x0 (fixed: the initial state is a parameter, not a variable)
//        lbx_k <= x_k <= ubx_k,  lbu_k <= u_k <= ubu_k   (k >= 1 for x; soft ones +- their s)
//        lg_k - s_lo <= C_k x_k + D_k u_k <= ug_k + s_up,  s >= 0           (s = 0 on hard rows)
// Infinite bounds are absent constraints; lg = ug gives an equality. Stage N may have inputs
// (nu_N > 0, e.g. slack variables of an NLP) and has no dynamics.
//
// Multipliers: pi_{k+1} of the dynamics (Lagrangian term pi^T (A x + B u + b - x_{k+1})),
// lam_* >= 0 of the inequalities; at the solution
//   Q x + S^T u + q + A^T pi_{k+1} - pi_k + C^T (lam_ug - lam_lg) + (lam_ubx - lam_lbx) = 0 and
//   R u + S x + r + B^T pi_{k+1} + D^T (lam_ug - lam_lg) + (lam_ubu - lam_lbu) = 0.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace cotrans {

/// Dimensions of an OcpQp: nx[k], nu[k], ng[k] for k = 0..N.
struct OcpQpDims {
  int N = 0;
  std::vector<int> nx, nu, ng;
  void resize(int horizon);  ///< N = horizon, every dimension 0
};

/// The data of one QP. Every matrix and vector is sized by `OcpQp(dims)` and filled by the user.
struct OcpQp {
  OcpQp() = default;
  explicit OcpQp(const OcpQpDims& dims);
  OcpQpDims dims;
  Eigen::VectorXd x0;                     ///< fixed initial state (nx[0])
  std::vector<Eigen::MatrixXd> A, B;      ///< k = 0..N-1
  std::vector<Eigen::VectorXd> b;         ///< k = 0..N-1
  std::vector<Eigen::MatrixXd> Q, S, R;   ///< k = 0..N; S is nu x nx
  std::vector<Eigen::VectorXd> q, r;      ///< k = 0..N
  std::vector<Eigen::VectorXd> lbx, ubx;  ///< k = 0..N (ignored at k = 0: x_0 is fixed)
  std::vector<Eigen::VectorXd> lbu, ubu;  ///< k = 0..N
  std::vector<Eigen::MatrixXd> C, D;      ///< ng x nx, ng x nu
  std::vector<Eigen::VectorXd> lg, ug;    ///< k = 0..N
  /// L1 penalty rho >= 0 per general row; 0 makes the row hard. A soft row gets slacks
  /// s_lo, s_up >= 0 with cost rho (s_lo + s_up): an exact penalty, i.e. the solution equals
  /// the hard one whenever that is feasible with multipliers below rho.
  std::vector<Eigen::VectorXd> soft;
  /// The same for the bounds: an L1 penalty per state bound (k >= 1; nx[k]) and per input bound
  /// (nu[k]), 0 hard. A soft bound lbx - s_lo <= x <= ubx + s_up, s >= 0, costs rho (s_lo +
  /// s_up). Empty vectors (a QP filled by hand) are hard bounds.
  std::vector<Eigen::VectorXd> soft_x, soft_u;
};

/// Solution: primal, slacks of soft rows and every multiplier.
struct OcpQpSolution {
  OcpQpSolution() = default;
  explicit OcpQpSolution(const OcpQpDims& dims);
  std::vector<Eigen::VectorXd> x, u;  ///< x[0] = x0
  std::vector<Eigen::VectorXd> pi;    ///< pi[k] of x_{k} = A x_{k-1} + ..., k = 1..N (pi[0] = 0)
  std::vector<Eigen::VectorXd> lam_lbx, lam_ubx, lam_lbu, lam_ubu, lam_lg, lam_ug;
  std::vector<Eigen::VectorXd> s_lg, s_ug;  ///< slacks of the soft rows (0 on hard rows)
  /// slacks of the soft bounds (0 on hard bounds; left alone when not sized)
  std::vector<Eigen::VectorXd> s_lbx, s_ubx, s_lbu, s_ubu;
};

struct OcpQpSettings {
  int max_iterations = 60;
  // relative tolerances: see OcpQpResult::scale_*
  double tol_stationarity = 1e-12;     ///< infinity norm of the Lagrangian gradient
  double tol_equality = 1e-10;         ///< dynamics residual
  double tol_inequality = 1e-10;       ///< inequality residual
  double tol_complementarity = 1e-12;  ///< mean complementarity mu
  double regularization = 1e-12;       ///< added to the reduced input Hessians of the Riccati sweep
  double fraction_to_boundary = 0.995;
  /// Hard equalities (lower = upper bound) keep a free multiplier y and enter the Newton system
  /// as -a^T dv - delta dy = r (primal-dual regularization delta): the residual is recomputed
  /// exactly every iteration, so delta changes the steps, not the solution.
  double equality_regularization = 1e-9;
  /// An iterate whose primal variables exceed this (infinity norm) while the objective falls is
  /// tested for a direction of unbounded descent; multipliers that exceed it, for a certificate
  /// of infeasibility.
  double divergence = 1e9;
  double init_slack = 1.0;  ///< initial slacks and multipliers of the inequalities
};

/// kSolved: every residual within its tolerance times its scale (OcpQpResult::scale_*).
/// kAcceptable: the next step or factorization overflowed (end of the central path in double
/// precision); the last iterate meets 1e4 times the tolerances and is returned.
enum class OcpQpStatus {
  kSolved,
  kAcceptable,
  kMaxIterations,
  kInfeasible,
  kUnbounded,
  kNumericalError
};
const char* toString(OcpQpStatus s);

struct OcpQpResult {
  OcpQpStatus status = OcpQpStatus::kNumericalError;
  int iterations = 0;
  double objective = 0.0;
  double res_stationarity = 0.0, res_equality = 0.0, res_inequality = 0.0, mu = 0.0;
  /// The tolerances are relative: kSolved means res_stationarity <= tol_stationarity *
  /// scale_stationarity, and so on. scale_stationarity = max(1 + |q|, 1 + |r|, 1 + rho,
  /// |net multiplier| |[C D]|, |pi| |[A B]|) (infinity norms; a net multiplier is lower minus
  /// upper side of a row or bound), scale_equality = 1 + max(|x0|, |b|), scale_inequality = 1 +
  /// max |finite bound|, scale_complementarity = max(1 + |q|, 1 + |r|).
  double scale_stationarity = 1.0, scale_equality = 1.0, scale_inequality = 1.0,
         scale_complementarity = 1.0;
  double solve_time_s = 0.0;
  bool ok() const { return status == OcpQpStatus::kSolved || status == OcpQpStatus::kAcceptable; }
};

/// Riccati-based primal-dual interior point solver. Construct (or `setup`) once for given
/// dimensions: every work array is allocated there, and `solve` does not touch the heap.
class OcpQpIpm {
 public:
  OcpQpIpm();
  explicit OcpQpIpm(const OcpQpDims& dims, const OcpQpSettings& settings = {});
  ~OcpQpIpm();
  OcpQpIpm(OcpQpIpm&&) noexcept;
  OcpQpIpm& operator=(OcpQpIpm&&) noexcept;
  void setup(const OcpQpDims& dims, const OcpQpSettings& settings = {});
  OcpQpSettings& settings() { return settings_; }
  const OcpQpDims& dims() const { return dims_; }

  /// Solves `qp` into `sol` (sized for the same dims). Inputs are not modified.
  OcpQpResult solve(const OcpQp& qp, OcpQpSolution& sol);

 private:
  struct Stage;
  static double slotValue(const Stage& s, int j, const Eigen::VectorXd& u, const Eigen::VectorXd& x,
                          const Eigen::VectorXd& g);
  void computeResiduals(const OcpQp& qp);
  bool factorize(const OcpQp& qp);
  void solveDirection(const OcpQp& qp, bool corrector, double sigma_mu);
  void reducedGradient(const OcpQp& qp, int k);
  void backwardVectorStep(const OcpQp& qp, int k);
  void inequalityDirections(const OcpQp& qp, int k);
  double maxStep() const;
  double objectiveValue(const OcpQp& qp) const;
  bool unboundedDirection(const OcpQp& qp) const;
  bool infeasibilityCertificate(const OcpQp& qp) const;

  // the phases of solve
  /// Scales of the data for the relative stopping tests (OcpQpResult::scale_*: stat, eq, in;
  /// rho: 1 + the largest penalty) and the largest entries of [C D] and [A B].
  struct DataScales {
    double stat = 1.0, eq = 1.0, in = 1.0, rho = 1.0;
    double mat_c = 1.0, mat_a = 1.0;
  };
  /// One iterate's residual norms (stationarity, dynamics, inequalities), mean
  /// complementarity, largest primal value, multiplier, net multiplier and pi, and the scale of
  /// its stationarity.
  struct IterateMeasures {
    double rs = 0.0, re = 0.0, ri = 0.0, mu = 0.0;
    double vmax = 0.0, lmax = 0.0, lnet = 0.0, pmax = 0.0;
    double stat_scale = 1.0;
  };
  DataScales dataScales(const OcpQp& qp) const;
  void findSparsity(const OcpQp& qp);
  void initialiseIterate(const OcpQp& qp, DataScales& sc);
  int initialiseSlots(const OcpQp& qp, int k, DataScales& sc);
  void initialiseSlacks(const OcpQp& qp);
  IterateMeasures measureIterate() const;
  void recordIterate(int it, const IterateMeasures& m, const DataScales& sc,
                     OcpQpResult& res) const;
  bool withinTolerances(const IterateMeasures& m, const DataScales& sc, double factor) const;
  bool terminationTest(const OcpQp& qp, int it, bool restored, const IterateMeasures& m,
                       const DataScales& sc, OcpQpStatus& status) const;
  bool detectInfeasibleOrUnbounded(const OcpQp& qp, int it, const IterateMeasures& m,
                                   const DataScales& sc, OcpQpStatus& status) const;
  void newtonWeights();
  void predictorDirection(const OcpQp& qp);
  void correctorDirection(const OcpQp& qp, const IterateMeasures& m, const DataScales& sc);
  void takeStep();
  void fillSolution(OcpQpSolution& sol) const;

  OcpQpDims dims_;
  OcpQpSettings settings_;
  std::vector<Stage> st_;
  int n_ineq_ = 0;  ///< number of one-sided inequalities (with slack pairs counted once each)
};

/// Objective of a primal point of `qp` (slacks included).
double ocpQpObjective(const OcpQp& qp, const OcpQpSolution& sol);

}  // namespace cotrans
