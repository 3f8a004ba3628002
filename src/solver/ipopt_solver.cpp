#include "cotrans/solver/ipopt_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

namespace cotrans {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class Adapter final : public Ipopt::TNLP {
 public:
  Adapter(Nlp& nlp, const NlpPoint& start, bool warm) : nlp_(nlp), start_(start), warm_(warm) {
    n_ = nlp.numVariables();
    m_ = nlp.numConstraints();
    nlp.jacobianStructure(rows_, cols_);
    has_hessian_ = nlp.hessianStructure(hrows_, hcols_);
    w_.resize(n_);
    g_.resize(m_);
    jac_.resize(static_cast<Eigen::Index>(rows_.size()));
    grad_.resize(n_);
  }
  NlpPoint result;
  double objective = 0.0;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = static_cast<Index>(rows_.size());
    nnz_h_lag = has_hessian_ ? static_cast<Index>(hrows_.size()) : 0;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    Eigen::VectorXd wl(n), wu(n), gl(m), gu(m);
    nlp_.bounds(wl, wu, gl, gu);
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::isfinite(wl(i)) ? wl(i) : -1e20;
      x_u[i] = std::isfinite(wu(i)) ? wu(i) : 1e20;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = std::isfinite(gl(i)) ? gl(i) : -1e20;
      g_u[i] = std::isfinite(gu(i)) ? gu(i) : 1e20;
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x)
      for (Index i = 0; i < n; ++i) x[i] = start_.w(i);
    if (init_z) {
      for (Index i = 0; i < n; ++i) {
        z_L[i] = start_.z_lo.size() == n ? start_.z_lo(i) : 0.0;
        z_U[i] = start_.z_hi.size() == n ? start_.z_hi(i) : 0.0;
      }
    }
    if (init_lambda)
      for (Index i = 0; i < m; ++i)
        lambda[i] = start_.lambda_g.size() == m ? start_.lambda_g(i) : 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    load(n, x);
    obj = nlp_.objective(w_);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    load(n, x);
    nlp_.objectiveGradient(w_, grad_);
    for (Index i = 0; i < n; ++i) grad[i] = grad_(i);
    return grad_.allFinite();
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    load(n, x);
    nlp_.constraints(w_, g_);
    for (Index i = 0; i < m; ++i) g[i] = g_(i);
    return g_.allFinite();
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = rows_[static_cast<std::size_t>(k)];
        jCol[k] = cols_[static_cast<std::size_t>(k)];
      }
      return true;
    }
    load(n, x);
    nlp_.jacobianValues(w_, jac_);
    for (Index k = 0; k < nele; ++k) values[k] = jac_(k);
    return jac_.allFinite();
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index nele, Index* iRow, Index* jCol, Number* values) override {
    if (!has_hessian_) return false;
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = hrows_[static_cast<std::size_t>(k)];
        jCol[k] = hcols_[static_cast<std::size_t>(k)];
      }
      return true;
    }
    load(n, x);
    Eigen::VectorXd lam = lambda != nullptr
                              ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(lambda, m))
                              : Eigen::VectorXd::Zero(m);
    nlp_.hessianValues(w_, obj_factor, lam, hess_);
    for (Index k = 0; k < nele; ++k) values[k] = hess_(k);
    return hess_.allFinite();
  }
  bool hasHessian() const { return has_hessian_; }
  void finalize_solution(Ipopt::SolverReturn st, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    objective = obj_value;
    result.w = Eigen::Map<const Eigen::VectorXd>(x, n);
    result.z_lo = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    result.z_hi = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    result.lambda_g = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

 private:
  void load(Index n, const Number* x) {
    for (Index i = 0; i < n; ++i) w_(i) = x[i];
  }
  Nlp& nlp_;
  const NlpPoint& start_;
  bool warm_;
  Index n_ = 0, m_ = 0;
  std::vector<int> rows_, cols_, hrows_, hcols_;
  bool has_hessian_ = false;
  Eigen::VectorXd w_, g_, jac_, grad_, hess_;
};

double violation(Nlp& nlp, const Eigen::VectorXd& w) {
  Eigen::VectorXd wl(nlp.numVariables()), wu(nlp.numVariables()), gl(nlp.numConstraints()),
      gu(nlp.numConstraints()), g(nlp.numConstraints());
  nlp.bounds(wl, wu, gl, gu);
  nlp.constraints(w, g);
  double v = 0.0;
  for (Eigen::Index i = 0; i < w.size(); ++i) v = std::max({v, wl(i) - w(i), w(i) - wu(i)});
  for (Eigen::Index i = 0; i < g.size(); ++i) v = std::max({v, gl(i) - g(i), g(i) - gu(i)});
  return v;
}

