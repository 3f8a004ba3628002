#include "cotrans/ocp/centralized_ocp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cotrans/model/team_dynamics.hpp"

namespace cotrans {

namespace {

using VecD = Eigen::VectorXd;
using VecAD = Eigen::Matrix<AD, Eigen::Dynamic, 1>;

int countVolumes(const RobotModel& r) {
  int n = 0;
  for (const Link& l : r.links) n += static_cast<int>(l.volumes.size());
  return n;
}

bool hasArm(const RobotModel& r) {
  return std::isfinite(r.arm_speed_limit) && !r.arm_joints.empty();
}

}  // namespace

struct CentralizedOcp::Impl {
  explicit Impl(const TeamModel& team, const std::vector<CoupledAgentModel>& agents)
      : dyn(team), dyn_ad(team) {
    for (const CoupledAgentModel& a : agents) {
      coupled.emplace_back(a);
      robot_ad.emplace_back(a.robot);
      robot_ad2.emplace_back(a.robot);
      robot.emplace_back(a.robot);
    }
    coupled_ad = std::make_unique<CoupledAgentDataTpl<AD>>(agents.front());
  }
  TeamDynamicsDataTpl<double> dyn;
  TeamDynamicsDataTpl<AD> dyn_ad;
  std::vector<CoupledAgentData> coupled;
  std::unique_ptr<CoupledAgentDataTpl<AD>> coupled_ad;  ///< agent 1: the object's state
  std::vector<RobotDataTpl<AD>> robot_ad, robot_ad2;    ///< pairs need two at once
  std::vector<RobotData> robot;
  std::vector<int> block_row;  ///< first path row of agent i's block (within a node)
  std::vector<int> block_size;
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> pair_row;
  // RK4 over the team with any scalar
  template <class S>
  Eigen::Matrix<S, Eigen::Dynamic, 1> integrate(const TeamModel& team, TeamDynamicsDataTpl<S>& d,
                                                const Eigen::Matrix<S, Eigen::Dynamic, 1>& X,
                                                const Eigen::Matrix<S, Eigen::Dynamic, 1>& U,
                                                double dt, int substeps) {
    using V = Eigen::Matrix<S, Eigen::Dynamic, 1>;
    const double h = dt / substeps;
    V x = X, k1, k2, k3, k4;
    for (int s = 0; s < substeps; ++s) {
      teamAccelerations(team, d, x, U, TeamInput::kTaskWrenches, k1);
      teamAccelerations(team, d, V(x + S(0.5 * h) * k1), U, TeamInput::kTaskWrenches, k2);
      teamAccelerations(team, d, V(x + S(0.5 * h) * k2), U, TeamInput::kTaskWrenches, k3);
      teamAccelerations(team, d, V(x + S(h) * k3), U, TeamInput::kTaskWrenches, k4);
      x += S(h / 6.0) * (k1 + S(2) * k2 + S(2) * k3 + k4);
    }
    return x;
  }
};

CentralizedOcp::CentralizedOcp(const TeamModel& team, const std::vector<CoupledAgentModel>& agents,
                               const AgentOcpSettings& settings,
                               const std::vector<AgentOcpSettings>& per_agent)
    : team_(team), agents_(agents), settings_(settings) {
  team_.validate();
  na_ = team_.agents();
  if (static_cast<int>(agents_.size()) != na_)
    throw std::invalid_argument("centralized ocp: one agent model per team member expected");
  m_ = team_.m();
  N_ = settings.horizon;
  if (N_ < 1) throw std::invalid_argument("centralized ocp: horizon must be at least 1 stage");
  if (!(settings.dt > 0.0)) throw std::invalid_argument("centralized ocp: dt must be positive");
  if (settings.substeps < 1) throw std::invalid_argument("centralized ocp: substeps must be >= 1");
  if (settings.Q.size() != 2 * m_ || settings.P.size() != 2 * m_ || settings.R.size() != m_ ||
      settings.u_max.size() != m_)
    throw std::invalid_argument("centralized ocp: Q, P need 2m entries, R and u_max m entries");
  if (!(settings.speed_margin >= 0.0 && settings.speed_margin < 1.0))
    throw std::invalid_argument("centralized ocp: speed_margin must be in [0, 1)");
  nX_ = team_.nx();
  nU_ = na_ * m_;
  impl_ = std::make_unique<Impl>(team_, agents_);
  const int nobs = settings.num_obstacles;
  int row = 0;
  for (int i = 0; i < na_; ++i) {
    const RobotModel& r = team_.robots[static_cast<std::size_t>(i)];
    const int size = countVolumes(r) * nobs + (i == 0 ? nobs : 0) + 1 + (hasArm(r) ? 1 : 0);
    impl_->block_row.push_back(row);
    impl_->block_size.push_back(size);
    row += size;
  }
  for (int a = 0; a < na_; ++a)
    for (int b = a + 1; b < na_; ++b) {
      impl_->pairs.emplace_back(a, b);
      impl_->pair_row.push_back(row);
      row += countVolumes(team_.robots[static_cast<std::size_t>(a)]) *
             countVolumes(team_.robots[static_cast<std::size_t>(b)]);
    }
  np_ = row;
  if (!per_agent.empty() && static_cast<int>(per_agent.size()) != na_)
    throw std::invalid_argument("centralized ocp: per-agent settings must cover every agent");
  u_max_.resize(nU_);
  rate_step_.resize(nU_);
  rate_ = false;
  for (int i = 0; i < na_; ++i) {
    const AgentOcpSettings& si =
        per_agent.empty() ? settings : per_agent[static_cast<std::size_t>(i)];
    if (si.u_max.size() != m_)
      throw std::invalid_argument("centralized ocp: u_max of every agent needs m entries");
    u_max_.segment(i * m_, m_) = si.u_max;
    rate_step_.segment(i * m_, m_).setConstant(si.du_max * settings.dt);
    rate_ = rate_ || std::isfinite(si.du_max);
  }
  nw_ = (N_ + 1) * nX_ + N_ * nU_;
  row_dyn_ = nX_;
  row_rate_ = row_dyn_ + N_ * nX_;
  row_path_ = row_rate_ + (rate_ ? N_ * nU_ : 0);
  row_trq_ = row_path_ + N_ * np_;
  if (!(settings.torque_margin >= 0.0 && settings.torque_margin < 1.0))
    throw std::invalid_argument("centralized ocp: torque_margin must be in [0, 1)");
  for (int i = 0; i < na_; ++i) {
    trq_row_.push_back(n_trq_);
    n_trq_ += countJointInputRows(team_.robots[static_cast<std::size_t>(i)]);
  }
  ng_ = row_trq_ + N_ * n_trq_;
  Q_ = settings.Q.asDiagonal();
  P_ = settings.P.asDiagonal();
  input_.X0 = VecD::Zero(nX_);
  input_.U_prev = VecD::Zero(nU_);
  input_.U_ref = VecD::Zero(nU_);
  input_.x_des = VecT<double>::Zero(m_);
}

CentralizedOcp::~CentralizedOcp() = default;

void CentralizedOcp::setRecovery(bool on) {
  recovery_ = on;
  if (!on) return;
  // as AgentOcp::setRecovery: the state constraints violated at X_0, against their tightened
  // bounds of node 1 (every node of w holds X_0)
  soft_path_.assign(static_cast<std::size_t>(np_), true);
  soft_state_.assign(static_cast<std::size_t>(nX_), true);
  if (static_cast<int>(input_.obstacles.size()) != settings_.num_obstacles ||
      input_.X0.size() != nX_ || input_.U_prev.size() != nU_)
    return;  // nothing to evaluate (the solve will report the input): every one soft
  VecD wl, wh, gl, gh, g;
  bounds(wl, wh, gl, gh);
  soft_path_.assign(static_cast<std::size_t>(np_), false);
  soft_state_.assign(static_cast<std::size_t>(nX_), false);
  const double tol = 1e-9;
  bool any = false;
  VecD w = VecD::Zero(nw_);
  {
    const VecD& X = input_.X0;
    for (int k = 0; k <= N_; ++k) w.segment(stateIndex(k), nX_) = X;
    constraints(w, g);
    for (int p = 0; p < np_; ++p) {
      const int r = pathRow(1) + p;
      if (!(g(r) >= gl(r) - tol && g(r) <= gh(r) + tol))
        soft_path_[static_cast<std::size_t>(p)] = any = true;
    }
    for (int i = 0; i < nX_; ++i) {
      const int v = stateIndex(1) + i;
      if (!(X(i) >= wl(v) - tol && X(i) <= wh(v) + tol))
        soft_state_[static_cast<std::size_t>(i)] = any = true;
    }
  }
  if (!any) {
    soft_path_.assign(static_cast<std::size_t>(np_), true);
    soft_state_.assign(static_cast<std::size_t>(nX_), true);
  }
}

bool CentralizedOcp::softPenalties(VecD& rho_g, VecD& rho_w) const {
  if (!recovery_) return false;
  double scale = 1.0;
  if (settings_.Q.size() > 0) scale = std::max(scale, settings_.Q.maxCoeff());
  if (settings_.R.size() > 0) scale = std::max(scale, settings_.R.maxCoeff());
  const double rho = settings_.recovery_penalty * scale;
  rho_g.setZero(ng_);
  rho_w.setZero(nw_);
  for (int k = 1; k <= N_; ++k) {
    for (int p = 0; p < np_; ++p)
      if (soft_path_[static_cast<std::size_t>(p)]) rho_g(pathRow(k) + p) = rho;
    for (int i = 0; i < nX_; ++i)  // joint positions and speeds
      if (soft_state_[static_cast<std::size_t>(i)]) rho_w(stateIndex(k) + i) = rho;
  }
  // the joint input rows, as in AgentOcp::softPenalties: soft in recovery mode
  for (int r = row_trq_; r < row_trq_ + N_ * n_trq_; ++r) rho_g(r) = rho;
  return true;
}

void CentralizedOcp::bounds(VecD& w_lo, VecD& w_hi, VecD& g_lo, VecD& g_hi) const {
  const double inf = std::numeric_limits<double>::infinity();
  const double shrink = 1.0 - settings_.speed_margin;
  w_lo.setConstant(nw_, -inf);
  w_hi.setConstant(nw_, inf);
  for (int k = 1; k <= N_; ++k)  // X_0 is fixed by its equality
    for (int i = 0; i < na_; ++i) {
      const RobotModel& r = team_.robots[static_cast<std::size_t>(i)];
      const int n = r.nq();
      const int off = stateIndex(k) + team_.stateOffset(i);
      for (int j = 0; j < n; ++j) {
        const Joint& jt = r.joints[static_cast<std::size_t>(j)];
        w_lo(off + j) = jt.lower + settings_.position_margin;
        w_hi(off + j) = jt.upper - settings_.position_margin;
        w_lo(off + n + j) = -shrink * jt.velocity_limit;
        w_hi(off + n + j) = shrink * jt.velocity_limit;
      }
    }
  for (int k = 0; k < N_; ++k) {
    w_lo.segment(inputIndex(k), nU_) = -u_max_;
    w_hi.segment(inputIndex(k), nU_) = u_max_;
  }
  g_lo.setZero(ng_);
  g_hi.setZero(ng_);
  if (rate_)
    for (int k = 0; k < N_; ++k) {
      g_lo.segment(row_rate_ + k * nU_, nU_) = -rate_step_;
      g_hi.segment(row_rate_ + k * nU_, nU_) = rate_step_;
    }
  const int nobs = settings_.num_obstacles;
  for (int k = 1; k <= N_; ++k) {
    const int r0 = pathRow(k);
    for (int i = 0; i < na_; ++i) {
      const RobotModel& r = team_.robots[static_cast<std::size_t>(i)];
      const int b = r0 + impl_->block_row[static_cast<std::size_t>(i)];
      const int nsep = countVolumes(r) * nobs + (i == 0 ? nobs : 0);
      g_lo.segment(b, nsep).setConstant(settings_.clearance);
      g_hi.segment(b, nsep).setConstant(inf);
      g_lo(b + nsep) = settings_.det_eps * (1.0 + settings_.det_margin);
      g_hi(b + nsep) = inf;
      if (hasArm(r)) {
        const double lim = shrink * r.arm_speed_limit;
        g_lo(b + nsep + 1) = -inf;
        g_hi(b + nsep + 1) = lim * lim;
      }
    }
    for (std::size_t p = 0; p < impl_->pairs.size(); ++p) {
      const auto [a, bb] = impl_->pairs[p];
      const int n = countVolumes(team_.robots[static_cast<std::size_t>(a)]) *
                    countVolumes(team_.robots[static_cast<std::size_t>(bb)]);
      g_lo.segment(r0 + impl_->pair_row[p], n).setConstant(settings_.clearance);
      g_hi.segment(r0 + impl_->pair_row[p], n).setConstant(inf);
    }
  }
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < na_; ++i) {
      const int r = row_trq_ + k * n_trq_ + trq_row_[static_cast<std::size_t>(i)];
      jointInputRowBounds(team_.robots[static_cast<std::size_t>(i)], settings_.torque_margin,
                          k == 0, g_lo.data() + r, g_hi.data() + r);
    }
}

