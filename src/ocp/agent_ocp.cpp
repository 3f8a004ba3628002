#include "cotrans/ocp/agent_ocp.hpp"

#include "cotrans/common/parallel.hpp"
#include "cotrans/model/coupled_jacobian.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace cotrans {

/// The scalar of the dynamics' Jacobians: eager dual numbers with 8 directions, the paper agent's
/// 2 n = 8 in one pass (1.7x faster than 4 passes of Eigen's AutoDiffScalar over 2;
/// BM_CoupledDynamicsJacobianBy in cotrans_bench_model).
using DynDual = Dual<8>;

namespace {

// |A v|^2 (a follower's arm rates implied by the object velocity v), row by row: no temporary
// (heap) matrices inside a solver iteration
template <class S>
S squaredRate(const Eigen::MatrixXd& A, const VecT<S>& v) {
  S r2 = S(0);
  for (Eigen::Index a = 0; a < A.rows(); ++a) {
    S rate = S(0);
    for (Eigen::Index c = 0; c < A.cols(); ++c) rate += A(a, c) * v(c);
    r2 += rate * rate;
  }
  return r2;
}

// of a pair of workspaces, the one in doubles (S = double) or in chunked-AD scalars
template <class S, class D, class C>
auto& byScalar(D& in_doubles, C& in_ad) {
  if constexpr (std::is_same_v<S, double>)
    return in_doubles;
  else
    return in_ad;
}

int countVolumes(const RobotModel& r) {
  int n = 0;
  for (const Link& l : r.links) n += static_cast<int>(l.volumes.size());
  return n;
}

}  // namespace

struct AgentOcp::Eval {
  std::vector<VecX<double>> phi;          ///< stage k: Phi(x_k, u_k)
  std::vector<MatD> A, B;                 ///< stage k: dPhi/dx, dPhi/du
  std::vector<Eigen::VectorXd> path_val;  ///< node k = 1..N at k - 1
  std::vector<Eigen::MatrixXd> path_jac;
  std::vector<Eigen::VectorXd> fin_val;  ///< stage k = 0..N-1: the followers' input rows
  std::vector<Eigen::MatrixXd> fin_jac;
  std::vector<Eigen::VectorXd> trq_val;  ///< stage k = 0..N-1: the joint input rows
  std::vector<Eigen::MatrixXd> trq_jac;
  std::vector<double> cost;  ///< node k = 0..N: stage cost, gradients, Gauss-Newton block
  std::vector<VecX<double>> gx;
  std::vector<VecT<double>> gu;
  std::vector<MatD> H;
};

struct AgentOcp::Work {
  explicit Work(const CoupledAgentModel& m) : d(m), c(m), dual(m), jac(m) {}
  CoupledAgentData d;                 ///< doubles
  CoupledAgentDataTpl<ADC> c;         ///< chunked-AD scalars (path rows, object state)
  CoupledAgentDataTpl<DynDual> dual;  ///< the dynamics' Jacobians by AD
  CoupledJacobianWork jac;            ///< the same with the analytic agent-term derivatives
  Eigen::Matrix<ADC, Eigen::Dynamic, 1> path_ad;
  Eigen::VectorXd path_val;
  Eigen::MatrixXd path_jac;
  Eigen::VectorXd path_double;
  Eigen::Matrix<ADC, Eigen::Dynamic, 1> fin_ad;  ///< the followers' input rows of a stage
  Eigen::VectorXd fin_val, fin_double;
  Eigen::MatrixXd fin_jac;
  Eigen::Matrix<ADC, Eigen::Dynamic, 1> trq_ad;  ///< the joint input rows of a stage
  Eigen::VectorXd trq_val, trq_double;
  Eigen::MatrixXd trq_jac;
  std::vector<double> sep_lambda;  ///< per separation row: the maximizer of F
  bool reuse_lambda = false;       ///< pathConstraints: take sep_lambda as given
  /// Leader with exact followers: follower f's kinematics workspaces and, per node k, its
  /// configuration q(k) and dq/dx_O(k) at the object pose (key_p, key_R) they were solved for
  struct Follower {
    Follower(const CoupledAgentModel& m, int nodes)
        : ik(m.robot),
          d(m.robot),
          c(m.robot),
          ad(m),
          cd(m),
          cc(m),
          q(static_cast<std::size_t>(nodes)),
          D(static_cast<std::size_t>(nodes)),
          key_p(static_cast<std::size_t>(nodes)),
          key_R(static_cast<std::size_t>(nodes)),
          key_seed(static_cast<std::size_t>(nodes)),
          valid(static_cast<std::size_t>(nodes), 0) {}
    RobotData ik, d;               ///< the inverse kinematics; the rows in doubles
    RobotDataTpl<ADC> c;           ///< the rows in chunked-AD scalars
    CoupledAgentDataTpl<AD> ad;    ///< dx_Ol/dq_l
    CoupledAgentData cd;           ///< the follower's coupled terms (input rows), doubles
    CoupledAgentDataTpl<ADC> cc;   ///< the same in chunked-AD scalars
    std::vector<VecJ<double>> q;   ///< node k: q_l(k)
    std::vector<MatJT<double>> D;  ///< node k: dq_l/dx_O
    std::vector<Vec3<double>> key_p;
    std::vector<Mat3<double>> key_R;
    std::vector<VecJ<double>> key_seed;
    std::vector<char> valid;  ///< node k: q, D are for key_p, key_R
  };
  std::vector<Follower> followers;
};

