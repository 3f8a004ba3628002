// One agent's finite-horizon optimal control problem, transcribed by multiple shooting into an
// Nlp (paper, Section 4).
//
// Leader, eqs. (mpc_minimazation)-(mpc_terminal_set):
//   min  sum_{k<N} h (e_k^T Q e_k + u_k^T R u_k) + e_N^T P e_N  (+ rho s, soft terminal set)
//   e_k = [x_O1(q_k) - x_des; v_O1(q_k, qd_k)]
//   s.t. x_0 = measured state, x_{k+1} = Phi(x_k, u_k) (RK4 on f~_1, eq. main_system),
//        x_k in X_1 (k = 1..N): joint limits, joint speeds, ||alpha_dot|| <= bound,
//        |det(J J^T)| >= eps, agent and object volumes clear of every obstacle, agent volumes
//        clear of the other agents' volumes (at their current states),
//        u_k in U_1: |u| <= u_max, |u_k - u_{k-1}| <= h du_max,
//        terminal set V(e_N) = e_N^T P e_N <= epsilon_1 (hard, soft with exact L1 penalty, or off).
// Follower i, eq. (mpc_followers): the same dynamics and constraints for agent i; the paper's
// equalities x_Oi(q_k) = x_O1,k, v_Oi = v_O1,k are over-determined in discrete time (8 equations
// per node against 4 inputs per stage for the example), so they are enforced as a weighted
// least-squares tracking of the leader's transmitted object trajectory, whose residual is
// reported by the caller; the other agents' volumes are the predictions of higher-priority
// agents (per node) and the current volumes of lower-priority agents.
// Variables w = [x_0, u_0, x_1, u_1, ..., u_{N-1}, x_N, (s)].
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "cotrans/common/parallel.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/solver/nlp.hpp"