// the hard and the softened violation at w (Nlp::softPenalties)
void softViolation(Nlp& nlp, const Eigen::VectorXd& w, const Eigen::VectorXd& rho_g,
                   const Eigen::VectorXd& rho_w, double& hard, double& soft) {
  Eigen::VectorXd wl, wu, gl, gu, g;
  nlp.bounds(wl, wu, gl, gu);
  nlp.constraints(w, g);
  splitViolation(w, g, wl, wu, gl, gu, rho_g, rho_w, hard, soft);
}

}  // namespace

struct IpoptSolver::Impl {
  NlpSolverSettings settings;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

IpoptSolver::IpoptSolver(const NlpSolverSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *impl_->app->Options();
  o.SetIntegerValue("print_level", settings.print_level);
  o.SetStringValue("sb", "yes");  // no banner
  o.SetStringValue("hessian_approximation", "limited-memory");
  o.SetNumericValue("tol", settings.tolerance);
  o.SetNumericValue("constr_viol_tol", settings.constraint_tolerance);
  o.SetNumericValue("acceptable_tol", 1e-4);
  o.SetIntegerValue("max_iter", settings.max_iterations);
  o.SetNumericValue("max_cpu_time", settings.max_cpu_time_s);
  o.SetStringValue("mu_strategy", "adaptive");
  if (settings.warm_start) {
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", 1e-6);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
  }
  if (impl_->app->Initialize() != Ipopt::Solve_Succeeded)
    throw std::runtime_error("Ipopt: initialization failed");
}

IpoptSolver::~IpoptSolver() = default;

NlpSolveResult IpoptSolver::solve(Nlp& nlp, const NlpPoint& start) {
  // soft rows and bounds: Ipopt solves their exact-penalty form, the elastic NLP
  Eigen::VectorXd rho_g, rho_w;
  std::unique_ptr<ElasticNlp> elastic;
  NlpPoint lifted;
  Nlp* target = &nlp;
  const NlpPoint* from = &start;
  if (nlp.softPenalties(rho_g, rho_w)) {
    elastic = std::make_unique<ElasticNlp>(nlp);
    if (elastic->anySoft()) {
      lifted = elastic->lift(start);
      target = elastic.get();
      from = &lifted;
    } else {
      elastic.reset();
    }
  }
  const bool warm = impl_->settings.warm_start && from->lambda_g.size() == target->numConstraints();
  impl_->app->Options()->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
  Ipopt::SmartPtr<Adapter> adapter = new Adapter(*target, *from, warm);
  impl_->app->Options()->SetStringValue("hessian_approximation",
                                        adapter->hasHessian() ? "exact" : "limited-memory");
  const auto t0 = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus rs =
      impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(adapter)));
  NlpSolveResult r;
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.iterations =
      Ipopt::IsValid(impl_->app->Statistics()) ? impl_->app->Statistics()->IterationCount() : 0;
  r.stationarity = std::numeric_limits<double>::quiet_NaN();  // no statistics: unknown
  if (Ipopt::IsValid(impl_->app->Statistics())) {
    Ipopt::Number dual_inf = 0, constr_viol = 0, compl_ = 0, kkt = 0;
    impl_->app->Statistics()->Infeasibilities(dual_inf, constr_viol, compl_, kkt);
    r.stationarity = dual_inf;
  }
  switch (rs) {
    case Ipopt::Solve_Succeeded:
      r.status = SolveStatus::kSolved;
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      r.status = SolveStatus::kAcceptable;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      r.status = SolveStatus::kInfeasible;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      r.status = SolveStatus::kMaxIterations;
      break;
    default:
      r.status = SolveStatus::kError;
      break;
  }
  r.point = adapter->result;
  if (r.point.w.size() != target->numVariables()) r.point = *from;
  r.objective = adapter->objective;
  if (elastic) {
    r.point = elastic->project(r.point);
    r.objective = nlp.objective(r.point.w);  // the objective without the penalty terms
    softViolation(nlp, r.point.w, elastic->rowPenalties(), elastic->boundPenalties(),
                  r.hard_violation, r.soft_violation);
    r.constraint_violation = std::max(r.hard_violation, r.soft_violation);
  } else {
    r.constraint_violation = violation(nlp, r.point.w);
    r.hard_violation = r.constraint_violation;
  }
  return r;
}

}  // namespace cotrans