struct AgentOcp::Prefetch {
  struct Stage {
    explicit Stage(const CoupledAgentModel& m) : wk(m) {}
    AgentOcp* ocp = nullptr;
    Work wk;
    VecX<double> x, phi;  // key (x, u) and results
    VecT<double> u;
    MatD A, B;
    bool valid = false;  // results for the key (set by the task)
    double seconds = 0.0;
    BackgroundTask task;
    static void run(void* ctx) {
      Stage& s = *static_cast<Stage*>(ctx);
      const auto t0 = std::chrono::steady_clock::now();
      s.ocp->stageSensitivities(s.wk, s.x, s.u, s.phi, s.A, s.B);
      s.valid = true;
      s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  std::vector<std::unique_ptr<Stage>> stages;  // stage k
  int hits = 0;
};

AgentOcp::AgentOcp(const CoupledAgentModel& model, const AgentOcpSettings& settings,
                   WorkerPool& pool)
    : model_(model), settings_(settings), pool_(&pool) {
  nx_ = model.nx();
  m_ = model.m();
  N_ = settings.horizon;
  if (N_ < 1) throw std::invalid_argument("ocp: horizon must be at least 1 stage");
  if (!(settings.dt > 0.0)) throw std::invalid_argument("ocp: dt must be positive");
  if (settings.substeps < 1) throw std::invalid_argument("ocp: substeps must be at least 1");
  if (settings.R.size() != m_) throw std::invalid_argument("ocp: R must have m entries");
  if (settings.role == AgentRole::kLeader &&
      (settings.Q.size() != 2 * m_ || settings.P.size() != 2 * m_))
    throw std::invalid_argument("ocp: Q and P must have 2m entries");
  if (settings.role == AgentRole::kFollower && settings.track_weight.size() != 2 * m_)
    throw std::invalid_argument("ocp: track_weight must have 2m entries");
  if (settings.u_max.size() != m_) throw std::invalid_argument("ocp: u_max must have m entries");
  if (!(settings.speed_margin >= 0.0 && settings.speed_margin < 1.0))
    throw std::invalid_argument("ocp: speed_margin must be in [0, 1)");
  if (!(settings.position_margin >= 0.0 && std::isfinite(settings.position_margin)))
    throw std::invalid_argument("ocp: position_margin must be finite and non-negative");
  if (!(settings.det_margin >= 0.0 && std::isfinite(settings.det_margin)))
    throw std::invalid_argument("ocp: det_margin must be finite and non-negative");
  if (!(settings.recovery_penalty > 0.0 && std::isfinite(settings.recovery_penalty)))
    throw std::invalid_argument("ocp: recovery_penalty must be finite and positive");
  if (!(settings.follower_input_penalty > 0.0 && std::isfinite(settings.follower_input_penalty)))
    throw std::invalid_argument("ocp: follower_input_penalty must be finite and positive");
  const int nvol = countVolumes(model.robot);
  has_arm_ = std::isfinite(model.robot.arm_speed_limit) && !model.robot.arm_joints.empty();
  const bool leader = settings.role == AgentRole::kLeader;
  np_ = nvol * settings.num_obstacles + (leader ? settings.num_obstacles : 0) +
        (leader ? settings.num_attached_volumes * settings.num_obstacles : 0) +
        nvol * settings.num_other_volumes;
  n_sep_ = np_;
  n_rate_ = leader ? static_cast<int>(settings.follower_arm_speed_limits.size()) : 0;
  if (settings.follower_q_lower.size() != settings.follower_q_upper.size())
    throw std::invalid_argument("ocp: follower joint limits need lower and upper vectors");
  n_qlim_ = 0;
  if (leader)
    for (std::size_t f = 0; f < settings.follower_q_lower.size(); ++f) {
      if (settings.follower_q_lower[f].size() != settings.follower_q_upper[f].size())
        throw std::invalid_argument("ocp: follower joint limits of different sizes");
      for (Eigen::Index j = 0; j < settings.follower_q_lower[f].size(); ++j)
        if (std::isfinite(settings.follower_q_lower[f](j)) ||
            std::isfinite(settings.follower_q_upper[f](j)))
          ++n_qlim_;
    }
  exact_followers_ = leader && !settings.follower_models.empty();
  if (exact_followers_) {
    const std::size_t nf = settings.follower_models.size();
    if ((!settings.follower_arm_speed_limits.empty() &&
         settings.follower_arm_speed_limits.size() != nf) ||
        (!settings.follower_q_lower.empty() && settings.follower_q_lower.size() != nf))
      throw std::invalid_argument(
          "ocp: follower_models must have one model per follower of the follower bounds");
    for (const CoupledAgentModel& f : settings.follower_models)
      if (f.m() != model.m())
        throw std::invalid_argument("ocp: a follower model of another task dimension");
  }
  if (exact_followers_ && settings.num_attached_volumes > 0) {
    // the followers' volumes at their own configurations (exactFollowerVolumeRows)
    int nv = 0;
    for (const CoupledAgentModel& f : settings.follower_models) nv += countVolumes(f.robot);
    if (nv != settings.num_attached_volumes)
      throw std::invalid_argument(
          "ocp: num_attached_volumes must be the follower models' volumes with follower_models");
  }
  if (leader && settings.bound_follower_singularity && !exact_followers_)
    throw std::invalid_argument("ocp: bound_follower_singularity needs follower_models");
  n_fdet_ = leader && settings.bound_follower_singularity
                ? static_cast<int>(settings.follower_models.size())
                : 0;
  np_ += n_rate_ + n_qlim_ + n_fdet_ + 1 + (has_arm_ ? 1 : 0);
  rate_ = std::isfinite(settings.du_max);
  term_ = leader && settings.terminal != TerminalMode::kOff;
  slack_ = term_ && settings.terminal == TerminalMode::kSoft;
  nw_ = (N_ + 1) * nx_ + N_ * m_ + (slack_ ? 1 : 0);
  row_dyn_ = nx_;
  row_rate_ = row_dyn_ + N_ * nx_;
  row_path_ = row_rate_ + (rate_ ? N_ * m_ : 0);
  row_term_ = row_path_ + N_ * np_;
  row_fin_ = row_term_ + (term_ ? 1 : 0);
  countFollowerInputRows(settings, leader);
  if (!(settings.torque_margin >= 0.0 && settings.torque_margin < 1.0))
    throw std::invalid_argument("ocp: torque_margin must be in [0, 1)");
  n_trq_ = countJointInputRows(model.robot);
  row_trq_ = row_fin_ + N_ * n_fin_;
  ng_ = row_trq_ + N_ * n_trq_;
  allocateWorkspaces(settings, leader);
}

// the leader's rows of its followers' inputs (follower_u_max, follower_du_max): n_fin_ per stage,
// fin_row_, fin_rates_ and fin_cols_
void AgentOcp::countFollowerInputRows(const AgentOcpSettings& settings, bool leader) {
  if (leader && !settings.follower_u_max.empty()) {
    if (!exact_followers_ || settings.follower_u_max.size() != settings.follower_models.size())
      throw std::invalid_argument("ocp: follower_u_max needs one follower model per follower");
    for (const Eigen::VectorXd& um : settings.follower_u_max)
      if (um.size() != m_) throw std::invalid_argument("ocp: follower_u_max must have m entries");
    if (!(settings.follower_input_margin >= 0.0 && settings.follower_input_margin < 1.0))
      throw std::invalid_argument("ocp: follower_input_margin must be in [0, 1)");
    // per follower: its wrench u_l (m rows), then its joint torques J_l^T u_l (+ tau_bar_l) of
    // the joints with a finite effort_limit (Problem 1's bound of the follower's own U_l)
    // and, with follower_du_max, the m rows of its wrench's rate
    fin_rates_ = !settings.follower_du_max.empty();
    if (fin_rates_ && settings.follower_du_max.size() != settings.follower_u_max.size())
      throw std::invalid_argument("ocp: follower_du_max needs one entry per follower_u_max");
    for (const double du : settings.follower_du_max)
      if (!(du > 0.0)) throw std::invalid_argument("ocp: follower_du_max must be positive");
    for (std::size_t f = 0; f < settings.follower_u_max.size(); ++f) {
      fin_row_.push_back(n_fin_);
      n_fin_ += m_;
      for (const Joint& j : settings.follower_models[f].robot.joints)
        n_fin_ += std::isfinite(j.effort_limit) ? 1 : 0;
      if (fin_rates_) n_fin_ += m_;
    }
  } else if (!settings.follower_du_max.empty()) {
    throw std::invalid_argument("ocp: follower_du_max needs follower_u_max");
  }
  fin_cols_ = nx_ + m_ + (fin_rates_ ? m_ : 0);
}

// the model data, one workspace per thread, the prefetch's stages, the evaluation's results, the
// weights and the input, sized once for the rows counted by the constructor
void AgentOcp::allocateWorkspaces(const AgentOcpSettings& settings, bool leader) {
  d_ = std::make_unique<CoupledAgentData>(model_);
  if (settings.threads < 0) throw std::invalid_argument("ocp: threads must be 0 (all) or positive");
  threads_ =
      std::min(settings.threads == 0 ? pool_->threads() : settings.threads, pool_->threads());
  for (int t = 0; t < threads_; ++t) {
    auto wk = std::make_unique<Work>(model_);
    wk->path_ad.resize(np_);
    wk->path_val.resize(np_);
    wk->path_jac.resize(np_, nx_);
    wk->path_double.resize(np_);
    wk->fin_ad.resize(n_fin_);
    wk->fin_val.resize(n_fin_);
    wk->fin_double.resize(n_fin_);
    wk->fin_jac.resize(n_fin_, fin_cols_);
    wk->trq_ad.resize(n_trq_);
    wk->trq_val.resize(n_trq_);
    wk->trq_double.resize(n_trq_);
    wk->trq_jac.resize(n_trq_, nx_ + 2 * m_);
    wk->sep_lambda.assign(static_cast<std::size_t>(np_), -1.0);
    if (exact_followers_)
      for (const CoupledAgentModel& f : settings.follower_models)
        wk->followers.emplace_back(f, N_ + 1);
    work_.push_back(std::move(wk));
  }
  prefetch_ = std::make_unique<Prefetch>();
  for (int k = 0; k < N_; ++k) {
    auto st = std::make_unique<Prefetch::Stage>(model_);
    st->ocp = this;
    st->x.setZero(nx_);
    st->u.setZero(m_);
    st->task.set(&Prefetch::Stage::run, st.get());
    prefetch_->stages.push_back(std::move(st));
  }
  eval_ = std::make_unique<Eval>();
  {
    const auto n = static_cast<std::size_t>(N_);
    eval_->phi.assign(n, VecX<double>::Zero(nx_));
    eval_->A.assign(n, MatD::Zero(nx_, nx_));
    eval_->B.assign(n, MatD::Zero(nx_, m_));
    eval_->path_val.assign(n, Eigen::VectorXd::Zero(np_));
    eval_->path_jac.assign(n, Eigen::MatrixXd::Zero(np_, nx_));
    eval_->fin_val.assign(n, Eigen::VectorXd::Zero(n_fin_));
    eval_->fin_jac.assign(n, Eigen::MatrixXd::Zero(n_fin_, fin_cols_));
    eval_->trq_val.assign(n, Eigen::VectorXd::Zero(n_trq_));
    eval_->trq_jac.assign(n, Eigen::MatrixXd::Zero(n_trq_, nx_ + 2 * m_));
    eval_->cost.assign(n + 1, 0.0);
    eval_->gx.assign(n + 1, VecX<double>::Zero(nx_));
    eval_->gu.assign(n + 1, VecT<double>::Zero(m_));
    eval_->H.assign(n + 1, MatD::Zero(nx_, nx_));
  }
  if (leader) {
    Q_ = settings.Q.asDiagonal();
    P_ = settings.P.asDiagonal();
  } else {
    T_ = settings.track_weight.asDiagonal();
  }
  input_.x0 = VecX<double>::Zero(nx_);
  input_.u_prev = VecT<double>::Zero(m_);
  input_.x_des = VecT<double>::Zero(m_);
  input_.u_ref = VecT<double>::Zero(m_);
  input_.x_O0 = VecT<double>::Zero(m_);
}

AgentOcp::~AgentOcp() {
  finishPrefetch();  // no task may outlive its workspace
}

void AgentOcp::prefetchDynamics(const Eigen::VectorXd& w, int first) {
  if (w.size() != nw_) throw std::invalid_argument("ocp: prefetch point of wrong size");
  finishPrefetch();
  Prefetch& pf = *prefetch_;
  for (int k = 0; k < N_; ++k) {
    Prefetch::Stage& s = *pf.stages[static_cast<std::size_t>(k)];
    s.valid = false;
    s.seconds = 0.0;
    if (k < first) continue;
    s.x = w.segment(stateIndex(k), nx_);
    s.u = w.segment(inputIndex(k), m_);
    pool_->submit(s.task);
  }
}

void AgentOcp::finishPrefetch() {
  if (!prefetch_) return;
  for (const auto& s : prefetch_->stages) pool_->wait(s->task);
}

double AgentOcp::prefetchSeconds() const {
  double t = 0.0;
  for (const auto& s : prefetch_->stages) t += s->seconds;
  return t;
}

int AgentOcp::takePrefetchHits() {
  const int h = prefetch_->hits;
  prefetch_->hits = 0;
  return h;
}

bool AgentOcp::prefetched(int k, const VecX<double>& x, const VecT<double>& u, VecX<double>& phi,
                          MatD& A, MatD& B) {
  Prefetch::Stage& s = *prefetch_->stages[static_cast<std::size_t>(k)];
  // bitwise keys: -0.0 and 0.0 differ, a NaN never matches
  if (!s.valid || std::memcmp(s.x.data(), x.data(), sizeof(double) * nx_) != 0 ||
      std::memcmp(s.u.data(), u.data(), sizeof(double) * m_) != 0 || !x.allFinite() ||
      !u.allFinite())
    return false;
  phi = s.phi;
  A = s.A;
  B = s.B;
  return true;
}

void AgentOcp::bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
                      Eigen::VectorXd& g_hi) const {
  const double inf = std::numeric_limits<double>::infinity();
  const int n = model_.nq();
  const double shrink = 1.0 - settings_.speed_margin;
  w_lo.setConstant(nw_, -inf);
  w_hi.setConstant(nw_, inf);
  for (int k = 1; k <= N_; ++k) {  // x_0 is fixed by its equality: no bounds there
    for (int j = 0; j < n; ++j) {
      const Joint& jt = model_.robot.joints[static_cast<std::size_t>(j)];
      w_lo(stateIndex(k) + j) = jt.lower + settings_.position_margin;
      w_hi(stateIndex(k) + j) = jt.upper - settings_.position_margin;
      w_lo(stateIndex(k) + n + j) = -shrink * jt.velocity_limit;
      w_hi(stateIndex(k) + n + j) = shrink * jt.velocity_limit;
    }
  }
  for (int k = 0; k < N_; ++k) {
    w_lo.segment(inputIndex(k), m_) = -settings_.u_max;
    w_hi.segment(inputIndex(k), m_) = settings_.u_max;
  }
  if (slack_) w_lo(slackIndex()) = 0.0;
  g_lo.setZero(ng_);
  g_hi.setZero(ng_);
  if (rate_) {
    g_lo.segment(row_rate_, N_ * m_).setConstant(-settings_.du_max * settings_.dt);
    g_hi.segment(row_rate_, N_ * m_).setConstant(settings_.du_max * settings_.dt);
  }
  // path rows of each node: [separations | followers' arm rates | followers' joint positions |
  // followers' det(J_l J_l^T) | det(J J^T) | own arm speed]
  for (int k = 1; k <= N_; ++k) {
    const int r0 = pathRow(k);
    g_lo.segment(r0, n_sep_).setConstant(settings_.clearance);
    g_hi.segment(r0, n_sep_).setConstant(inf);
    for (int f = 0; f < n_rate_; ++f) {
      const double lim = shrink * settings_.follower_arm_speed_limits[static_cast<std::size_t>(f)];
      g_lo(r0 + n_sep_ + f) = -inf;
      g_hi(r0 + n_sep_ + f) = lim * lim;
    }
    int rq = r0 + n_sep_ + n_rate_;
    if (n_qlim_ > 0)
      for (std::size_t f = 0; f < settings_.follower_q_lower.size(); ++f)
        for (Eigen::Index j = 0; j < settings_.follower_q_lower[f].size(); ++j) {
          const double lo = settings_.follower_q_lower[f](j), hi = settings_.follower_q_upper[f](j);
          if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
          g_lo(rq) = lo + settings_.position_margin;
          g_hi(rq) = hi - settings_.position_margin;
          ++rq;
        }
    for (int f = 0; f < n_fdet_; ++f) {
      g_lo(rq + f) = settings_.det_eps * (1.0 + settings_.det_margin);
      g_hi(rq + f) = inf;
    }
    const int r_det = r0 + n_sep_ + n_rate_ + n_qlim_ + n_fdet_;
    g_lo(r_det) = settings_.det_eps * (1.0 + settings_.det_margin);
    g_hi(r_det) = inf;
    if (has_arm_) {
      g_lo(r_det + 1) = -inf;
      const double lim = shrink * model_.robot.arm_speed_limit;
      g_hi(r_det + 1) = lim * lim;
    }
  }
  if (term_) {
    g_lo(row_term_) = -inf;
    g_hi(row_term_) = settings_.epsilon_terminal;
  }
  for (int k = 0; k < N_; ++k)
    for (std::size_t f = 0; f < settings_.follower_u_max.size(); ++f) {
      int r = row_fin_ + k * n_fin_ + fin_row_[f];
      const double s = 1.0 - settings_.follower_input_margin;
      for (int c = 0; c < m_; ++c, ++r) {
        g_lo(r) = -s * settings_.follower_u_max[f](c);
        g_hi(r) = s * settings_.follower_u_max[f](c);
      }
      for (const Joint& j : settings_.follower_models[f].robot.joints)
        if (std::isfinite(j.effort_limit)) {
          g_lo(r) = -s * j.effort_limit;
          g_hi(r++) = s * j.effort_limit;
        }
      if (!fin_rates_) continue;
      const double du = s * settings_.dt * settings_.follower_du_max[f];
      for (int c = 0; c < m_; ++c, ++r) {
        g_lo(r) = -du;
        g_hi(r) = du;
      }
    }
  for (int k = 0; k < N_; ++k) {
    const int r = row_trq_ + k * n_trq_;
    jointInputRowBounds(model_.robot, settings_.torque_margin, k == 0, g_lo.data() + r,
                        g_hi.data() + r);
  }
}

void AgentOcp::jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows.clear();
  cols.clear();
  auto add = [&](int r, int c) {
    rows.push_back(r);
    cols.push_back(c);
  };
  for (int i = 0; i < nx_; ++i) add(i, stateIndex(0) + i);
  for (int k = 0; k < N_; ++k) {
    for (int i = 0; i < nx_; ++i) {
      const int r = row_dyn_ + k * nx_ + i;
      for (int c = 0; c < nx_ + m_; ++c) add(r, stateIndex(k) + c);
      add(r, stateIndex(k + 1) + i);
    }
  }
  if (rate_) {
    for (int k = 0; k < N_; ++k)
      for (int i = 0; i < m_; ++i) {
        add(row_rate_ + k * m_ + i, inputIndex(k) + i);
        if (k > 0) add(row_rate_ + k * m_ + i, inputIndex(k - 1) + i);
      }
  }
  for (int k = 1; k <= N_; ++k)
    for (int p = 0; p < np_; ++p)
      for (int c = 0; c < nx_; ++c) add(pathRow(k) + p, stateIndex(k) + c);
  if (term_) {
    for (int c = 0; c < nx_; ++c) add(row_term_, stateIndex(N_) + c);
    if (slack_) add(row_term_, slackIndex());
  }
  for (int k = 0; k < N_; ++k)
    for (int p = 0; p < n_fin_; ++p) {
      for (int c = 0; c < nx_ + m_; ++c) add(row_fin_ + k * n_fin_ + p, stateIndex(k) + c);
      if (fin_rates_ && k > 0)
        for (int c = 0; c < m_; ++c) add(row_fin_ + k * n_fin_ + p, inputIndex(k - 1) + c);
    }
  for (int k = 0; k < N_; ++k)
    for (int p = 0; p < n_trq_; ++p) {
      for (int c = 0; c < nx_ + m_; ++c) add(row_trq_ + k * n_trq_ + p, stateIndex(k) + c);
      if (k > 0)
        for (int c = 0; c < m_; ++c) add(row_trq_ + k * n_trq_ + p, inputIndex(k - 1) + c);
    }
}

