// The centralized NMPC baseline (the authors' earlier work, cited by the paper as
// alex_chris_med_2017): one FHOCP over every agent's states and inputs with the true coupled
// (closed-chain) dynamics of agents and object, and every constraint of every agent.
//
//   min  sum_{k<N} h (e_k^T Q e_k + sum_i (u_ik - u_gi)^T R (u_ik - u_gi)) + e_N^T P e_N
//   e_k = [x_O(q_k) - x_des; v_O(q_k, qd_k)]      (the object through agent 1's kinematics)
//   s.t. X_0 = measured team state, X_{k+1} = Phi(X_k, U_k): RK4 on the closed-chain dynamics
//        (team.hpp; tau_i = J_i(q_i)^T u_i at every RK4 stage, as the plant applies it),
//        X_k (k = 1..N): joint limits and speeds (bounds), every agent volume and the object
//        clear of every obstacle, every pair of agents' volumes clear of each other,
//        |det(J_i J_i^T)| >= eps and ||alpha_dot_i||^2 <= bound_i^2 for every agent,
//        U_k: |u_ik| <= u_max, |u_ik - u_i,k-1| <= h du_max, and each agent's joint input rows
//        (jointInputRows: |tau_i| <= tau_bar at the interval's start and end, |tau_dot_i| <=
//        tau_dot_bar, tightened by torque_margin) at every stage k < N.
// The state X = [q_1; qd_1; ...; q_N; qd_N] grows with N: that is the computational burden the
// decentralized scheme removes. The grasp constraints need no rows: X_0 is measured on the
// constraint manifold and the closed-chain dynamics keep every shooting node on it up to the
// integrator's error.
// Variables w = [X_0, U_0, X_1, U_1, ..., U_{N-1}, X_N].
// Unlike the agents' OCPs this one allocates (its sizes grow with the team); it is a baseline.
#pragma once

#include <memory>
#include <vector>

#include "cotrans/model/constraints.hpp"
#include "cotrans/model/coupled.hpp"
#include "cotrans/model/team.hpp"
#include "cotrans/ocp/agent_ocp.hpp"

namespace cotrans {

struct CentralizedOcpInput {
  Eigen::VectorXd X0;      ///< measured team state
  Eigen::VectorXd U_prev;  ///< inputs applied in the previous interval [u_1; ...; u_N]
  Eigen::VectorXd U_ref;   ///< reference of the input cost (set by updateInputReference)
  VecT<double> x_des;      ///< goal pose of the object
  std::vector<Ellipsoid> obstacles;
};

class CentralizedOcp final : public Nlp {
 public:
  /// `agents[i]` gives agent i's load share for the gravity-compensating input reference; the
  /// settings are read as for a leader (Q, R, P, u_max, du_max, det_eps, clearance, horizon,
  /// dt, substeps, speed_margin, num_obstacles, gravity_compensated_cost). The terminal set is
  /// not imposed (terminal cost only).
  /// `per_agent` (optional, one per agent) overrides the input bounds u_max and du_max of
  /// each agent (agents may have different limits).
  CentralizedOcp(const TeamModel& team, const std::vector<CoupledAgentModel>& agents,
                 const AgentOcpSettings& settings,
                 const std::vector<AgentOcpSettings>& per_agent = {});
  ~CentralizedOcp() override;

  CentralizedOcpInput& input() { return input_; }
  const AgentOcpSettings& settings() const { return settings_; }
  const TeamModel& team() const { return team_; }