namespace cotrans {

enum class AgentRole { kLeader, kFollower };
enum class TerminalMode { kHard, kSoft, kOff };

struct AgentOcpSettings {
  AgentRole role = AgentRole::kLeader;
  int horizon = 5;          ///< N stages, T_p = N h
  double dt = 0.1;          ///< h, sampling period
  int substeps = 1;         ///< RK4 steps per stage (integrator: classical RK4, step h / substeps)
  Eigen::VectorXd Q, R, P;  ///< diagonals: Q, P of dim 2m (error), R of dim m (input)
  TerminalMode terminal = TerminalMode::kOff;
  double epsilon_terminal = 0.01;   ///< epsilon_1
  double terminal_penalty = 100.0;  ///< rho of the soft terminal set
  Eigen::VectorXd u_max;            ///< |u_j| bound per task component (dim m)
  double du_max = std::numeric_limits<double>::infinity();  ///< |du/dt| bound per component
  double det_eps = 1e-3;                                    ///< eps of |det(J J^T)| >= eps
  double clearance = 0.0;  ///< separation functions sigma >= clearance
  /// Relative tightening of every speed bound inside the OCP (joint speeds, arm speed, the
  /// followers' implied arm rates): bound (1 - speed_margin). The bounds hold at the nodes of
  /// the controller's model only; the margin absorbs the intersample overshoot on the plant.
  double speed_margin = 0.0;
  /// Tightening of the joint position limits inside the OCP (rad or m, each side of every
  /// finite limit, the followers' implied joint rows included) and relative tightening of the
  /// singularity bound (abs(det(J J^T)) >= det_eps (1 + det_margin)). The bounds themselves
  /// are the problem's; the margins absorb what the plant does between the nodes and what the
  /// model does not see, as speed_margin does for the speeds. 0: the paper's sets.
  double position_margin = 0.0;
  double det_margin = 0.0;
  /// Fallback braking gain (N s/m, N m s/rad): u = u_g - brake_gain v_O (agent/fallback.hpp).
  double brake_gain = 5.0;
  /// Recovery from outside the tightened set (not in the paper; docs/controllers.md): when the
  /// hard problem's solve is not usable, the controller solves again in recovery mode
  /// (AgentOcp::setRecovery), in which the state constraints the state is outside of are soft
  /// at the nodes k >= 1 with an exact L1 penalty, and applies that solution's first input
  /// before it falls back to the shifted plan or the brake. false (the default): the fallback
  /// as before. Opt-in: with the state inside every tightened set but infeasible (momentum),
  /// every state constraint is softened, and a recovery plan can then trade one constraint for
  /// another on the plant (docs/controllers.md, "Recovery").
  bool recovery = false;
  /// L1 penalty of a softened row or bound in recovery mode, per unit of its violation, relative
  /// to the cost's scale: rho = recovery_penalty max(1, largest diagonal weight of Q, R (leader)
  /// or track_weight, R (follower)). Large, so that the recovery solution is the hard one
  /// whenever that is feasible (an exact penalty) and otherwise the one closest to the set.
  double recovery_penalty = 1e3;
  /// Follower: the leader's plan counts as infeasible for this follower when the tracking
  /// residual max_k |x_Oi,k - x_O1,k| + |v_Oi,k - v_O1,k| of its solution exceeds this.
  double track_tolerance = 0.05;
  Eigen::VectorXd track_weight;  ///< follower: weights of [x_O - ref; v_O - ref] (dim 2m)
  /// Penalize u - u_g instead of u, u_g = J_Oi^-T g~_i(q_0) the wrench that holds the agent's
  /// share still against gravity at the measured configuration. The paper's u^T R u cannot
  /// vanish at the goal under gravity, so its optimum trades a steady offset and drift for a
  /// smaller holding wrench; false gives the paper's cost.
  bool gravity_compensated_cost = true;
  /// Leader: replace P by the LQR cost-to-go at the goal (lqrTerminalWeight); false keeps the
  /// paper's P. With the paper's P = 0.5 I and T_p = 0.5 s the closed loop creeps toward the
  /// goal (docs/controllers.md).
  bool lqr_terminal_weight = true;
  int num_obstacles = 0;
  int num_other_volumes = 0;  ///< volumes of all other agents (fixed count)
  /// Leader: followers' volumes carried rigidly with the object over the horizon and kept clear
  /// of the obstacles (see AgentOcpInput::attached). 0 gives the paper's X_1.
  int num_attached_volumes = 0;
  /// Leader: the followers' arm-speed bounds ||alpha_dot_l|| <= bound_l, imposed on the arm rates
  /// the planned object velocity implies for them (AgentOcpInput::follower_rate_maps). Empty
  /// gives the paper's X_1, in which a follower may be unable to keep up.
  std::vector<double> follower_arm_speed_limits;
  /// Leader: the followers' finite joint limits [lower, upper] (one pair of vectors of dim n_l
  /// per follower; infinite entries give no row), imposed on the joint positions the planned
  /// object pose implies for them (AgentOcpInput::follower_pose_maps). Empty gives the paper's
  /// X_1, in which a follower may be driven into its joint limits and stop tracking.
  std::vector<Eigen::VectorXd> follower_q_lower, follower_q_upper;
  /// Leader: the followers' coupled models (robot, object, grasp), one per follower in priority
  /// order. Given, the followers' rows above are exact at every node instead of first order
  /// about t_j: the follower's configuration q_l(k) solves x_Ol(q_l(k)) = x_O1(q_k) (rigid
  /// grasps; inverseKinematics for the planned object pose of node k, seeded by the solution of
  /// the same node last time), the implied joint rows are q_l(k), the implied arm rates are the
  /// arm rows of the minimum-norm (J_lO J_l)^+ v_O1,k at q_l(k), and with
  /// bound_follower_singularity each follower gets the row |det(J_l J_l^T)|(q_l(k)) >= det_eps
  /// (1 + det_margin), the bound of its own X_l. The rows are exact in value and first
  /// derivative at the iterate (dq_l/dx_O from the follower's exact object-pose Jacobian), so
  /// the leader's plan is one the followers can follow within their own constraints. Empty: the
  /// first-order maps of AgentOcpInput (follower_rate_maps, follower_pose_maps).
  std::vector<CoupledAgentModel> follower_models;
  bool bound_follower_singularity = false;
  /// Leader with follower_models: the followers' input boxes |u_l| <= u_max_l (1 -
  /// follower_input_margin), one vector of dim m per follower (empty: no rows), imposed at every
  /// stage k < N on the wrench u_l,k follower l needs to move along the planned object motion:
  /// its coupled dynamics (eq. coupled dynamics 2) at q_l(k), qd_l(k) and the object
  /// acceleration the leader's own dynamics give at (x_k, u_k), u_l = J_lO^T (M~_l qdd_l +
  /// C~_l qd_l + g~_l); and, for each joint of the follower with a finite effort_limit, the
  /// torque bound (same margin) on tau_l = J_l^T u_l (+ tau_bar_l), eq. (tau and u). Without them
  /// the leader plans object motions whose share a follower cannot produce: it saturates, misses
  /// the plan and the team fights (issue 16).
  std::vector<Eigen::VectorXd> follower_u_max;
  double follower_input_margin = 0.0;
  /// Leader with follower_u_max: the followers' input-rate bounds du_max_l (one per follower;
  /// empty: no rows), each imposed with the same margin at every stage k < N on the change of
  /// the wrench u_l,k that the leader's own input change makes, |u_l(x_k, u_k) - u_l(x_k,
  /// u_{k-1})| <= h du_max_l (1 - follower_input_margin), u_{-1} = input().u_prev: the object
  /// acceleration of the plan may not change faster than a follower's share of it can. Without
  /// them the leader's plan swerved faster than its followers' rate bounds let them follow;
  /// the team's inputs then disagreed and the plant broke the followers' arm-speed bound their
  /// own plans held (generated seed 24, docs/generated-scenarios.md).
  std::vector<double> follower_du_max;
  /// Leader: the rows of follower_u_max and follower_du_max soft in every solve, not only in
  /// recovery mode, with the exact L1 penalty recoveryPenalty() per unit of violation. They bound
  /// no robot (each follower bounds its own input in its own OCP) and say only whether the
  /// followers can follow the plan: the solution is the hard one whenever that exists (an exact
  /// penalty), and when a follower has fallen behind (its applied input far from what the plan
  /// needs of it) the leader still plans instead of failing and braking. false: hard rows.
  bool soft_follower_inputs = false;
  /// L1 penalty of those soft rows outside recovery mode, relative to the cost's scale as
  /// recovery_penalty (rho = follower_input_penalty max(1, Q, R)). Lower than recovery_penalty:
  /// with 1e3 the leader's QPs of generated seed 1 failed numerically once a follower fell behind
  /// and its brake broke its singularity bound; with 100 every hard constraint held on all 30
  /// generated seeds (docs/generated-scenarios.md).
  double follower_input_penalty = 100.0;
  /// Relative tightening of the joint input bounds inside the OCP (Problem 1's |tau_k| <=
  /// tau_bar and |tau_dot_k| <= tau_dot_bar, Joint::effort_limit and effort_rate_limit): bound
  /// (1 - torque_margin). The rows hold at the nodes; the margin absorbs the change of J(q) over
  /// an interval on the plant, as speed_margin does for the speeds.
  double torque_margin = 0.05;
  /// Threads one linearization uses (its stages and nodes are independent tasks on
  /// WorkerPool::instance()); 0: every hardware thread. The results do not depend on it.
  int threads = 0;
  /// The dynamics' Jacobians take the agent terms' derivatives in closed form
  /// (coupledDynamicsJacobianAnalytic, model/coupled_jacobian.hpp: computeAgentTermsDerivatives
  /// once in doubles, the object and grasp part in Dual<8>); false: forward-mode AD of the whole
  /// of coupledDynamics in Dual<8> (coupledDynamicsJacobian). The same Jacobians up to rounding.
  bool analytic_agent_derivatives = true;
  /// The controller prefetches the next warm start's stage sensitivities in the background
  /// (AgentOcp::prefetchDynamics) after each solve. The results do not depend on it.
  bool prefetch = true;
};

/// What changes from one solve to the next.
struct AgentOcpInput {
  VecX<double> x0;      ///< measured [q; qd]
  VecT<double> u_prev;  ///< input applied in the previous interval (input-rate constraint)
  VecT<double> u_ref;   ///< reference of the input cost (set by updateInputReference)
  VecT<double> x_des;   ///< leader: goal pose of the object
  std::vector<VecT<double>> ref_x_O, ref_v_O;  ///< follower: leader's object trajectory, k=0..N
  std::vector<Ellipsoid> obstacles;
  /// others[k][j]: other agents' volumes at node k (k = 0..N), in the world frame: the
  /// higher-priority agents' transmitted predictions (eq. mpc_constrained_set_1 followers all s),
  /// and with the paper's rule (ControllerSpec::carry_lower_priority_volumes false) the
  /// lower-priority agents' volumes at t_j held fixed (eq. mpc_constrained_set_1 followers).
  std::vector<std::vector<WorldEllipsoid<double>>> others;
  /// Other agents' volumes at t_j in the object frame of this agent's kinematics (centre and
  /// shape relative to its object pose x_O(q_i(t_j))), carried with its planned object pose at
  /// every node: the lower-priority and passive agents, which grasp the same object. Held fixed
  /// in the world (the paper's q_l(t_j)), they stop an agent behind another in the direction of
  /// motion: every node must keep its clearance to where the other was at t_j, a speed limit
  /// the leader's plan does not know (docs/controllers.md). Not in the paper.
  /// others[k].size() + carried_others.size() = AgentOcpSettings::num_other_volumes.
  std::vector<WorldEllipsoid<double>> carried_others;
  /// Leader: the followers' volumes at t_j in the object frame (centre and shape relative to
  /// the object pose at t_j). The paper's X_1 ignores the followers' bodies, so its leader can
  /// plan an object path that drives a follower into an obstacle (Assumption 3 then fails);
  /// carrying them with the object keeps the whole team clear, to first order in the followers'
  /// reconfiguration over one horizon.
  std::vector<WorldEllipsoid<double>> attached;
  /// Leader: for each follower l, the map A_l from the object velocity v_O to its arm rates
  /// alpha_dot_l at t_j (rows of the minimum-norm inverse of J_lO J_l).
  std::vector<Eigen::MatrixXd> follower_rate_maps;
  /// Leader: for each follower l, its joint positions q_l at t_j and the map B_l from the object
  /// pose change to its joint change (minimum-norm inverse of dx_Ol/dq_l at t_j): the implied
  /// q_l(k) = q_l + B_l (x_O(k) - x_O0), first order, with x_O0 the object pose at t_j.
  std::vector<VecJ<double>> follower_q;
  std::vector<Eigen::MatrixXd> follower_pose_maps;
  VecT<double> x_O0;
  /// Leader with follower_du_max: the inputs its followers applied in the previous interval
  /// (one per follower of follower_u_max), which the wrench-rate rows of stage 0 start from:
  /// |u_l(x_0, u_0) - follower_u_prev_l| <= h du_max_l (1 - margin). Empty: estimated as the
  /// wrench u_l(x_0, u_prev) each would need for the leader's previous input.
  std::vector<VecT<double>> follower_u_prev;
};

class AgentOcp final : public Nlp {
 public:
  /// `pool` runs the stage linearizations (settings.threads of its threads) and the prefetch;
  /// pass a pool of your own (WorkerPool(0): everything on the calling thread) to start no
  /// threads. It must outlive the OCP.
  AgentOcp(const CoupledAgentModel& model, const AgentOcpSettings& settings,
           WorkerPool& pool = WorkerPool::instance());
  ~AgentOcp() override;