template <class S>
VecX<S> AgentOcp::integrateT(const VecX<S>& x, const VecT<S>& u, CoupledAgentDataTpl<S>& d) {
  const double h = settings_.dt / settings_.substeps;
  VecX<S> xk = x;
  for (int s = 0; s < settings_.substeps; ++s) {
    coupledDynamics(model_, d, xk, u);
    const VecX<S> k1 = d.xdot;
    coupledDynamics(model_, d, VecX<S>(xk + S(0.5 * h) * k1), u);
    const VecX<S> k2 = d.xdot;
    coupledDynamics(model_, d, VecX<S>(xk + S(0.5 * h) * k2), u);
    const VecX<S> k3 = d.xdot;
    coupledDynamics(model_, d, VecX<S>(xk + S(h) * k3), u);
    xk += S(h / 6.0) * (k1 + S(2) * k2 + S(2) * k3 + d.xdot);
  }
  return xk;
}

VecX<double> AgentOcp::integrate(const VecX<double>& x, const VecT<double>& u) {
  return integrateT<double>(x, u, *d_);
}

template <class S>
void AgentOcp::followerConfiguration(Work& wk, int k, int f, const Vec3<S>& p_O, const Mat3<S>& R_O,
                                     const VecT<S>& x_O, VecJ<S>& q_S) {
  Work::Follower& fw = wk.followers[static_cast<std::size_t>(f)];
  const CoupledAgentModel& mf = settings_.follower_models[static_cast<std::size_t>(f)];
  const auto uk = static_cast<std::size_t>(k);
  const int nf = mf.nq();
  Vec3<double> p;
  Mat3<double> R;
  for (int r = 0; r < 3; ++r) {
    p(r) = value(p_O(r));
    for (int c = 0; c < 3; ++c) R(r, c) = value(R_O(r, c));
  }
  // seeded by the follower's measured configuration, never by an earlier solve: the result is
  // a function of (pose, seed) alone, whichever thread computes it (bit for bit)
  const VecJ<double>& seed = input_.follower_q[static_cast<std::size_t>(f)];
  if (!(fw.valid[uk] && fw.key_p[uk] == p && fw.key_R[uk] == R && fw.key_seed[uk] == seed)) {
    IkSettings ik;
    ik.max_iterations = 30;
    const IkResult r = inverseKinematics(mf.robot, mf.object, mf.grasp, p, R, seed, fw.ik, ik);
    // not converged (the pose is out of the follower's reach): the closest configuration, whose
    // rows then say how far the plan is from one the follower can follow
    fw.q[uk] = r.q;
    VecX<double> xf = VecX<double>::Zero(2 * nf);
    xf.head(nf) = r.q;
    VecT<double> xo, vo;
    MatD dx, dv;
    objectStateDerivatives(mf, fw.ad, xf, xo, vo, dx, dv);
    // minimum-norm inverse of dx_Ol/dq_l (the inverse for n_l = m)
    const MatTJ<double> Jx = dx.leftCols(nf);
    const MatTT<double> JJt = Jx * Jx.transpose();
    fw.D[uk] = Jx.transpose() * JJt.partialPivLu().inverse();
    fw.key_p[uk] = p;
    fw.key_R[uk] = R;
    fw.key_seed[uk] = seed;
    fw.valid[uk] = 1;
  }
  // x_O - value(x_O) carries the derivatives only: no angle wrapping needed
  const MatJT<double>& D = fw.D[uk];
  q_S.resize(nf);
  for (int j = 0; j < nf; ++j) {
    S qj = S(fw.q[uk](j));
    for (int c = 0; c < D.cols(); ++c) qj += D(j, c) * (x_O(c) - S(value(x_O(c))));
    q_S(j) = qj;
  }
}

// The followers' (and passive robots') volumes against the obstacles at node k, each follower at
// its configuration for the planned object pose (followerConfiguration), in the order of
// input_.attached: carried robot, its volumes, obstacles. Rows p.. of out; returns the next row.
template <class S>
int AgentOcp::exactFollowerVolumeRows(Work& wk, int k, const RobotDataTpl<S>& rd,
                                      const Vec3<S>& p_O, const Mat3<S>& R_O,
                                      Eigen::Matrix<S, Eigen::Dynamic, 1>& out, int p) {
  GraspKinematicsTpl<S> gk;  // the planned object coordinates (positions only)
  computeGraspKinematics(model_.robot, model_.object, model_.grasp, rd, VecJ<S>::Zero(model_.nq()),
                         gk);
  for (std::size_t f = 0; f < settings_.follower_models.size(); ++f) {
    const CoupledAgentModel& mf = settings_.follower_models[f];
    RobotDataTpl<S>& rf = byScalar<S>(wk.followers[f].d, wk.followers[f].c);
    VecJ<S> qf;
    followerConfiguration(wk, k, static_cast<int>(f), p_O, R_O, gk.x_O, qf);
    forwardKinematics(mf.robot, rf, qf);
    std::array<WorldEllipsoid<S>, kMaxVolumes> vols;
    const int nv = agentVolumes(mf.robot, rf, vols);
    for (int v = 0; v < nv; ++v)
      for (const Ellipsoid& o : input_.obstacles) {
        double& lam = wk.sep_lambda[static_cast<std::size_t>(p)];
        if (!wk.reuse_lambda) lam = -1.0;
        out(p++) = ellipsoidSeparation<S>(vols[static_cast<std::size_t>(v)], toWorld<S>(o), lam);
      }
  }
  return p;
}