void CentralizedOcp::jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows.clear();
  cols.clear();
  auto add = [&](int r, int c) {
    rows.push_back(r);
    cols.push_back(c);
  };
  for (int i = 0; i < nX_; ++i) add(i, stateIndex(0) + i);
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < nX_; ++i) {
      const int r = row_dyn_ + k * nX_ + i;
      for (int c = 0; c < nX_ + nU_; ++c) add(r, stateIndex(k) + c);
      add(r, stateIndex(k + 1) + i);
    }
  if (rate_)
    for (int k = 0; k < N_; ++k)
      for (int i = 0; i < nU_; ++i) {
        add(row_rate_ + k * nU_ + i, inputIndex(k) + i);
        if (k > 0) add(row_rate_ + k * nU_ + i, inputIndex(k - 1) + i);
      }
  for (int k = 1; k <= N_; ++k) {
    const int r0 = pathRow(k);
    for (int i = 0; i < na_; ++i) {
      const int n2 = 2 * team_.robots[static_cast<std::size_t>(i)].nq();
      const int c0 = stateIndex(k) + team_.stateOffset(i);
      for (int p = 0; p < impl_->block_size[static_cast<std::size_t>(i)]; ++p)
        for (int c = 0; c < n2; ++c)
          add(r0 + impl_->block_row[static_cast<std::size_t>(i)] + p, c0 + c);
    }
    for (std::size_t p = 0; p < impl_->pairs.size(); ++p) {
      const auto [a, b] = impl_->pairs[p];
      const RobotModel& ra = team_.robots[static_cast<std::size_t>(a)];
      const RobotModel& rb = team_.robots[static_cast<std::size_t>(b)];
      const int n = countVolumes(ra) * countVolumes(rb);
      for (int q = 0; q < n; ++q) {
        for (int c = 0; c < ra.nq(); ++c)
          add(r0 + impl_->pair_row[p] + q, stateIndex(k) + team_.stateOffset(a) + c);
        for (int c = 0; c < rb.nq(); ++c)
          add(r0 + impl_->pair_row[p] + q, stateIndex(k) + team_.stateOffset(b) + c);
      }
    }
  }
  for (int k = 0; k < N_; ++k)  // agent i's rows in [x_i,k, u_i,k, u_i,k-1 (k > 0)]
    for (int i = 0; i < na_; ++i) {
      const RobotModel& r = team_.robots[static_cast<std::size_t>(i)];
      const int r0 = row_trq_ + k * n_trq_ + trq_row_[static_cast<std::size_t>(i)];
      for (int p = 0; p < countJointInputRows(r); ++p) {
        for (int c = 0; c < 2 * r.nq(); ++c) add(r0 + p, stateIndex(k) + team_.stateOffset(i) + c);
        for (int c = 0; c < m_; ++c) add(r0 + p, inputIndex(k) + i * m_ + c);
        if (k > 0)
          for (int c = 0; c < m_; ++c) add(r0 + p, inputIndex(k - 1) + i * m_ + c);
      }
    }
}