  AgentOcpInput& input() { return input_; }
  const AgentOcpSettings& settings() const { return settings_; }
  const CoupledAgentModel& model() const { return model_; }
  /// The load share c_i and the passive load of the model (a leader failover: team_configuration
  /// .hpp), from the next evaluation on. Waits for a running prefetch first; stages prefetched
  /// before the call keep the old load, so configured agents with passive robots run without
  /// the prefetch (configureAgent).
  void setLoad(double c, const PassiveLoad& load) {
    finishPrefetch();
    model_.c = c;
    model_.load = load;
  }

  int numVariables() const override { return nw_; }
  int numConstraints() const override { return ng_; }
  void bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override;
  void jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const override;
  double objective(const Eigen::VectorXd& w) override;
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) override;
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override;
  /// objective and constraints as one pass of independent tasks (integrations, path rows, stage
  /// costs) on the threads of a linearization
  void evaluate(const Eigen::VectorXd& w, double& f, Eigen::VectorXd& g) override;
  void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) override;
  /// Gauss-Newton Hessian of the least-squares cost (constraint curvature left out): per node
  /// 2 w J_e^T W J_e for the state, 2 h R for the input. Positive semi-definite by construction.
  /// In recovery mode, plus the exact curvature of the arm-speed rows sum alpha_dot^2 (2 lambda
  /// on the arm speeds, lambda > 0 only: convex): a violated soft row's multiplier is its
  /// penalty rho, and without its curvature the model sees rho times a linear term only and
  /// the SQP's steps swing between its bounds.
  bool hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const override;
  void hessianValues(const Eigen::VectorXd& w, double objective_factor,
                     const Eigen::VectorXd& lambda, Eigen::VectorXd& values) override;
  /// One pass for an SQP iteration: the constraint values come out of the same chunked AD
  /// passes as their Jacobian, and the cost, its gradient and its Gauss-Newton Hessian out of
  /// one evaluation of the object state and its Jacobian per node. Equal to the separate
  /// evaluations up to rounding (tested).
  void linearization(const Eigen::VectorXd& w, double objective_factor,
                     const Eigen::VectorXd& lambda, double& f, Eigen::VectorXd& grad,
                     Eigen::VectorXd& g, Eigen::VectorXd& jac, Eigen::VectorXd& hess) override;
  /// Stages x_k, u_k (the slack of the soft terminal set as u_N), row 0 the initial state, the
  /// dynamics rows of each stage; rate rows couple u_{k-1}, u_k.
  bool ocpLayout(OcpLayout& layout) const override;
  /// Phi_k(x_k, u_k): the RK4 map of stage k (`integrate`).
  bool stageTransition(int k, const Eigen::VectorXd& w, Eigen::VectorXd& phi) override;
  /// Recovery mode (setRecovery(true)): the state constraints the state is outside of are soft
  /// at every node k >= 1, with the L1 penalty recoveryPenalty(). A state constraint is a path
  /// row (a clearance, a follower's implied arm rate or joint position, det(J J^T), the arm
  /// speed) or a joint position or speed bound of x_k; it is softened when the measured x_0
  /// violates its tightened bound of node 1 (if x_0 violates none: every state constraint). Hard
  /// stay: the initial state and the dynamics, the input box |u| <= u_max and every input-rate row
  /// (physical actuator limits; the plan's later inputs may be applied as the shifted plan), the
  /// terminal set, and the state constraints the state is inside of (the followers' input rows,
  /// follower_u_max, are soft at every stage: they bound no robot, each follower bounds its own
  /// input, and say only whether the followers can follow): softening those let a recovery
  /// plan trade the arm-speed bound for clearance and breach the true arm-speed limit on the plant
  /// (ClosedLoop.StartOutsideTheTightenedSetRecoversInsteadOfBraking). Outside recovery mode,
  /// with AgentOcpSettings::soft_follower_inputs: the followers' input rows alone, soft at every
  /// stage. Otherwise (the default) false: every row and bound hard.
  bool softPenalties(Eigen::VectorXd& rho_g, Eigen::VectorXd& rho_w) const override;
  /// Recovery mode on (choosing the soft constraints from input(): set x0, u_prev and the rest
  /// first) or off.
  void setRecovery(bool on);
  bool recovery() const { return recovery_; }
  /// rho of the softened rows and bounds in recovery mode (see AgentOcpSettings).
  double recoveryPenalty() const;
  /// rho of the followers' input rows soft outside recovery mode (soft_follower_inputs).
  double followerInputPenalty() const;

  int stateIndex(int k) const { return k * (nx_ + m_); }
  int inputIndex(int k) const { return k * (nx_ + m_) + nx_; }
  int slackIndex() const { return nw_ - 1; }
  int pathConstraintsPerNode() const { return np_; }
  /// Row of the first path constraint of node k (k = 1..N).
  int pathRow(int k) const { return row_path_ + (k - 1) * np_; }

  /// Replaces the terminal weight P (2m x 2m, symmetric; default diag(settings.P)).
  void setTerminalWeight(const Eigen::MatrixXd& P);
  const Eigen::MatrixXd& terminalWeight() const { return P_; }
  /// A = dPhi/dx, B = dPhi/du of one stage at (x, u), exact: the RK4 sensitivity recursion on
  /// the Jacobians of f~ (dynamicsJacobian) at the four points of every RK4 step.
  void stageJacobians(const VecX<double>& x, const VecT<double>& u, Eigen::MatrixXd& A,
                      Eigen::MatrixXd& B);
  /// f~_i(x, u) of eq. (main_system) and its exact Jacobians: fx = d f~/d x by forward-mode AD in
  /// chunks of kChunk directions, fu = d f~/d u = [0; M^_i J_Oi^T] in closed form (f~ is affine
  /// in u_i).
  void dynamicsJacobian(const VecX<double>& x, const VecT<double>& u, VecX<double>& f, MatD& fx,
                        MatD& fu);
  /// Sets input().u_ref from input().x0: u_g = J_Oi^-T g~_i(q_0), or zero for the paper's cost.
  void updateInputReference();
  /// Integrates one stage: x_{k+1} = Phi(x, u).
  VecX<double> integrate(const VecX<double>& x, const VecT<double>& u);

  /// The preparation of the next real-time iteration ahead of time: starts computing the stage
  /// sensitivities (Phi_k, A_k, B_k) of stages `first`..N-1 at the point w as background tasks
  /// of WorkerPool::instance(), while the caller goes on (the other agents' feedback, the
  /// plant). A later evaluation (linearization, jacobianValues) whose stage k reads the same
  /// (x_k, u_k), bit for bit, takes them instead of computing them again, so results do not
  /// change; any other stage is computed as before. Waits for an earlier prefetch first.
  void prefetchDynamics(const Eigen::VectorXd& w, int first = 1);
  /// Waits for the prefetch, running here what no worker has started (evaluations call it).
  void finishPrefetch();
  /// CPU seconds of the last prefetch's tasks, wherever they ran; 0 before any.
  double prefetchSeconds() const;
  /// Stages the evaluations since the last call took from a prefetch (and resets the count).
  int takePrefetchHits();
  /// An initial guess: the current state held with zero input (used before any warm start).
  Eigen::VectorXd initialGuess() const;
  /// The tracking error e(x) of the leader's cost (dim 2m, angles wrapped).
  VecE<double> errorOf(const VecX<double>& x);

 private:
  struct Work;  ///< evaluation workspace (model data for doubles and chunked-AD scalars)
  /// The constructor's second half: every buffer sized once for the rows it counted.
  void allocateWorkspaces(const AgentOcpSettings& settings, bool leader);
  /// The constructor's count of the leader's follower input rows (checks their settings).
  void countFollowerInputRows(const AgentOcpSettings& settings, bool leader);

  /// Path rows of node k. position_rows = false: the rows that depend on q only (separations,
  /// det(J J^T), the followers' implied joint positions) are left 0, for an AD pass whose
  /// directions are all velocities.
  template <class S>
  void pathConstraints(Work& wk, const VecX<S>& x, int k, Eigen::Matrix<S, Eigen::Dynamic, 1>& out,
                       bool position_rows = true);
  template <class S>
  VecX<S> integrateT(const VecX<S>& x, const VecT<S>& u, CoupledAgentDataTpl<S>& d);
  void dynamicsJacobian(Work& wk, const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                        MatD& fx, MatD& fu);
  /// Phi(x, u) with A = dPhi/dx, B = dPhi/du.
  void stageSensitivities(Work& wk, const VecX<double>& x, const VecT<double>& u, VecX<double>& phi,
                          MatD& A, MatD& B);
  /// Path rows of node k (values) and their Jacobian w.r.t. x_k (np x nx, in wk.path_jac).
  void pathJacobian(Work& wk, const VecX<double>& x, int k);
  /// x_O, v_O seen through this agent at x; with dx, dv: their Jacobians w.r.t. x (chunked AD).
  void objectState(Work& wk, const VecX<double>& x, VecT<double>& xo, VecT<double>& vo, MatD* dx,
                   MatD* dv);
  /// Stage cost of node k at w (value only: objective, evaluate).
  double nodeCost(Work& wk, int k, const Eigen::VectorXd& w);
  /// Stage cost of node k with (optional) gradients and Gauss-Newton Hessian block of x.
  double stageCost(Work& wk, int k, const VecX<double>& x, const VecT<double>* u, VecX<double>* gx,
                   VecT<double>* gu, MatD* hx = nullptr);
  /// constraints (g) and/or Jacobian values (jac) through the sensitivity passes
  void evaluateRows(const Eigen::VectorXd& w, Eigen::VectorXd* g, Eigen::VectorXd* jac);
  void checkInput() const;
  /// recovery mode: + 2 lambda_r on the arm speeds of node k for the arm-speed row r of node k
  void addRecoveryCurvature(const Eigen::VectorXd& lambda, Eigen::VectorXd& hess) const;
  int jacobianSize() const;
  /// constraints (g) and, with f, the objective: one pass of tasks
  void valuePass(const Eigen::VectorXd& w, Eigen::VectorXd& g, double* f);

  const Eigen::MatrixXd& nodeWeight(int k, double& scale) const;

  CoupledAgentModel model_;
  AgentOcpSettings settings_;
  Eigen::MatrixXd Q_, P_, T_;  ///< leader running/terminal weights, follower tracking weight
  AgentOcpInput input_;
  int nx_ = 0, m_ = 0, N_ = 0, np_ = 0, nw_ = 0, ng_ = 0;
  int row_dyn_ = 0, row_rate_ = 0, row_path_ = 0, row_term_ = 0;
  bool rate_ = false, term_ = false, slack_ = false, has_arm_ = false;
  int n_sep_ = 0, n_rate_ = 0, n_qlim_ = 0;
  int n_fdet_ = 0;  ///< leader: the followers' singularity rows
  /// leader: the followers' input rows of a stage (per follower: m, then one per joint with a
  /// finite effort_limit, then m wrench-rate rows with follower_du_max), follower f's from
  /// fin_row_[f]
  int n_fin_ = 0;
  bool fin_rates_ = false;  ///< the followers' wrench-rate rows: the fin rows read u_{k-1} too
  int fin_cols_ = 0;        ///< columns of a stage's fin Jacobian: [x_k; u_k] (; u_{k-1})
  std::vector<int> fin_row_;
  int row_fin_ = 0;  ///< first follower input row (stage 0)
  /// Problem 1's joint input rows of stage k (k = 0..N-1), in (x_k, u_k, u_{k-1}): tau(x_k,
  /// u_k) and tau(x_k, u_{k-1}) (the interval's start and the previous interval's end; the
  /// latter unbounded at k = 0, where x_0 is measured) for every joint with a finite
  /// effort_limit, then tau_dot(x_k, u_k, u_{k-1}) for every joint with a finite
  /// effort_rate_limit (jointInputRows; u_{-1} = input().u_prev).
  int n_trq_ = 0;
  int row_trq_ = 0;
  template <class S>
  void torqueRows(Work& wk, const VecX<S>& x, const VecT<S>& u, const VecT<S>& u_prev,
                  Eigen::Matrix<S, Eigen::Dynamic, 1>& out);
  /// Their values and Jacobian w.r.t. [x_k; u_k; u_{k-1}] (n_trq x (nx + 2m), in wk.trq_jac).
  void torqueJacobian(Work& wk, const VecX<double>& x, const VecT<double>& u,
                      const VecT<double>& u_prev);
  /// u_{k-1} of stage k at w (input().u_prev at k = 0)
  VecT<double> previousInput(const Eigen::VectorXd& w, int k) const;
  /// Leader: the followers' input rows of stage k at (x_k, u_k) (follower_u_max) and, with
  /// follower_du_max, their wrench-rate rows (u_prev = u_{k-1}).
  template <class S>
  void followerInputs(Work& wk, int k, const VecX<S>& x, const VecT<S>& u, const VecT<S>& u_prev,
                      Eigen::Matrix<S, Eigen::Dynamic, 1>& out);
  /// Their values and Jacobian w.r.t. [x_k; u_k] (; u_{k-1} with the rate rows) (n_fin x
  /// fin_cols_, in wk.fin_jac).
  void followerInputJacobian(Work& wk, const VecX<double>& x, const VecT<double>& u,
                             const VecT<double>& u_prev, int k);
  bool exact_followers_ = false;  ///< leader: settings.follower_models given
  /// Leader, exact followers: follower f's configuration q_f(k) at the object pose the leader's
  /// kinematics give at its state x (the value of x), and q_S = q_f(k) + dq_f/dx_O (x_O(x) -
  /// x_O) with the derivatives of x.
  /// Leader: the followers' rows of a node (arm rates; with position_rows their joint positions
  /// and singularity rows) from the leader's kinematics rd, gk at the node. Returns the index of
  /// the row after them.
  template <class S>
  int followerRows(Work& wk, int k, const RobotDataTpl<S>& rd, const GraspKinematicsTpl<S>& gk,
                   Eigen::Matrix<S, Eigen::Dynamic, 1>& out, bool position_rows);
  /// Leader with the exact follower rows and carried follower volumes: each follower's
  /// volumes against the obstacles at its configuration for the planned object pose (rows from
  /// p; returns the row after them), instead of its volumes frozen in the object frame.
  template <class S>
  int exactFollowerVolumeRows(Work& wk, int k, const RobotDataTpl<S>& rd, const Vec3<S>& p_O,
                              const Mat3<S>& R_O, Eigen::Matrix<S, Eigen::Dynamic, 1>& out, int p);
  template <class S>
  void followerConfiguration(Work& wk, int k, int f, const Vec3<S>& p_O, const Mat3<S>& R_O,
                             const VecT<S>& x_O, VecJ<S>& q_S);
  std::unique_ptr<CoupledAgentData> d_;
  struct Eval;  ///< per-stage and per-node results of one pass
  /// Runs the stage sensitivities, the path rows' Jacobians and (with_cost) the cost
  /// derivatives of every node as independent tasks on up to threads_ threads.
  void evaluatePasses(const Eigen::VectorXd& w, bool with_cost);
  /// g and/or the Jacobian values from the results of evaluatePasses.
  void assembleRows(const Eigen::VectorXd& w, Eigen::VectorXd* g, Eigen::VectorXd* jac);
  std::vector<std::unique_ptr<Work>> work_;  ///< one per thread; work_[0] for serial calls
  std::unique_ptr<Eval> eval_;
  struct Prefetch;  ///< stage sensitivities computed ahead (prefetchDynamics)
  std::unique_ptr<Prefetch> prefetch_;
  /// Stage k's sensitivities from the prefetch if its key is (x, u) bit for bit.
  bool prefetched(int k, const VecX<double>& x, const VecT<double>& u, VecX<double>& phi, MatD& A,
                  MatD& B);
  WorkerPool* pool_;
  int threads_ = 1;
  double penaltyScale() const;
  bool recovery_ = false;
  std::vector<bool> soft_path_, soft_state_;  ///< recovery: softened path rows, state entries
};

/// P solving the discrete algebraic Riccati equation P = Q + A^T P A - A^T P B (R + B^T P B)^-1
/// B^T P A, by fixed-point iteration from P = Q (relative change below 1e-12 or max_iterations).
Eigen::MatrixXd discreteRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                int max_iterations = 10000);

/// Terminal weight of the quasi-infinite-horizon NMPC (Chen and Allgoewer, 1998): the solution
/// P of the discrete algebraic Riccati equation of the leader's stage map linearized at the goal
/// equilibrium (x_goal, u_goal), written in the error coordinates e of the cost, with the stage
/// weights h Q and h R. Then e^T P e is the cost-to-go of the linearized system near the goal
/// and the short horizon stops acting myopically. n_i > m: posed on e alone (agent_ocp.cpp).
Eigen::MatrixXd lqrTerminalWeight(AgentOcp& ocp, const VecX<double>& x_goal,
                                  const VecT<double>& u_goal, int max_iterations = 10000);

}  // namespace cotrans