template <class S>
int AgentOcp::followerRows(Work& wk, int k, const RobotDataTpl<S>& rd,
                           const GraspKinematicsTpl<S>& gk,
                           Eigen::Matrix<S, Eigen::Dynamic, 1>& out, bool position_rows) {
  int p = n_sep_;
  if (!exact_followers_) {
    // followers' arm rates implied by the planned object velocity (rigid-team approximation)
    for (const Eigen::MatrixXd& A : input_.follower_rate_maps) out(p++) = squaredRate(A, gk.v_O);
    if (!position_rows) return p;
    // followers' joint positions implied by the planned object pose (first order)
    if (n_qlim_ > 0) {
      VecT<S> dxo = gk.x_O - input_.x_O0.template cast<S>();
      for (int r = 0; r < m_; ++r)
        if (isAngleRow(model_.object.task, r)) {
          // wrap the angle difference by its value (a constant shift keeps the derivative)
          const double shift = wrapAngle(value(dxo(r))) - value(dxo(r));
          dxo(r) += S(shift);
        }
      for (std::size_t f = 0; f < settings_.follower_q_lower.size(); ++f) {
        const Eigen::MatrixXd& B = input_.follower_pose_maps[f];
        for (Eigen::Index j = 0; j < settings_.follower_q_lower[f].size(); ++j) {
          if (!std::isfinite(settings_.follower_q_lower[f](j)) &&
              !std::isfinite(settings_.follower_q_upper[f](j)))
            continue;
          S q_imp = S(input_.follower_q[f](j));
          for (Eigen::Index c = 0; c < B.cols(); ++c) q_imp += B(j, c) * dxo(c);
          out(p++) = q_imp;
        }
      }
    }
    return p;
  }
  // exact: each follower's configuration at the planned object pose (rigid grasps)
  const Vec3<S> p_O = rd.p_E + rd.R_E * model_.grasp.p_EO.template cast<S>();
  const Mat3<S> R_O = rd.R_E * model_.grasp.R_EO.template cast<S>();
  const int nfol = static_cast<int>(settings_.follower_models.size());
  const int p_q0 = n_sep_ + n_rate_, p_det0 = n_sep_ + n_rate_ + n_qlim_;
  int pq = p_q0;
  for (int f = 0; f < nfol; ++f) {
    const CoupledAgentModel& mf = settings_.follower_models[static_cast<std::size_t>(f)];
    Work::Follower& fw = wk.followers[static_cast<std::size_t>(f)];
    RobotDataTpl<S>& rf = byScalar<S>(fw.d, fw.c);
    VecJ<S> qf;
    followerConfiguration(wk, k, f, p_O, R_O, gk.x_O, qf);
    forwardKinematics(mf.robot, rf, qf);
    computeJacobian(mf.robot, rf);
    if (n_rate_ > 0) {
      // minimum-norm joint rates of the follower for the planned object velocity
      GraspKinematicsTpl<S> gf;
      computeGraspKinematics(mf.robot, mf.object, mf.grasp, rf, VecJ<S>::Zero(mf.nq()), gf);
      const MatTJ<S> Jt = gf.J_iO * rf.J;
      const MatTT<S> JJt = Jt * Jt.transpose();
      const VecT<S> y = JJt.partialPivLu().solve(gk.v_O);
      S r2 = S(0);
      for (int a : mf.robot.arm_joints) {
        S rate = S(0);
        for (int c = 0; c < m_; ++c) rate += Jt(c, a) * y(c);
        r2 += rate * rate;
      }
      out(n_sep_ + f) = r2;
    }
    if (!position_rows) continue;
    if (n_qlim_ > 0) {
      const Eigen::VectorXd& lo = settings_.follower_q_lower[static_cast<std::size_t>(f)];
      const Eigen::VectorXd& hi = settings_.follower_q_upper[static_cast<std::size_t>(f)];
      for (Eigen::Index j = 0; j < lo.size(); ++j)
        if (std::isfinite(lo(j)) || std::isfinite(hi(j))) out(pq++) = qf(j);
    }
    if (n_fdet_ > 0) out(p_det0 + f) = manipulabilityDeterminant(rf);
  }
  return p_det0 + n_fdet_;
}

template <class S>
void AgentOcp::followerInputs(Work& wk, int k, const VecX<S>& x, const VecT<S>& u,
                              const VecT<S>& u_prev, Eigen::Matrix<S, Eigen::Dynamic, 1>& out) {
  const int n = model_.nq();
  CoupledAgentDataTpl<S>& d = byScalar<S>(wk.d, wk.c);
  out.resize(n_fin_);
  const RobotDataTpl<S>& r = d.robot;
  const GraspKinematicsTpl<S>& gk = d.grasp;
  // the object's planned acceleration: the leader's own dynamics at (x_k, u_k); with the rate
  // rows also at (x_k, u_{k-1}), the same terms
  coupledDynamics(model_, d, x, u);
  const VecT<S> a_O = gk.J_iO * VecT<S>(r.J * VecJ<S>(d.xdot.tail(n)) + r.Jdot_qdot) + gk.Jdot_iO_v;
  VecT<S> a_O_prev = a_O;
  if (fin_rates_) {
    coupledDynamicsFromTerms(model_, d, x, u_prev);
    a_O_prev = gk.J_iO * VecT<S>(r.J * VecJ<S>(d.xdot.tail(n)) + r.Jdot_qdot) + gk.Jdot_iO_v;
  }
  const VecT<S> v_O = gk.v_O;
  const VecT<S> x_O = gk.x_O;
  const Vec3<S> p_O = gk.p_O;
  const Mat3<S> R_O = gk.R_O;
  for (std::size_t f = 0; f < settings_.follower_u_max.size(); ++f) {
    const CoupledAgentModel& mf = settings_.follower_models[f];
    Work::Follower& fw = wk.followers[f];
    CoupledAgentDataTpl<S>& cf = byScalar<S>(fw.cd, fw.cc);
    const int nf = mf.nq();
    // the follower's configuration at node k and its minimum-norm joint rates for v_O
    VecJ<S> qf;
    followerConfiguration(wk, k, static_cast<int>(f), p_O, R_O, x_O, qf);
    forwardKinematics(mf.robot, cf.robot, qf);
    computeJacobian(mf.robot, cf.robot);
    computeGraspKinematics(mf.robot, mf.object, mf.grasp, cf.robot, VecJ<S>::Zero(nf), cf.grasp);
    const VecT<S> v_E = cf.grasp.J_Oi * v_O;  // its end effector's task velocity
    const MatTT<S> JJt = cf.robot.J * cf.robot.J.transpose();
    const VecJ<S> qdf = cf.robot.J.transpose() * VecT<S>(JJt.partialPivLu().solve(v_E));
    computeCoupledTerms(mf, cf, qf, qdf);
    // J_l qdd_l from the object's acceleration: a_O = J_lO (J_l qdd_l + Jdot_l qd_l) +
    // Jdot_lO v_l; M~_l qdd_l depends on qdd_l through J_l qdd_l only
    // J_Ol^-T M~_l qdd_l for a change da_O of the object's acceleration (linear in it)
    const S c = S(mf.c);
    auto inertial = [&](const VecT<S>& da_O) {
      const VecT<S> da_E = cf.grasp.J_Oi * da_O;
      return VecT<S>(cf.grasp.J_iO.transpose() *
                     VecT<S>(c * cf.M_O * VecT<S>(cf.grasp.J_iO * da_E) +
                             cf.grasp.J_Oi.transpose() * VecT<S>(cf.robot.M * da_E)));
    };
    const VecT<S> a_E = cf.grasp.J_Oi * VecT<S>(a_O - cf.grasp.Jdot_iO_v) - cf.robot.Jdot_qdot;
    const VecT<S> Mq = c * cf.M_O * VecT<S>(cf.grasp.J_iO * a_E) +
                       cf.grasp.J_Oi.transpose() * VecT<S>(cf.robot.M * a_E);
    // eq. (coupled dynamics 2): M~_l qdd_l + C~_l qd_l + g~_l = J_Ol^T u_l, J_Ol^-T = J_lO^T
    const VecT<S> ul = cf.grasp.J_iO.transpose() * VecT<S>(Mq + cf.Ctqd + cf.gt);
    int p = fin_row_[f];
    for (int c2 = 0; c2 < m_; ++c2) out(p++) = ul(c2);
    // its joint torques, eq. (tau and u): tau_l = J_l^T u_l (+ its null-space term)
    bool torques = false;
    for (const Joint& j : mf.robot.joints) torques = torques || std::isfinite(j.effort_limit);
    if (torques) {
      VecJ<S> tau = cf.robot.J.transpose() * ul;
      if (nf > m_) tau += nullSpaceTorque(mf.robot, cf.robot, qf, qdf);
      for (int j = 0; j < nf; ++j)
        if (std::isfinite(mf.robot.joints[static_cast<std::size_t>(j)].effort_limit))
          out(p++) = tau(j);
    }
    if (!fin_rates_) continue;
    // its wrench's change over the stage from the leader's input change, u_l(x_k, u_k) -
    // u_l(x_k, u_{k-1}), the same state terms cancelling
    VecT<S> dul = inertial(VecT<S>(a_O - a_O_prev));
    if (k == 0 && !input_.follower_u_prev.empty()) {
      // stage 0 from the input the follower applied, less the part of its gap to the wrench
      // the leader's previous input needs that exceeds the bound: exact while the team's inputs
      // agree, and never infeasible at u_0 = u_prev (a follower that fell behind the plan)
      const double b =
          (1.0 - settings_.follower_input_margin) * settings_.dt * settings_.follower_du_max[f];
      for (int c2 = 0; c2 < m_; ++c2) {
        const double u_applied = input_.follower_u_prev[f](c2);
        const double gap = value(S(ul(c2) - dul(c2))) - u_applied;
        const double excess = gap - std::clamp(gap, -b, b);
        dul(c2) = ul(c2) - S(u_applied + excess);
      }
    }
    for (int c2 = 0; c2 < m_; ++c2) out(p++) = dul(c2);
  }
}

void AgentOcp::followerInputJacobian(Work& wk, const VecX<double>& x, const VecT<double>& u,
                                     const VecT<double>& u_prev, int k) {
  const int nv = fin_cols_;
  VecX<ADC> xa(nx_);
  VecT<ADC> ua(m_), upa(m_);
  auto seed = [](ADC& a, double v, int dir, int first) {
    a.value() = v;
    a.derivatives().setZero();
    if (dir - first >= 0 && dir - first < kChunk) a.derivatives()(dir - first) = 1.0;
  };
  for (int first = 0; first < nv; first += kChunk) {
    for (int i = 0; i < nx_; ++i) seed(xa(i), x(i), i, first);
    for (int i = 0; i < m_; ++i) {
      seed(ua(i), u(i), nx_ + i, first);
      seed(upa(i), u_prev(i), fin_rates_ ? nx_ + m_ + i : -kChunk - 1, first);
    }
    followerInputs<ADC>(wk, k, xa, ua, upa, wk.fin_ad);
    if (first == 0)
      for (int p = 0; p < n_fin_; ++p) wk.fin_val(p) = wk.fin_ad(p).value();
    const int count = std::min(kChunk, nv - first);
    for (int p = 0; p < n_fin_; ++p)
      for (int j = 0; j < count; ++j) wk.fin_jac(p, first + j) = wk.fin_ad(p).derivatives()(j);
  }
}

VecT<double> AgentOcp::previousInput(const Eigen::VectorXd& w, int k) const {
  return k == 0 ? input_.u_prev : VecT<double>(w.segment(inputIndex(k - 1), m_));
}