void CentralizedOcp::torqueRowValues(const VecD& w, int k, int i, double* g) {
  const auto ui = static_cast<std::size_t>(i);
  const RobotModel& r = team_.robots[ui];
  const VecX<double> x = w.segment(stateIndex(k) + team_.stateOffset(i), 2 * r.nq());
  const VecT<double> u = w.segment(inputIndex(k) + i * m_, m_);
  const VecT<double> up = k == 0 ? VecT<double>(input_.U_prev.segment(i * m_, m_))
                                 : VecT<double>(w.segment(inputIndex(k - 1) + i * m_, m_));
  jointInputRows(r, impl_->robot[ui], x, u, up, settings_.dt, g);
}

void CentralizedOcp::torqueRowJacobian(const VecD& w, int k, int i, std::vector<double>& v) {
  const auto ui = static_cast<std::size_t>(i);
  const RobotModel& r = team_.robots[ui];
  const int n2 = 2 * r.nq();
  const int nd = n2 + 2 * m_;  // directions [x_i,k, u_i,k, u_i,k-1]
  VecX<AD> xa(n2);
  VecT<AD> ua(m_), upa(m_);
  seedAD(xa, VecX<double>(w.segment(stateIndex(k) + team_.stateOffset(i), n2)), 0, nd);
  seedAD(ua, VecT<double>(w.segment(inputIndex(k) + i * m_, m_)), n2, nd);
  const VecT<double> up = k == 0 ? VecT<double>(input_.U_prev.segment(i * m_, m_))
                                 : VecT<double>(w.segment(inputIndex(k - 1) + i * m_, m_));
  seedAD(upa, up, n2 + m_, nd);
  std::vector<AD> rows(static_cast<std::size_t>(countJointInputRows(r)));
  jointInputRows(r, impl_->robot_ad[ui], xa, ua, upa, settings_.dt, rows.data());
  for (const AD& row : rows) {
    const ADDer& der = row.derivatives();
    for (int c = 0; c < (k > 0 ? nd : n2 + m_); ++c) v.push_back(der.size() == nd ? der(c) : 0.0);
  }
}