  int numVariables() const override { return nw_; }
  int numConstraints() const override { return ng_; }
  void bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override;
  void jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const override;
  double objective(const Eigen::VectorXd& w) override;
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) override;
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override;
  void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) override;
  /// Gauss-Newton Hessian of the cost (constraint curvature left out).
  bool hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const override;
  void hessianValues(const Eigen::VectorXd& w, double objective_factor,
                     const Eigen::VectorXd& lambda, Eigen::VectorXd& values) override;
  /// Stages X_k, U_k; row 0 the initial state; rate rows couple U_{k-1}, U_k.
  bool ocpLayout(OcpLayout& layout) const override;
  /// Phi_k(x_k, u_k): the RK4 map of stage k (`integrate`).
  bool stageTransition(int k, const Eigen::VectorXd& w, Eigen::VectorXd& phi) override;
  /// Recovery mode, as AgentOcp::softPenalties: the state constraints (path rows, joint
  /// bounds) that X_0 violates soft at every node k >= 1 (none violated:
  /// all of them), with rho = recovery_penalty max(1, Q, R); the initial state, the dynamics,
  /// the input box, every rate row and the other state constraints hard.
  bool softPenalties(Eigen::VectorXd& rho_g, Eigen::VectorXd& rho_w) const override;
  /// Recovery mode on (choosing the soft constraints from input(): X0, U_prev) or off.
  void setRecovery(bool on);
  bool recovery() const { return recovery_; }

  int nX() const { return nX_; }
  int nU() const { return nU_; }
  int stateIndex(int k) const { return k * (nX_ + nU_); }
  int inputIndex(int k) const { return k * (nX_ + nU_) + nX_; }
  int pathConstraintsPerNode() const { return np_; }
  int pathRow(int k) const { return row_path_ + (k - 1) * np_; }

  void setTerminalWeight(const Eigen::MatrixXd& P);
  const Eigen::MatrixXd& terminalWeight() const { return P_; }
  /// Sets input().U_ref from input().X0 (each agent's u_gi = J_Oi^-T g~_i(q_i), or zero).
  void updateInputReference();
  /// One stage: X_{k+1} = Phi(X, U).
  Eigen::VectorXd integrate(const Eigen::VectorXd& X, const Eigen::VectorXd& U);
  /// Exact A = dPhi/dX, B = dPhi/dU (forward-mode AD in chunks of at most kMaxDer directions).
  void stageJacobians(const Eigen::VectorXd& X, const Eigen::VectorXd& U, Eigen::MatrixXd& A,
                      Eigen::MatrixXd& B);
  Eigen::VectorXd initialGuess() const;
  /// e(X) of the cost (dim 2m, angles wrapped).
  VecE<double> errorOf(const Eigen::VectorXd& X);

 private:
  struct Impl;
  TeamModel team_;
  std::vector<CoupledAgentModel> agents_;
  AgentOcpSettings settings_;
  CentralizedOcpInput input_;
  Eigen::MatrixXd Q_, P_;
  Eigen::VectorXd u_max_, rate_step_;  ///< per input component: |u| bound and h du_max
  int N_ = 0, na_ = 0, m_ = 0, nX_ = 0, nU_ = 0, np_ = 0, nw_ = 0, ng_ = 0;
  int row_dyn_ = 0, row_rate_ = 0, row_path_ = 0;
  int row_trq_ = 0, n_trq_ = 0;  ///< the joint input rows: stage k's at row_trq_ + k n_trq_
  std::vector<int> trq_row_;     ///< agent i's first joint input row within a stage's
  /// agent i's joint input rows of stage k into g (values) or v (their Jacobian entries)
  void torqueRowValues(const Eigen::VectorXd& w, int k, int i, double* g);
  void torqueRowJacobian(const Eigen::VectorXd& w, int k, int i, std::vector<double>& v);
  bool rate_ = false;
  bool recovery_ = false;
  std::vector<bool> soft_path_, soft_state_;  ///< recovery: softened path rows, state entries
  std::unique_ptr<Impl> impl_;
};

/// Terminal weight of the centralized problem: the LQR cost-to-go of the team's stage map
/// linearized at the goal equilibrium, reduced to the object's error coordinates e (dim 2m)
/// through the tangent of the grasp manifold (each agent's minimum-norm joint motion that
/// moves the object by de), with the stage weights h Q and h R (every agent's inputs).
Eigen::MatrixXd centralizedLqrTerminalWeight(CentralizedOcp& ocp, const Eigen::VectorXd& X_goal,
                                             const Eigen::VectorXd& U_goal,
                                             int max_iterations = 10000);

}  // namespace cotrans