template <class S>
void AgentOcp::torqueRows(Work& wk, const VecX<S>& x, const VecT<S>& u, const VecT<S>& u_prev,
                          Eigen::Matrix<S, Eigen::Dynamic, 1>& out) {
  RobotDataTpl<S>& rd = byScalar<S>(wk.d.robot, wk.c.robot);
  out.resize(n_trq_);
  jointInputRows(model_.robot, rd, x, u, u_prev, settings_.dt, out.data());
}

void AgentOcp::torqueJacobian(Work& wk, const VecX<double>& x, const VecT<double>& u,
                              const VecT<double>& u_prev) {
  const int nv = nx_ + 2 * m_;
  VecX<ADC> xa(nx_);
  VecT<ADC> ua(m_), upa(m_);
  auto seed = [](ADC& a, double v, int dir, int first) {
    a.value() = v;
    a.derivatives().setZero();
    if (dir - first >= 0 && dir - first < kChunk) a.derivatives()(dir - first) = 1.0;
  };
  for (int first = 0; first < nv; first += kChunk) {
    for (int i = 0; i < nx_; ++i) seed(xa(i), x(i), i, first);
    for (int i = 0; i < m_; ++i) {
      seed(ua(i), u(i), nx_ + i, first);
      seed(upa(i), u_prev(i), nx_ + m_ + i, first);
    }
    torqueRows<ADC>(wk, xa, ua, upa, wk.trq_ad);
    if (first == 0)
      for (int p = 0; p < n_trq_; ++p) wk.trq_val(p) = wk.trq_ad(p).value();
    const int count = std::min(kChunk, nv - first);
    for (int p = 0; p < n_trq_; ++p)
      for (int j = 0; j < count; ++j) wk.trq_jac(p, first + j) = wk.trq_ad(p).derivatives()(j);
  }
}

template <class S>
void AgentOcp::pathConstraints(Work& wk, const VecX<S>& x, int k,
                               Eigen::Matrix<S, Eigen::Dynamic, 1>& out, bool position_rows) {
  const int n = model_.nq();
  RobotDataTpl<S>& rd = byScalar<S>(wk.d.robot, wk.c.robot);
  out.resize(np_);
  if (!position_rows) {
    // a pass whose directions are all velocities: only the followers' arm rates and the own
    // arm speed depend on qd; every other row's derivative is zero
    out.setZero();
    if (n_rate_ > 0) {
      forwardKinematics(model_.robot, rd, x.head(n));
      computeJacobian(model_.robot, rd);
      GraspKinematicsTpl<S> gk;
      computeGraspKinematics(model_.robot, model_.object, model_.grasp, rd, x.tail(n), gk);
      followerRows(wk, k, rd, gk, out, false);
    }
    int p = n_sep_ + n_rate_ + n_qlim_ + n_fdet_ + 1;
    if (p < np_) {
      S s2 = S(0);
      for (int a : model_.robot.arm_joints) s2 += x(n + a) * x(n + a);
      out(p++) = s2;
    }
    return;
  }
  forwardKinematics(model_.robot, rd, x.head(n));
  computeJacobian(model_.robot, rd);
  std::array<WorldEllipsoid<S>, kMaxVolumes> vols;
  const int nvol = agentVolumes(model_.robot, rd, vols);
  int p = 0;
  // row p's maximizer of F: computed by the first pass at these values, reused by later passes
  auto sep = [&](const WorldEllipsoid<S>& a, const WorldEllipsoid<S>& b) {
    double& lam = wk.sep_lambda[static_cast<std::size_t>(p)];
    if (!wk.reuse_lambda) lam = -1.0;
    return ellipsoidSeparation<S>(a, b, lam);
  };
  for (int v = 0; v < nvol; ++v)
    for (const Ellipsoid& o : input_.obstacles) {
      out(p) = sep(vols[static_cast<std::size_t>(v)], toWorld<S>(o));
      ++p;
    }
  const Vec3<S> p_O = rd.p_E + rd.R_E * model_.grasp.p_EO.template cast<S>();
  const Mat3<S> R_O = rd.R_E * model_.grasp.R_EO.template cast<S>();
  // a volume given in the object frame, at the planned object pose of this node
  auto carried = [&](const WorldEllipsoid<double>& a) {
    WorldEllipsoid<S> aw;
    aw.c = p_O + R_O * a.c.template cast<S>();
    aw.Sigma = R_O * a.Sigma.template cast<S>() * R_O.transpose();
    return aw;
  };
  if (settings_.role == AgentRole::kLeader) {
    const WorldEllipsoid<S> ov = objectVolume<S>(model_.object, p_O, R_O);
    for (const Ellipsoid& o : input_.obstacles) {
      out(p) = sep(ov, toWorld<S>(o));
      ++p;
    }
    if (exact_followers_ && settings_.num_attached_volumes > 0) {
      p = exactFollowerVolumeRows(wk, k, rd, p_O, R_O, out, p);
    } else {
      for (const WorldEllipsoid<double>& a : input_.attached) {
        const WorldEllipsoid<S> aw = carried(a);
        for (const Ellipsoid& o : input_.obstacles) {
          out(p) = sep(aw, toWorld<S>(o));
          ++p;
        }
      }
    }
  }
  const std::vector<WorldEllipsoid<double>>& others = input_.others[static_cast<std::size_t>(k)];
  for (int v = 0; v < nvol; ++v)
    for (const WorldEllipsoid<double>& e : others) {
      WorldEllipsoid<S> es;
      es.c = e.c.template cast<S>();
      es.Sigma = e.Sigma.template cast<S>();
      out(p) = sep(vols[static_cast<std::size_t>(v)], es);
      ++p;
    }
  for (int v = 0; v < nvol; ++v)
    for (const WorldEllipsoid<double>& e : input_.carried_others) {
      out(p) = sep(vols[static_cast<std::size_t>(v)], carried(e));
      ++p;
    }
  if (n_rate_ > 0 || n_qlim_ > 0 || n_fdet_ > 0) {
    GraspKinematicsTpl<S> gk;
    computeGraspKinematics(model_.robot, model_.object, model_.grasp, rd, x.tail(n), gk);
    p = followerRows(wk, k, rd, gk, out, true);
  }
  out(p++) = manipulabilityDeterminant(rd);
  if (p < np_) {
    S s2 = S(0);
    for (int a : model_.robot.arm_joints) s2 += x(n + a) * x(n + a);
    out(p++) = s2;
  }
}

const Eigen::MatrixXd& AgentOcp::nodeWeight(int k, double& scale) const {
  if (settings_.role == AgentRole::kLeader) {
    scale = k == N_ ? 1.0 : settings_.dt;
    return k == N_ ? P_ : Q_;
  }
  scale = k == 0 ? 0.0 : 1.0;  // x_0 is fixed: no tracking term
  return T_;
}

void AgentOcp::setTerminalWeight(const Eigen::MatrixXd& P) {
  if (P.rows() != 2 * m_ || P.cols() != 2 * m_ || !P.allFinite())
    throw std::invalid_argument("ocp: terminal weight must be a finite 2m x 2m matrix");
  P_ = 0.5 * (P + P.transpose());
}

Eigen::MatrixXd discreteRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                int max_iterations) {
  Eigen::MatrixXd P = Q;
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::MatrixXd BtP = B.transpose() * P;
    const Eigen::MatrixXd K = (R + BtP * B).ldlt().solve(BtP * A);
    Eigen::MatrixXd Pn = Q + A.transpose() * P * A - A.transpose() * P * B * K;
    Pn = 0.5 * (Pn + Pn.transpose());
    const double change = (Pn - P).norm() / (1.0 + P.norm());
    P = Pn;
    if (change < 1e-12) break;
  }
  return P;
}

// n_i = m: e is a change of coordinates of x. n_i > m (a redundant robot): the LQR is posed on
// the object's error e alone (below). Throws std::invalid_argument for n_i < m, a singular
// T = de/dx, or a Riccati solution that is not finite and positive definite.
Eigen::MatrixXd lqrTerminalWeight(AgentOcp& ocp, const VecX<double>& x_goal,
                                  const VecT<double>& u_goal, int max_iterations) {
  const CoupledAgentModel& model = ocp.model();
  const int nx = model.nx();
  const int m = model.m();
  if (nx < 2 * m)
    throw std::invalid_argument(
        "lqrTerminalWeight: needs n_i >= m (a robot with fewer joints "
        "than task rows cannot move the object in every task direction)");
  Eigen::MatrixXd A, B;
  ocp.stageJacobians(x_goal, u_goal, A, B);
  // e = E(x) near the goal: T = de/dx
  auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(model);
  VecT<double> xo, vo;
  MatD dx, dv;
  objectStateDerivatives(model, *ad, x_goal, xo, vo, dx, dv);
  Eigen::MatrixXd T(2 * m, nx);
  T.topRows(m) = dx;
  T.bottomRows(m) = dv;
  // n_i = m: T is square, the e-coordinates are a change of state coordinates. n_i > m (a
  // redundant robot, e.g. a floating base with an arm): e sees only 2m of the 2n_i state
  // directions; the LQR is posed on the object's state e alone, a deviation de lifted to the
  // state change of least norm (T^+ = T^T (T T^T)^-1, no motion in the null space of T). Then
  // A_e = T A T^+, the object's error dynamics with the redundant motion held at the goal.
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(T * T.transpose());
  if (!lu.isInvertible())
    throw std::invalid_argument(
        "lqrTerminalWeight: the object's state is not a full-rank function of the agent's state "
        "at the goal (singular grasp Jacobian)");
  const Eigen::MatrixXd Ti =
      nx == 2 * m ? Eigen::MatrixXd(T.inverse()) : Eigen::MatrixXd(T.transpose() * lu.inverse());
  const Eigen::MatrixXd Ae = T * A * Ti;
  const Eigen::MatrixXd Be = T * B;
  const AgentOcpSettings& s = ocp.settings();
  const Eigen::MatrixXd Qd = s.dt * Eigen::MatrixXd(s.Q.asDiagonal());
  const Eigen::MatrixXd Rd = s.dt * Eigen::MatrixXd(s.R.asDiagonal());
  Eigen::MatrixXd P = discreteRiccati(Ae, Be, Qd, Rd, max_iterations);
  if (!P.allFinite() || Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues()(0) <= 0.0)
    throw std::invalid_argument(
        "lqrTerminalWeight: the Riccati iteration at the goal gave no finite positive definite "
        "weight (the linearized object dynamics are not stabilizable with these weights)");
  return P;
}