VecD CentralizedOcp::integrate(const VecD& X, const VecD& U) {
  return impl_->integrate<double>(team_, impl_->dyn, X, U, settings_.dt, settings_.substeps);
}

void CentralizedOcp::stageJacobians(const VecD& X, const VecD& U, Eigen::MatrixXd& A,
                                    Eigen::MatrixXd& B) {
  const int total = nX_ + nU_;
  A.resize(nX_, nX_);
  B.resize(nX_, nU_);
  for (int c0 = 0; c0 < total; c0 += kMaxDer) {
    const int nd = std::min(kMaxDer, total - c0);
    VecAD Xa(nX_), Ua(nU_);
    for (int j = 0; j < total; ++j) {
      AD& v = j < nX_ ? Xa(j) : Ua(j - nX_);
      v.value() = j < nX_ ? X(j) : U(j - nX_);
      v.derivatives() = ADDer::Zero(nd);
      if (j >= c0 && j < c0 + nd) v.derivatives()(j - c0) = 1.0;
    }
    const VecAD Xn =
        impl_->integrate<AD>(team_, impl_->dyn_ad, Xa, Ua, settings_.dt, settings_.substeps);
    for (int i = 0; i < nX_; ++i) {
      const ADDer& der = Xn(i).derivatives();
      for (int c = 0; c < nd; ++c) {
        const double v = der.size() == nd ? der(c) : 0.0;
        const int col = c0 + c;
        if (col < nX_)
          A(i, col) = v;
        else
          B(i, col - nX_) = v;
      }
    }
  }
}

namespace {

// the rows of agent i's block at one node, from x_i = [q_i; qd_i]
template <class S>
void agentBlock(const TeamModel& team, int i, const std::vector<Ellipsoid>& obstacles,
                RobotDataTpl<S>& rd, const VecX<S>& x, S* out) {
  const RobotModel& r = team.robots[static_cast<std::size_t>(i)];
  const int n = r.nq();
  forwardKinematics(r, rd, x.head(n));
  computeJacobian(r, rd);
  std::array<WorldEllipsoid<S>, kMaxVolumes> vols;
  const int nvol = agentVolumes(r, rd, vols);
  int p = 0;
  for (int v = 0; v < nvol; ++v)
    for (const Ellipsoid& o : obstacles)
      out[p++] = ellipsoidSeparation<S>(vols[static_cast<std::size_t>(v)], toWorld<S>(o));
  if (i == 0) {
    const Grasp& g = team.grasps[0];
    const Vec3<S> p_O = rd.p_E + rd.R_E * g.p_EO.template cast<S>();
    const Mat3<S> R_O = rd.R_E * g.R_EO.template cast<S>();
    const WorldEllipsoid<S> ov = objectVolume<S>(team.object, p_O, R_O);
    for (const Ellipsoid& o : obstacles) out[p++] = ellipsoidSeparation<S>(ov, toWorld<S>(o));
  }
  out[p++] = manipulabilityDeterminant(rd);
  if (hasArm(r)) {
    S s2 = S(0);
    for (int a : r.arm_joints) s2 += x(n + a) * x(n + a);
    out[p++] = s2;
  }
}

// separations of every volume of agent a from every volume of agent b
template <class S>
void pairBlock(const TeamModel& team, int a, int b, RobotDataTpl<S>& da, RobotDataTpl<S>& db,
               const VecJ<S>& qa, const VecJ<S>& qb, S* out) {
  forwardKinematics(team.robots[static_cast<std::size_t>(a)], da, qa);
  forwardKinematics(team.robots[static_cast<std::size_t>(b)], db, qb);
  std::array<WorldEllipsoid<S>, kMaxVolumes> va, vb;
  const int na = agentVolumes(team.robots[static_cast<std::size_t>(a)], da, va);
  const int nb = agentVolumes(team.robots[static_cast<std::size_t>(b)], db, vb);
  int p = 0;
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      out[p++] =
          ellipsoidSeparation<S>(va[static_cast<std::size_t>(i)], vb[static_cast<std::size_t>(j)]);
}

}  // namespace