void AgentOcp::dynamicsJacobian(Work& wk, const VecX<double>& x, const VecT<double>& u,
                                VecX<double>& f, MatD& fx, MatD& fu) {
  // f~ and d f~/dx in ceil(nx / 8) passes of Dual<8> (one for the paper agent): of the object
  // and grasp part only, on the agent terms and their closed-form derivatives, or (the AD path)
  // of the whole of coupledDynamics; d f~/du = [0; M^ J_Oi^T] in closed form (f~ is affine in u)
  if (settings_.analytic_agent_derivatives)
    coupledDynamicsJacobianAnalytic(model_, wk.jac, x, u, f, fx, fu);
  else
    coupledDynamicsJacobian(model_, wk.dual, x, u, f, fx, fu);
}

void AgentOcp::dynamicsJacobian(const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                                MatD& fx, MatD& fu) {
  dynamicsJacobian(*work_[0], x, u, f, fx, fu);
}

void AgentOcp::stageSensitivities(Work& wk, const VecX<double>& x, const VecT<double>& u,
                                  VecX<double>& phi, MatD& A, MatD& B) {
  // RK4 and its forward sensitivities S = d x / d [x_k, u_k] through every stage of every step:
  // k_j = f~(x_j, u), K_j = f~_x(x_j) S_j + [0, f~_u(x_j)], S_j = S + c_j h K_{j-1}; the values
  // are those of integrateT
  const double h = settings_.dt / settings_.substeps;
  VecX<double> xk = x, xs, k1, k2, k3, k4;
  MatD Sx = MatD::Identity(nx_, nx_), Su = MatD::Zero(nx_, m_);
  MatD Fx, Fu, Px, Pu, K1x, K1u, K2x, K2u, K3x, K3u, K4x, K4u;
  auto point = [&](const VecX<double>& xp, const MatD& sx, const MatD& su, VecX<double>& kf,
                   MatD& kx, MatD& ku) {
    dynamicsJacobian(wk, xp, u, kf, Fx, Fu);
    kx.noalias() = Fx * sx;
    ku = Fu;
    ku.noalias() += Fx * su;
  };
  for (int s = 0; s < settings_.substeps; ++s) {
    point(xk, Sx, Su, k1, K1x, K1u);
    xs = xk + (0.5 * h) * k1;
    Px = Sx + (0.5 * h) * K1x;
    Pu = Su + (0.5 * h) * K1u;
    point(xs, Px, Pu, k2, K2x, K2u);
    xs = xk + (0.5 * h) * k2;
    Px = Sx + (0.5 * h) * K2x;
    Pu = Su + (0.5 * h) * K2u;
    point(xs, Px, Pu, k3, K3x, K3u);
    xs = xk + h * k3;
    Px = Sx + h * K3x;
    Pu = Su + h * K3u;
    point(xs, Px, Pu, k4, K4x, K4u);
    xk += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    Sx += (h / 6.0) * (K1x + 2.0 * K2x + 2.0 * K3x + K4x);
    Su += (h / 6.0) * (K1u + 2.0 * K2u + 2.0 * K3u + K4u);
  }
  phi = xk;
  A = Sx;
  B = Su;
}

void AgentOcp::stageJacobians(const VecX<double>& x, const VecT<double>& u, Eigen::MatrixXd& A,
                              Eigen::MatrixXd& B) {
  VecX<double> phi;
  MatD a, b;
  stageSensitivities(*work_[0], x, u, phi, a, b);
  A = a;
  B = b;
}

void AgentOcp::pathJacobian(Work& wk, const VecX<double>& x, int k) {
  const int n = model_.nq();
  VecX<ADC> xa(nx_);
  wk.path_jac.resize(np_, nx_);
  for (int first = 0; first < nx_; first += kChunk) {
    seedChunk(xa, x, first);
    wk.reuse_lambda = first > 0;  // the same values as the first pass
    pathConstraints<ADC>(wk, xa, k, wk.path_ad, first < n);
    if (first == 0)
      for (int p = 0; p < np_; ++p) wk.path_val(p) = wk.path_ad(p).value();
    const int count = std::min(kChunk, nx_ - first);
    for (int p = 0; p < np_; ++p)
      for (int j = 0; j < count; ++j) wk.path_jac(p, first + j) = wk.path_ad(p).derivatives()(j);
  }
  wk.reuse_lambda = false;
}

namespace {

// The columns c >= first (velocity directions) of d x_O / dx and d v_O / dx in closed form:
// x_O depends on q only, and v_O = J_iO(q) J(q) qd is linear in qd, so d x_O / d qd = 0 and
// d v_O / d qd = J_iO J, from the values of the AD pass (equal to its AD derivatives up to the
// order of summation).
template <class GK, class RD>
void objectVelocityColumns(const GK& gk, const RD& r, int first, MatD& dx, MatD& dv) {
  const int m = static_cast<int>(gk.v_O.size());
  const int n = static_cast<int>(r.J.cols());
  for (int c = first; c < 2 * n; ++c) {
    const int j = c - n;
    for (int i = 0; i < m; ++i) {
      double v = 0.0;
      for (int k = 0; k < m; ++k) v += gk.J_iO(i, k).value() * r.J(k, j).value();
      dx(i, c) = 0.0;
      dv(i, c) = v;
    }
  }
}

}  // namespace

void AgentOcp::objectState(Work& wk, const VecX<double>& x, VecT<double>& xo, VecT<double>& vo,
                           MatD* dx, MatD* dv) {
  const int n = model_.nq();
  if (dx == nullptr || dv == nullptr) {
    RobotData& r = wk.d.robot;
    forwardKinematics(model_.robot, r, x.head(n));
    computeJacobian(model_.robot, r);
    computeGraspKinematics(model_.robot, model_.object, model_.grasp, r, x.tail(n), wk.d.grasp);
    xo = wk.d.grasp.x_O;
    vo = wk.d.grasp.v_O;
    return;
  }
  RobotDataTpl<ADC>& r = wk.c.robot;
  GraspKinematicsTpl<ADC>& gk = wk.c.grasp;
  VecX<ADC> xa(nx_);
  dx->resize(m_, nx_);
  dv->resize(m_, nx_);
  // AD passes over the directions of q only (and the qd directions sharing their last pass)
  const int covered = std::min(nx_, (n + kChunk - 1) / kChunk * kChunk);
  for (int first = 0; first < covered; first += kChunk) {
    seedChunk(xa, x, first);
    forwardKinematics(model_.robot, r, xa.head(n));
    computeJacobian(model_.robot, r);
    computeGraspKinematics(model_.robot, model_.object, model_.grasp, r, xa.tail(n), gk);
    const int count = std::min(kChunk, nx_ - first);
    for (int i = 0; i < m_; ++i)
      for (int j = 0; j < count; ++j) {
        (*dx)(i, first + j) = gk.x_O(i).derivatives()(j);
        (*dv)(i, first + j) = gk.v_O(i).derivatives()(j);
      }
  }
  objectVelocityColumns(gk, r, covered, *dx, *dv);
  xo.resize(m_);
  vo.resize(m_);
  for (int i = 0; i < m_; ++i) {
    xo(i) = gk.x_O(i).value();
    vo(i) = gk.v_O(i).value();
  }
}

void AgentOcp::updateInputReference() {
  input_.u_ref = VecT<double>::Zero(m_);
  if (!settings_.gravity_compensated_cost) return;
  const int n = model_.nq();
  computeCoupledTerms(model_, *d_, input_.x0.head(n), VecJ<double>::Zero(n));
  input_.u_ref = gravityCompensatingInput(*d_);
}

VecE<double> AgentOcp::errorOf(const VecX<double>& x) {
  const int n = model_.nq();
  computeCoupledTerms(model_, *d_, x.head(n), x.tail(n));
  VecE<double> e(2 * m_);
  e.head(m_) = objectTaskError(model_.object.task, d_->grasp.x_O, input_.x_des);
  e.tail(m_) = d_->grasp.v_O;
  return e;
}

double AgentOcp::stageCost(Work& wk, int k, const VecX<double>& x, const VecT<double>* u,
                           VecX<double>* gx, VecT<double>* gu, MatD* hx) {
  VecT<double> xo, vo;
  MatD dx, dv;
  const bool derivatives = gx != nullptr || hx != nullptr;
  objectState(wk, x, xo, vo, derivatives ? &dx : nullptr, derivatives ? &dv : nullptr);
  const bool leader = settings_.role == AgentRole::kLeader;
  const VecT<double>& ref_x = leader ? input_.x_des : input_.ref_x_O[static_cast<std::size_t>(k)];
  VecE<double> e(2 * m_);
  e.head(m_) = objectTaskError(model_.object.task, xo, ref_x);
  e.tail(m_) = leader ? vo : VecT<double>(vo - input_.ref_v_O[static_cast<std::size_t>(k)]);
  double w_state = 1.0;
  const Eigen::MatrixXd& W = nodeWeight(k, w_state);
  const VecE<double> We_half = W * e;
  double c = w_state * e.dot(We_half);
  if (gx != nullptr) {
    const VecE<double> We = 2.0 * w_state * We_half;
    gx->resize(nx_);
    *gx = dx.transpose() * We.head(m_) + dv.transpose() * We.tail(m_);
  }
  if (hx != nullptr) {
    // Gauss-Newton: 2 w J_e^T W J_e, J_e = [dx_O; dv_O]
    MatD Je(2 * m_, nx_);
    Je.topRows(m_) = dx;
    Je.bottomRows(m_) = dv;
    *hx = (2.0 * w_state) * (Je.transpose() * W * Je);
  }
  if (u != nullptr) {
    const VecT<double> du = *u - input_.u_ref;
    c += settings_.dt * du.dot(settings_.R.cwiseProduct(du));
    if (gu != nullptr) *gu = 2.0 * settings_.dt * settings_.R.cwiseProduct(du);
  }
  return c;
}

double AgentOcp::nodeCost(Work& wk, int k, const Eigen::VectorXd& w) {
  const VecX<double> x = w.segment(stateIndex(k), nx_);
  if (k == N_) return stageCost(wk, k, x, nullptr, nullptr, nullptr);
  const VecT<double> u = w.segment(inputIndex(k), m_);
  return stageCost(wk, k, x, &u, nullptr, nullptr);
}

double AgentOcp::objective(const Eigen::VectorXd& w) {
  double f = 0.0;
  for (int k = 0; k <= N_; ++k) f += nodeCost(*work_[0], k, w);
  if (slack_) f += settings_.terminal_penalty * w(slackIndex());
  return f;
}

void AgentOcp::objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) {
  grad.setZero(nw_);
  VecX<double> gx;
  VecT<double> gu;
  for (int k = 0; k <= N_; ++k) {
    const VecX<double> x = w.segment(stateIndex(k), nx_);
    if (k < N_) {
      const VecT<double> u = w.segment(inputIndex(k), m_);
      stageCost(*work_[0], k, x, &u, &gx, &gu);
      grad.segment(inputIndex(k), m_) = gu;
    } else {
      stageCost(*work_[0], k, x, nullptr, &gx, nullptr);
    }
    grad.segment(stateIndex(k), nx_) = gx;
  }
  if (slack_) grad(slackIndex()) = settings_.terminal_penalty;
}