void CentralizedOcp::constraints(const VecD& w, VecD& g) {
  if (static_cast<int>(input_.obstacles.size()) != settings_.num_obstacles)
    throw std::invalid_argument("centralized ocp: obstacle count differs from the settings'");
  g.resize(ng_);
  g.head(nX_) = w.segment(stateIndex(0), nX_) - input_.X0;
  for (int k = 0; k < N_; ++k)
    g.segment(row_dyn_ + k * nX_, nX_) =
        integrate(w.segment(stateIndex(k), nX_), w.segment(inputIndex(k), nU_)) -
        w.segment(stateIndex(k + 1), nX_);
  if (rate_)
    for (int k = 0; k < N_; ++k) {
      const VecD prev = k == 0 ? input_.U_prev : VecD(w.segment(inputIndex(k - 1), nU_));
      g.segment(row_rate_ + k * nU_, nU_) = w.segment(inputIndex(k), nU_) - prev;
    }
  for (int k = 1; k <= N_; ++k) {
    const int r0 = pathRow(k);
    for (int i = 0; i < na_; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int n = team_.robots[ui].nq();
      const VecX<double> x = w.segment(stateIndex(k) + team_.stateOffset(i), 2 * n);
      agentBlock<double>(team_, i, input_.obstacles, impl_->robot[ui], x,
                         g.data() + r0 + impl_->block_row[ui]);
    }
    for (std::size_t p = 0; p < impl_->pairs.size(); ++p) {
      const auto [a, b] = impl_->pairs[p];
      const VecJ<double> qa = w.segment(stateIndex(k) + team_.stateOffset(a),
                                        team_.robots[static_cast<std::size_t>(a)].nq());
      const VecJ<double> qb = w.segment(stateIndex(k) + team_.stateOffset(b),
                                        team_.robots[static_cast<std::size_t>(b)].nq());
      pairBlock<double>(team_, a, b, impl_->robot[static_cast<std::size_t>(a)],
                        impl_->robot[static_cast<std::size_t>(b)], qa, qb,
                        g.data() + r0 + impl_->pair_row[p]);
    }
  }
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < na_; ++i)
      torqueRowValues(w, k, i,
                      g.data() + row_trq_ + k * n_trq_ + trq_row_[static_cast<std::size_t>(i)]);
}

void CentralizedOcp::jacobianValues(const VecD& w, VecD& values) {
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(nX_ + N_ * nX_ * (nX_ + nU_ + 1)));
  for (int i = 0; i < nX_; ++i) v.push_back(1.0);
  Eigen::MatrixXd A, B;
  for (int k = 0; k < N_; ++k) {
    stageJacobians(w.segment(stateIndex(k), nX_), w.segment(inputIndex(k), nU_), A, B);
    for (int i = 0; i < nX_; ++i) {
      for (int c = 0; c < nX_; ++c) v.push_back(A(i, c));
      for (int c = 0; c < nU_; ++c) v.push_back(B(i, c));
      v.push_back(-1.0);
    }
  }
  if (rate_)
    for (int k = 0; k < N_; ++k)
      for (int i = 0; i < nU_; ++i) {
        v.push_back(1.0);
        if (k > 0) v.push_back(-1.0);
      }
  std::vector<AD> rows(static_cast<std::size_t>(np_));
  for (int k = 1; k <= N_; ++k) {
    for (int i = 0; i < na_; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int n2 = 2 * team_.robots[ui].nq();
      VecX<AD> xa(n2);
      seedAD(xa, VecX<double>(w.segment(stateIndex(k) + team_.stateOffset(i), n2)), 0, n2);
      agentBlock<AD>(team_, i, input_.obstacles, impl_->robot_ad[ui], xa, rows.data());
      for (int p = 0; p < impl_->block_size[ui]; ++p) {
        const ADDer& der = rows[static_cast<std::size_t>(p)].derivatives();
        for (int c = 0; c < n2; ++c) v.push_back(der.size() == n2 ? der(c) : 0.0);
      }
    }
    for (std::size_t p = 0; p < impl_->pairs.size(); ++p) {
      const auto [a, b] = impl_->pairs[p];
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      const int na = team_.robots[ua].nq(), nb = team_.robots[ub].nq();
      VecJ<AD> qa(na), qb(nb);
      seedAD(qa, VecJ<double>(w.segment(stateIndex(k) + team_.stateOffset(a), na)), 0, na + nb);
      seedAD(qb, VecJ<double>(w.segment(stateIndex(k) + team_.stateOffset(b), nb)), na, na + nb);
      pairBlock<AD>(team_, a, b, impl_->robot_ad[ua], impl_->robot_ad2[ub], qa, qb, rows.data());
      const int n = countVolumes(team_.robots[ua]) * countVolumes(team_.robots[ub]);
      for (int q = 0; q < n; ++q) {
        const ADDer& der = rows[static_cast<std::size_t>(q)].derivatives();
        for (int c = 0; c < na + nb; ++c) v.push_back(der.size() == na + nb ? der(c) : 0.0);
      }
    }
  }
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < na_; ++i) torqueRowJacobian(w, k, i, v);
  values = Eigen::Map<const VecD>(v.data(), static_cast<Eigen::Index>(v.size()));
}

VecE<double> CentralizedOcp::errorOf(const VecD& X) {
  const int n = team_.robots[0].nq();
  CoupledAgentData& d = impl_->coupled[0];
  computeCoupledTerms(agents_[0], d, X.head(n), X.segment(n, n));
  VecE<double> e(2 * m_);
  e.head(m_) = objectTaskError(team_.object.task, d.grasp.x_O, input_.x_des);
  e.tail(m_) = d.grasp.v_O;
  return e;
}

void CentralizedOcp::updateInputReference() {
  input_.U_ref = VecD::Zero(nU_);
  if (!settings_.gravity_compensated_cost) return;
  for (int i = 0; i < na_; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int n = team_.robots[ui].nq();
    CoupledAgentData& d = impl_->coupled[ui];
    computeCoupledTerms(agents_[ui], d, input_.X0.segment(team_.stateOffset(i), n),
                        VecJ<double>::Zero(n));
    input_.U_ref.segment(i * m_, m_) = gravityCompensatingInput(d);
  }
}

namespace {

struct ObjectTerms {
  VecE<double> e;
  Eigen::MatrixXd Je;  ///< de/dx_1 (2m x 2 n_1)
};

}  // namespace

// e and de/dx_1 at node k
static ObjectTerms objectTerms(const CoupledAgentModel& a0, CoupledAgentDataTpl<AD>& ad,
                               const VecX<double>& x1, const VecT<double>& x_des, int m) {
  VecT<double> xo, vo;
  MatD dx, dv;
  objectStateDerivatives(a0, ad, x1, xo, vo, dx, dv);
  ObjectTerms t;
  t.e.resize(2 * m);
  t.e.head(m) = objectTaskError(a0.object.task, xo, x_des);
  t.e.tail(m) = vo;
  t.Je.resize(2 * m, x1.size());
  t.Je.topRows(m) = dx;
  t.Je.bottomRows(m) = dv;
  return t;
}

double CentralizedOcp::objective(const VecD& w) {
  double f = 0.0;
  const int n2 = 2 * team_.robots[0].nq();
  for (int k = 0; k <= N_; ++k) {
    const ObjectTerms t =
        objectTerms(agents_[0], *impl_->coupled_ad, w.segment(stateIndex(k), n2), input_.x_des, m_);
    f += (k == N_ ? 1.0 : settings_.dt) * t.e.dot((k == N_ ? P_ : Q_) * t.e);
    if (k < N_)
      for (int i = 0; i < na_; ++i) {
        const VecD du = w.segment(inputIndex(k) + i * m_, m_) - input_.U_ref.segment(i * m_, m_);
        f += settings_.dt * du.dot(settings_.R.cwiseProduct(du));
      }
  }
  return f;
}

void CentralizedOcp::objectiveGradient(const VecD& w, VecD& grad) {
  grad.setZero(nw_);
  const int n2 = 2 * team_.robots[0].nq();
  for (int k = 0; k <= N_; ++k) {
    const ObjectTerms t =
        objectTerms(agents_[0], *impl_->coupled_ad, w.segment(stateIndex(k), n2), input_.x_des, m_);
    const double s = k == N_ ? 1.0 : settings_.dt;
    grad.segment(stateIndex(k), n2) = 2.0 * s * t.Je.transpose() * ((k == N_ ? P_ : Q_) * t.e);
    if (k < N_)
      for (int i = 0; i < na_; ++i) {
        const VecD du = w.segment(inputIndex(k) + i * m_, m_) - input_.U_ref.segment(i * m_, m_);
        grad.segment(inputIndex(k) + i * m_, m_) =
            2.0 * settings_.dt * settings_.R.cwiseProduct(du);
      }
  }
}

bool CentralizedOcp::hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows.clear();
  cols.clear();
  const int n2 = 2 * team_.robots[0].nq();
  for (int k = 0; k <= N_; ++k) {
    for (int r = 0; r < n2; ++r)
      for (int c = 0; c <= r; ++c) {
        rows.push_back(stateIndex(k) + r);
        cols.push_back(stateIndex(k) + c);
      }
    if (k < N_)
      for (int r = 0; r < nU_; ++r) {
        rows.push_back(inputIndex(k) + r);
        cols.push_back(inputIndex(k) + r);
      }
  }
  return true;
}