void AgentOcp::checkInput() const {
  if (static_cast<int>(input_.obstacles.size()) != settings_.num_obstacles ||
      static_cast<int>(input_.others.size()) != N_ + 1 ||
      std::any_of(input_.others.begin(), input_.others.end(),
                  [&](const std::vector<WorldEllipsoid<double>>& o) {
                    return static_cast<int>(o.size() + input_.carried_others.size()) !=
                           settings_.num_other_volumes;
                  }) ||
      (settings_.role == AgentRole::kLeader &&
       (static_cast<int>(input_.attached.size()) != settings_.num_attached_volumes ||
        (!exact_followers_ && static_cast<int>(input_.follower_rate_maps.size()) != n_rate_) ||
        (n_qlim_ > 0 && !exact_followers_ &&
         input_.follower_pose_maps.size() != settings_.follower_q_lower.size()) ||
        (!input_.follower_u_prev.empty() &&
         (!fin_rates_ || input_.follower_u_prev.size() != settings_.follower_u_max.size() ||
          std::any_of(input_.follower_u_prev.begin(), input_.follower_u_prev.end(),
                      [&](const VecT<double>& u) { return u.size() != m_; }))) ||
        ((n_qlim_ > 0 || exact_followers_) &&
         input_.follower_q.size() != (exact_followers_ ? settings_.follower_models.size()
                                                       : settings_.follower_q_lower.size())))))
    throw std::invalid_argument("ocp: input does not match the problem's dimensions");
}

int AgentOcp::jacobianSize() const {
  return nx_ + N_ * nx_ * (nx_ + m_ + 1) + (rate_ ? (2 * N_ - 1) * m_ : 0) + N_ * np_ * nx_ +
         (term_ ? nx_ + (slack_ ? 1 : 0) : 0) + N_ * n_fin_ * (nx_ + m_) +
         (fin_rates_ ? (N_ - 1) * n_fin_ * m_ : 0) + n_trq_ * (N_ * (nx_ + m_) + (N_ - 1) * m_);
}

void AgentOcp::constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) {
  valuePass(w, g, nullptr);
}

void AgentOcp::evaluate(const Eigen::VectorXd& w, double& f, Eigen::VectorXd& g) {
  valuePass(w, g, &f);
}

void AgentOcp::valuePass(const Eigen::VectorXd& w, Eigen::VectorXd& g, double* f) {
  checkInput();
  // the stages' integrations, the nodes' path rows and (with f) the nodes' stage costs as
  // independent tasks (as evaluatePasses)
  Eval& ev = *eval_;
  const int fin0 = 2 * N_ + (f != nullptr ? N_ + 1 : 0);  // then the followers' input rows
  const int trq0 = fin0 + (n_fin_ > 0 ? N_ : 0);          // then the joint input rows
  auto task = [&](int t, int thread) {
    Work& wk = *work_[static_cast<std::size_t>(thread)];
    if (t < N_) {
      ev.phi[static_cast<std::size_t>(t)] =
          integrateT<double>(w.segment(stateIndex(t), nx_), w.segment(inputIndex(t), m_), wk.d);
    } else if (t < 2 * N_) {
      const int k = t - N_ + 1;
      pathConstraints<double>(wk, w.segment(stateIndex(k), nx_), k, wk.path_double);
      ev.path_val[static_cast<std::size_t>(k - 1)] = wk.path_double;
    } else if (t < fin0) {
      const int k = t - 2 * N_;
      ev.cost[static_cast<std::size_t>(k)] = nodeCost(wk, k, w);
    } else if (t < trq0) {
      const int k = t - fin0;
      followerInputs<double>(wk, k, w.segment(stateIndex(k), nx_), w.segment(inputIndex(k), m_),
                             previousInput(w, k), wk.fin_double);
      ev.fin_val[static_cast<std::size_t>(k)] = wk.fin_double;
    } else {
      const int k = t - trq0;
      torqueRows<double>(wk, w.segment(stateIndex(k), nx_), w.segment(inputIndex(k), m_),
                         previousInput(w, k), wk.trq_double);
      ev.trq_val[static_cast<std::size_t>(k)] = wk.trq_double;
    }
  };
  pool_->parallelFor(trq0 + (n_trq_ > 0 ? N_ : 0), threads_, task);
  if (f != nullptr) {
    // summed in node order, as objective()
    *f = 0.0;
    for (int k = 0; k <= N_; ++k) *f += ev.cost[static_cast<std::size_t>(k)];
    if (slack_) *f += settings_.terminal_penalty * w(slackIndex());
  }
  g.resize(ng_);
  g.head(nx_) = w.segment(stateIndex(0), nx_) - input_.x0;
  for (int k = 0; k < N_; ++k)
    g.segment(row_dyn_ + k * nx_, nx_) =
        ev.phi[static_cast<std::size_t>(k)] - w.segment(stateIndex(k + 1), nx_);
  if (rate_) {
    for (int k = 0; k < N_; ++k) {
      const VecT<double> prev =
          k == 0 ? input_.u_prev : VecT<double>(w.segment(inputIndex(k - 1), m_));
      g.segment(row_rate_ + k * m_, m_) = w.segment(inputIndex(k), m_) - prev;
    }
  }
  for (int k = 1; k <= N_; ++k)
    g.segment(pathRow(k), np_) = ev.path_val[static_cast<std::size_t>(k - 1)];
  if (term_) {
    const VecE<double> e = errorOf(w.segment(stateIndex(N_), nx_));
    g(row_term_) = e.dot(P_ * e) - (slack_ ? w(slackIndex()) : 0.0);
  }
  for (int k = 0; k < N_; ++k)
    g.segment(row_fin_ + k * n_fin_, n_fin_) = ev.fin_val[static_cast<std::size_t>(k)];
  for (int k = 0; k < N_; ++k)
    g.segment(row_trq_ + k * n_trq_, n_trq_) = ev.trq_val[static_cast<std::size_t>(k)];
}

void AgentOcp::evaluatePasses(const Eigen::VectorXd& w, bool with_cost) {
  checkInput();
  finishPrefetch();
  Eval& ev = *eval_;
  std::atomic<int> hits{0};
  const int fin0 = 2 * N_ + (with_cost ? N_ + 1 : 0);  // then the followers' input rows
  const int trq0 = fin0 + (n_fin_ > 0 ? N_ : 0);       // then the joint input rows
  auto task = [&](int t, int thread) {
    Work& wk = *work_[static_cast<std::size_t>(thread)];
    if (t < N_) {
      const auto k = static_cast<std::size_t>(t);
      const VecX<double> x = w.segment(stateIndex(t), nx_);
      const VecT<double> u = w.segment(inputIndex(t), m_);
      if (prefetched(t, x, u, ev.phi[k], ev.A[k], ev.B[k]))
        hits.fetch_add(1, std::memory_order_relaxed);
      else
        stageSensitivities(wk, x, u, ev.phi[k], ev.A[k], ev.B[k]);
    } else if (t < 2 * N_) {
      const int k = t - N_ + 1;
      pathJacobian(wk, w.segment(stateIndex(k), nx_), k);
      ev.path_val[static_cast<std::size_t>(k - 1)] = wk.path_val;
      ev.path_jac[static_cast<std::size_t>(k - 1)] = wk.path_jac;
    } else if (t >= trq0) {
      const int k = t - trq0;
      const auto uk = static_cast<std::size_t>(k);
      torqueJacobian(wk, w.segment(stateIndex(k), nx_), w.segment(inputIndex(k), m_),
                     previousInput(w, k));
      ev.trq_val[uk] = wk.trq_val;
      ev.trq_jac[uk] = wk.trq_jac;
    } else if (t >= fin0) {
      const int k = t - fin0;
      const auto uk = static_cast<std::size_t>(k);
      followerInputJacobian(wk, w.segment(stateIndex(k), nx_), w.segment(inputIndex(k), m_),
                            previousInput(w, k), k);
      ev.fin_val[uk] = wk.fin_val;
      ev.fin_jac[uk] = wk.fin_jac;
    } else {
      const int k = t - 2 * N_;
      const auto uk = static_cast<std::size_t>(k);
      const VecX<double> x = w.segment(stateIndex(k), nx_);
      if (k < N_) {
        const VecT<double> u = w.segment(inputIndex(k), m_);
        ev.cost[uk] = stageCost(wk, k, x, &u, &ev.gx[uk], &ev.gu[uk], &ev.H[uk]);
      } else {
        ev.cost[uk] = stageCost(wk, k, x, nullptr, &ev.gx[uk], nullptr, &ev.H[uk]);
      }
    }
  };
  pool_->parallelFor(trq0 + (n_trq_ > 0 ? N_ : 0), threads_, task);
  prefetch_->hits += hits.load();
}

void AgentOcp::assembleRows(const Eigen::VectorXd& w, Eigen::VectorXd* g, Eigen::VectorXd* jac) {
  const Eval& ev = *eval_;
  if (g != nullptr) {
    g->resize(ng_);
    g->head(nx_) = w.segment(stateIndex(0), nx_) - input_.x0;
  }
  int idx = 0;
  if (jac != nullptr) {
    jac->resize(jacobianSize());
    for (int i = 0; i < nx_; ++i) (*jac)(idx++) = 1.0;
  }
  for (int k = 0; k < N_; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (g != nullptr)
      g->segment(row_dyn_ + k * nx_, nx_) = ev.phi[uk] - w.segment(stateIndex(k + 1), nx_);
    if (jac != nullptr)
      for (int i = 0; i < nx_; ++i) {
        for (int c = 0; c < nx_; ++c) (*jac)(idx++) = ev.A[uk](i, c);
        for (int c = 0; c < m_; ++c) (*jac)(idx++) = ev.B[uk](i, c);
        (*jac)(idx++) = -1.0;
      }
  }
  if (rate_)
    for (int k = 0; k < N_; ++k) {
      if (g != nullptr) {
        const VecT<double> prev =
            k == 0 ? input_.u_prev : VecT<double>(w.segment(inputIndex(k - 1), m_));
        g->segment(row_rate_ + k * m_, m_) = w.segment(inputIndex(k), m_) - prev;
      }
      if (jac != nullptr)
        for (int i = 0; i < m_; ++i) {
          (*jac)(idx++) = 1.0;
          if (k > 0) (*jac)(idx++) = -1.0;
        }
    }
  for (int k = 1; k <= N_; ++k) {
    const auto uk = static_cast<std::size_t>(k - 1);
    if (g != nullptr) g->segment(pathRow(k), np_) = ev.path_val[uk];
    if (jac != nullptr)
      for (int p = 0; p < np_; ++p)
        for (int c = 0; c < nx_; ++c) (*jac)(idx++) = ev.path_jac[uk](p, c);
  }
  if (term_) {
    VecT<double> xo, vo;
    MatD dx, dv;
    const VecX<double> xN = w.segment(stateIndex(N_), nx_);
    objectState(*work_[0], xN, xo, vo, &dx, &dv);
    VecE<double> e(2 * m_);
    e.head(m_) = objectTaskError(model_.object.task, xo, input_.x_des);
    e.tail(m_) = vo;
    if (g != nullptr) (*g)(row_term_) = e.dot(P_ * e) - (slack_ ? w(slackIndex()) : 0.0);
    if (jac != nullptr) {
      const VecE<double> Pe = 2.0 * P_ * e;
      const VecX<double> grad = dx.transpose() * Pe.head(m_) + dv.transpose() * Pe.tail(m_);
      for (int c = 0; c < nx_; ++c) (*jac)(idx++) = grad(c);
      if (slack_) (*jac)(idx++) = -1.0;
    }
  }
  for (int k = 0; k < N_; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (g != nullptr) g->segment(row_fin_ + k * n_fin_, n_fin_) = ev.fin_val[uk];
    if (jac != nullptr)
      for (int p = 0; p < n_fin_; ++p)  // [x_k, u_k] then u_{k-1} (rate rows, k > 0)
        for (int c = 0; c < nx_ + m_ + (fin_rates_ && k > 0 ? m_ : 0); ++c)
          (*jac)(idx++) = ev.fin_jac[uk](p, c);
  }
  for (int k = 0; k < N_; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (g != nullptr) g->segment(row_trq_ + k * n_trq_, n_trq_) = ev.trq_val[uk];
    if (jac != nullptr)
      for (int p = 0; p < n_trq_; ++p)  // [x_k, u_k] then u_{k-1} (k > 0), as the structure
        for (int c = 0; c < nx_ + m_ + (k > 0 ? m_ : 0); ++c) (*jac)(idx++) = ev.trq_jac[uk](p, c);
  }
}