void CentralizedOcp::hessianValues(const VecD& w, double objective_factor, const VecD& /*lambda*/,
                                   VecD& values) {
  const int n2 = 2 * team_.robots[0].nq();
  values.resize((N_ + 1) * n2 * (n2 + 1) / 2 + N_ * nU_);
  int idx = 0;
  for (int k = 0; k <= N_; ++k) {
    const ObjectTerms t =
        objectTerms(agents_[0], *impl_->coupled_ad, w.segment(stateIndex(k), n2), input_.x_des, m_);
    const double s = k == N_ ? 1.0 : settings_.dt;
    const Eigen::MatrixXd H =
        2.0 * s * objective_factor * t.Je.transpose() * (k == N_ ? P_ : Q_) * t.Je;
    for (int r = 0; r < n2; ++r)
      for (int c = 0; c <= r; ++c) values(idx++) = H(r, c);
    if (k < N_)
      for (int r = 0; r < nU_; ++r)
        values(idx++) = 2.0 * settings_.dt * objective_factor * settings_.R(r % m_);
  }
}

void CentralizedOcp::setTerminalWeight(const Eigen::MatrixXd& P) {
  if (P.rows() != 2 * m_ || P.cols() != 2 * m_ || !P.allFinite())
    throw std::invalid_argument("centralized ocp: terminal weight must be a finite 2m x 2m matrix");
  P_ = 0.5 * (P + P.transpose());
}

bool CentralizedOcp::stageTransition(int k, const Eigen::VectorXd& w, Eigen::VectorXd& phi) {
  if (k < 0 || k >= N_) return false;
  phi = integrate(w.segment(stateIndex(k), nX_), w.segment(inputIndex(k), nU_));
  return true;
}

bool CentralizedOcp::ocpLayout(OcpLayout& l) const {
  l = interleavedLayout(N_, nX_, nU_, 0, row_dyn_);
  return true;
}

VecD CentralizedOcp::initialGuess() const {
  VecD w = VecD::Zero(nw_);
  for (int k = 0; k <= N_; ++k) w.segment(stateIndex(k), nX_) = input_.X0;
  for (int k = 0; k < N_; ++k) w.segment(inputIndex(k), nU_) = input_.U_ref;
  return w;
}

Eigen::MatrixXd centralizedLqrTerminalWeight(CentralizedOcp& ocp, const VecD& X_goal,
                                             const VecD& U_goal, int max_iterations) {
  const TeamModel& team = ocp.team();
  const int m = team.m();
  const int nX = ocp.nX();
  Eigen::MatrixXd A, B;
  ocp.stageJacobians(X_goal, U_goal, A, B);
  // T = de/dX (through agent 1) and S = dX/de along the grasp manifold at rest
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(2 * m, nX);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(nX, 2 * m);
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    CoupledAgentModel a;
    a.robot = team.robots[ui];
    a.object = team.object;
    a.grasp = team.grasps[ui];
    const int n = a.robot.nq();
    const int off = team.stateOffset(i);
    CoupledAgentDataTpl<AD> ad(a);
    VecT<double> xo, vo;
    MatD dx, dv;
    objectStateDerivatives(a, ad, VecX<double>(X_goal.segment(off, 2 * n)), xo, vo, dx, dv);
    const Eigen::MatrixXd Jq = dx.leftCols(n);    // dx_O/dq_i
    const Eigen::MatrixXd Jqd = dv.rightCols(n);  // dv_O/dqd_i (dv_O/dq_i = 0 at rest)
    if (i == 0) {
      T.block(0, off, m, 2 * n) = dx;
      T.block(m, off, m, 2 * n) = dv;
    }
    S.block(off, 0, n, m) = Jq.completeOrthogonalDecomposition().pseudoInverse();
    S.block(off + n, m, n, m) = Jqd.completeOrthogonalDecomposition().pseudoInverse();
  }
  const Eigen::MatrixXd Ae = T * A * S;
  const Eigen::MatrixXd Be = T * B;
  const AgentOcpSettings& s = ocp.settings();
  const Eigen::MatrixXd Qd = s.dt * Eigen::MatrixXd(s.Q.asDiagonal());
  Eigen::VectorXd r(ocp.nU());
  for (int i = 0; i < ocp.nU(); ++i) r(i) = s.R(i % m);
  const Eigen::MatrixXd Rd = s.dt * Eigen::MatrixXd(r.asDiagonal());
  return discreteRiccati(Ae, Be, Qd, Rd, max_iterations);
}

}  // namespace cotrans