void AgentOcp::evaluateRows(const Eigen::VectorXd& w, Eigen::VectorXd* g, Eigen::VectorXd* jac) {
  evaluatePasses(w, false);
  assembleRows(w, g, jac);
}

void AgentOcp::jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) {
  evaluateRows(w, nullptr, &values);
}

bool AgentOcp::hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows.clear();
  cols.clear();
  for (int k = 0; k <= N_; ++k) {
    for (int r = 0; r < nx_; ++r)
      for (int c = 0; c <= r; ++c) {
        rows.push_back(stateIndex(k) + r);
        cols.push_back(stateIndex(k) + c);
      }
    if (k < N_)
      for (int r = 0; r < m_; ++r) {
        rows.push_back(inputIndex(k) + r);
        cols.push_back(inputIndex(k) + r);
      }
  }
  return true;
}

void AgentOcp::addRecoveryCurvature(const Eigen::VectorXd& lambda, Eigen::VectorXd& hess) const {
  if (!recovery_ || !has_arm_ || lambda.size() != ng_) return;
  const int n = model_.nq();
  const int block = nx_ * (nx_ + 1) / 2 + m_;  // a node's lower triangle and its input diagonal
  for (int k = 1; k <= N_; ++k) {
    const double lam = lambda(pathRow(k) + np_ - 1);  // the arm-speed row sum alpha_dot^2
    if (!(lam > 0.0)) continue;
    for (int a : model_.robot.arm_joints) {
      const int r = n + a;  // its Hessian 2 I on the arm speeds, in the lower triangle's (r, r)
      hess(k * block + r * (r + 1) / 2 + r) += 2.0 * lam;
    }
  }
}

void AgentOcp::linearization(const Eigen::VectorXd& w, double objective_factor,
                             const Eigen::VectorXd& lambda, double& f, Eigen::VectorXd& grad,
                             Eigen::VectorXd& g, Eigen::VectorXd& jac, Eigen::VectorXd& hess) {
  evaluatePasses(w, true);
  assembleRows(w, &g, &jac);
  const Eval& ev = *eval_;
  f = 0.0;
  grad.setZero(nw_);
  hess.resize((N_ + 1) * nx_ * (nx_ + 1) / 2 + N_ * m_);
  int idx = 0;
  for (int k = 0; k <= N_; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    f += ev.cost[uk];
    if (k < N_) grad.segment(inputIndex(k), m_) = ev.gu[uk];
    grad.segment(stateIndex(k), nx_) = ev.gx[uk];
    for (int r = 0; r < nx_; ++r)
      for (int c = 0; c <= r; ++c) hess(idx++) = objective_factor * ev.H[uk](r, c);
    if (k < N_)
      for (int r = 0; r < m_; ++r)
        hess(idx++) = 2.0 * settings_.dt * objective_factor * settings_.R(r);
  }
  if (slack_) {
    f += settings_.terminal_penalty * w(slackIndex());
    grad(slackIndex()) = settings_.terminal_penalty;
  }
  addRecoveryCurvature(lambda, hess);
}

void AgentOcp::hessianValues(const Eigen::VectorXd& w, double objective_factor,
                             const Eigen::VectorXd& lambda, Eigen::VectorXd& values) {
  values.resize((N_ + 1) * nx_ * (nx_ + 1) / 2 + N_ * m_);
  int idx = 0;
  MatD H;
  for (int k = 0; k <= N_; ++k) {
    stageCost(*work_[0], k, VecX<double>(w.segment(stateIndex(k), nx_)), nullptr, nullptr, nullptr,
              &H);
    for (int r = 0; r < nx_; ++r)
      for (int c = 0; c <= r; ++c) values(idx++) = objective_factor * H(r, c);
    if (k < N_)
      for (int r = 0; r < m_; ++r)
        values(idx++) = 2.0 * settings_.dt * objective_factor * settings_.R(r);
  }
  addRecoveryCurvature(lambda, values);
}

bool AgentOcp::stageTransition(int k, const Eigen::VectorXd& w, Eigen::VectorXd& phi) {
  if (k < 0 || k >= N_) return false;
  phi = integrate(w.segment(stateIndex(k), nx_), w.segment(inputIndex(k), m_));
  return true;
}

// the cost's scale the penalties are relative to: max(1, largest diagonal weight of Q or
// track_weight, R)
double AgentOcp::penaltyScale() const {
  double scale = 1.0;
  const Eigen::VectorXd& W =
      settings_.role == AgentRole::kLeader ? settings_.Q : settings_.track_weight;
  if (W.size() > 0) scale = std::max(scale, W.maxCoeff());
  if (settings_.R.size() > 0) scale = std::max(scale, settings_.R.maxCoeff());
  return scale;
}

double AgentOcp::recoveryPenalty() const {
  return settings_.recovery_penalty * penaltyScale();
}

double AgentOcp::followerInputPenalty() const {
  return settings_.follower_input_penalty * penaltyScale();
}

void AgentOcp::setRecovery(bool on) {
  recovery_ = on;
  if (!on) return;
  // the constraints the state is outside of: violated at the measured x_0, each against its
  // tightened bound of node 1. (Flagging also those violated at Phi(x_0, u_prev), one stage
  // ahead under the previous input, softened the arm speed after a first recovery's hard
  // braking input and let the next plan trade it for clearance: the plant breached it.)
  soft_path_.assign(static_cast<std::size_t>(np_), true);
  soft_state_.assign(static_cast<std::size_t>(nx_), true);
  try {
    checkInput();
  } catch (const std::invalid_argument&) {
    return;  // nothing to evaluate (the solve will report the input): every one soft
  }
  Eigen::VectorXd wl, wh, gl, gh;
  bounds(wl, wh, gl, gh);
  soft_path_.assign(static_cast<std::size_t>(np_), false);
  soft_state_.assign(static_cast<std::size_t>(nx_), false);
  const double tol = 1e-9;
  bool any = false;
  const VecX<double>& x = input_.x0;
  Work& wk = *work_[0];
  pathConstraints<double>(wk, x, 0, wk.path_double);
  for (int p = 0; p < np_; ++p) {
    const int r = pathRow(1) + p;
    const double v = wk.path_double(p);
    if (!(v >= gl(r) - tol && v <= gh(r) + tol))
      soft_path_[static_cast<std::size_t>(p)] = any = true;
  }
  for (int i = 0; i < nx_; ++i) {
    const int v = stateIndex(1) + i;
    if (!(x(i) >= wl(v) - tol && x(i) <= wh(v) + tol))
      soft_state_[static_cast<std::size_t>(i)] = any = true;
  }
  if (!any) {  // outside by the plan's nodes only: every state constraint soft
    soft_path_.assign(static_cast<std::size_t>(np_), true);
    soft_state_.assign(static_cast<std::size_t>(nx_), true);
  }
}

bool AgentOcp::softPenalties(Eigen::VectorXd& rho_g, Eigen::VectorXd& rho_w) const {
  const bool soft_fin = settings_.soft_follower_inputs && n_fin_ > 0;
  if (!recovery_ && !soft_fin) return false;
  rho_g.setZero(ng_);
  rho_w.setZero(nw_);
  if (!recovery_) {  // the followers' input rows alone (soft_follower_inputs)
    const double rho_fin = followerInputPenalty();
    for (int r = row_fin_; r < row_fin_ + N_ * n_fin_; ++r) rho_g(r) = rho_fin;
    return true;
  }
  const double rho = recoveryPenalty();
  for (int k = 1; k <= N_; ++k) {
    for (int p = 0; p < np_; ++p)
      if (soft_path_[static_cast<std::size_t>(p)]) rho_g(pathRow(k) + p) = rho;
    for (int i = 0; i < nx_; ++i)  // joint positions and speeds
      if (soft_state_[static_cast<std::size_t>(i)]) rho_w(stateIndex(k) + i) = rho;
  }
  // the followers' input rows say whether the followers can follow the plan, not a bound of
  // any robot (each follower bounds its own input): soft in recovery mode at every stage
  for (int r = row_fin_; r < row_fin_ + N_ * n_fin_; ++r) rho_g(r) = rho;
  // the joint input rows: the state moved since the last input, and J(q)^T u_prev may be past
  // the bound at the measured q, which no u_0 within the rate bounds can undo: soft in recovery
  // mode (the hard solution whenever one exists: an exact penalty; a breach on the plant is
  // reported)
  for (int r = row_trq_; r < row_trq_ + N_ * n_trq_; ++r) rho_g(r) = rho;
  return true;
}

bool AgentOcp::ocpLayout(OcpLayout& l) const {
  l = interleavedLayout(N_, nx_, m_, slack_ ? 1 : 0, row_dyn_);
  return true;
}

Eigen::VectorXd AgentOcp::initialGuess() const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(nw_);
  for (int k = 0; k <= N_; ++k) w.segment(stateIndex(k), nx_) = input_.x0;
  return w;
}

}  // namespace cotrans
