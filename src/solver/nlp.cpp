#include "cotrans/solver/nlp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cotrans {

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved:
      return "solved";
    case SolveStatus::kAcceptable:
      return "acceptable";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kError:
      return "error";
  }
  return "unknown";
}

std::optional<SolveStatus> solveStatusFromString(std::string_view text) {
  for (SolveStatus s : {SolveStatus::kSolved, SolveStatus::kAcceptable, SolveStatus::kInfeasible,
                        SolveStatus::kMaxIterations, SolveStatus::kError})
    if (text == toString(s)) return s;
  return std::nullopt;
}

void splitViolation(const Eigen::VectorXd& w, const Eigen::VectorXd& g, const Eigen::VectorXd& w_lo,
                    const Eigen::VectorXd& w_hi, const Eigen::VectorXd& g_lo,
                    const Eigen::VectorXd& g_hi, const Eigen::VectorXd& rho_g,
                    const Eigen::VectorXd& rho_w, double& hard, double& soft) {
  hard = soft = 0.0;
  const bool sw = rho_w.size() == w.size(), sg = rho_g.size() == g.size();
  for (Eigen::Index v = 0; v < w.size(); ++v) {
    const double d = std::max({0.0, w_lo(v) - w(v), w(v) - w_hi(v)});
    double& into = sw && rho_w(v) > 0.0 ? soft : hard;
    into = std::max(into, std::isnan(w(v)) ? std::numeric_limits<double>::infinity() : d);
  }
  for (Eigen::Index r = 0; r < g.size(); ++r) {
    const double d = std::max({0.0, g_lo(r) - g(r), g(r) - g_hi(r)});
    double& into = sg && rho_g(r) > 0.0 ? soft : hard;
    into = std::max(into, std::isnan(g(r)) ? std::numeric_limits<double>::infinity() : d);
  }
}

ElasticNlp::ElasticNlp(Nlp& base) : base_(base) {
  n_ = base.numVariables();
  m_ = base.numConstraints();
  if (!base.softPenalties(rho_g_, rho_w_)) {
    rho_g_.setZero(m_);
    rho_w_.setZero(n_);
  }
  if (rho_g_.size() != m_ || rho_w_.size() != n_)
    throw std::invalid_argument("elastic nlp: softPenalties returned vectors of the wrong size");
  Eigen::VectorXd wl, wh, gl, gh;
  base.bounds(wl, wh, gl, gh);
  for (int r = 0; r < m_; ++r) {
    if (!(rho_g_(r) >= 0.0) || !std::isfinite(rho_g_(r)))
      throw std::invalid_argument("elastic nlp: penalties must be finite and non-negative");
    if (rho_g_(r) > 0.0 && (std::isfinite(gl(r)) || std::isfinite(gh(r)))) soft_rows_.push_back(r);
  }
  for (int v = 0; v < n_; ++v) {
    if (!(rho_w_(v) >= 0.0) || !std::isfinite(rho_w_(v)))
      throw std::invalid_argument("elastic nlp: penalties must be finite and non-negative");
    if (rho_w_(v) > 0.0 && (std::isfinite(wl(v)) || std::isfinite(wh(v)))) soft_vars_.push_back(v);
  }
  base.jacobianStructure(brows_, bcols_);
  w_.setZero(n_);
}

void ElasticNlp::baseOf(const Eigen::VectorXd& w) {
  w_ = w.head(n_);
}

void ElasticNlp::bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
                        Eigen::VectorXd& g_hi) const {
  Eigen::VectorXd wl, wh, gl, gh;
  base_.bounds(wl, wh, gl, gh);
  const int nv = numVariables(), nc = numConstraints();
  w_lo.resize(nv);
  w_hi.resize(nv);
  g_lo.resize(nc);
  g_hi.resize(nc);
  w_lo.head(n_) = wl;
  w_hi.head(n_) = wh;
  w_lo.tail(nv - n_).setZero();
  w_hi.tail(nv - n_).setConstant(std::numeric_limits<double>::infinity());
  g_lo.head(m_) = gl;
  g_hi.head(m_) = gh;
  for (std::size_t i = 0; i < soft_vars_.size(); ++i) {
    const int v = soft_vars_[i];
    g_lo(m_ + static_cast<int>(i)) = wl(v);
    g_hi(m_ + static_cast<int>(i)) = wh(v);
    w_lo(v) = -std::numeric_limits<double>::infinity();
    w_hi(v) = std::numeric_limits<double>::infinity();
  }
}

// elastic columns: soft row i (of soft_rows_) has p at n_ + 2 i, n at n_ + 2 i + 1; soft bound j
// (of soft_vars_) at n_ + 2 (|soft rows| + j) and + 1
void ElasticNlp::jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows = brows_;
  cols = bcols_;
  const int nr = static_cast<int>(soft_rows_.size());
  for (int i = 0; i < nr; ++i) {
    const int r = soft_rows_[static_cast<std::size_t>(i)];
    rows.push_back(r), cols.push_back(n_ + 2 * i);
    rows.push_back(r), cols.push_back(n_ + 2 * i + 1);
  }
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    const int r = m_ + static_cast<int>(j), c = n_ + 2 * (nr + static_cast<int>(j));
    rows.push_back(r), cols.push_back(soft_vars_[j]);
    rows.push_back(r), cols.push_back(c);
    rows.push_back(r), cols.push_back(c + 1);
  }
}

double ElasticNlp::objective(const Eigen::VectorXd& w) {
  baseOf(w);
  double f = base_.objective(w_);
  const int nr = static_cast<int>(soft_rows_.size());
  for (int i = 0; i < nr; ++i)
    f += rho_g_(soft_rows_[static_cast<std::size_t>(i)]) * (w(n_ + 2 * i) + w(n_ + 2 * i + 1));
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    const int c = n_ + 2 * (nr + static_cast<int>(j));
    f += rho_w_(soft_vars_[j]) * (w(c) + w(c + 1));
  }
  return f;
}

void ElasticNlp::objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) {
  baseOf(w);
  Eigen::VectorXd gb;
  base_.objectiveGradient(w_, gb);
  grad.resize(numVariables());
  grad.head(n_) = gb;
  const int nr = static_cast<int>(soft_rows_.size());
  for (int i = 0; i < nr; ++i)
    grad(n_ + 2 * i) = grad(n_ + 2 * i + 1) = rho_g_(soft_rows_[static_cast<std::size_t>(i)]);
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    const int c = n_ + 2 * (nr + static_cast<int>(j));
    grad(c) = grad(c + 1) = rho_w_(soft_vars_[j]);
  }
}

void ElasticNlp::constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) {
  baseOf(w);
  base_.constraints(w_, gb_);
  g.resize(numConstraints());
  g.head(m_) = gb_;
  const int nr = static_cast<int>(soft_rows_.size());
  for (int i = 0; i < nr; ++i)
    g(soft_rows_[static_cast<std::size_t>(i)]) += -w(n_ + 2 * i) + w(n_ + 2 * i + 1);
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    const int c = n_ + 2 * (nr + static_cast<int>(j));
    g(m_ + static_cast<int>(j)) = w(soft_vars_[j]) - w(c) + w(c + 1);
  }
}

void ElasticNlp::jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) {
  baseOf(w);
  base_.jacobianValues(w_, jb_);
  const auto nb = static_cast<Eigen::Index>(brows_.size());
  values.resize(nb + 2 * static_cast<Eigen::Index>(soft_rows_.size()) +
                3 * static_cast<Eigen::Index>(soft_vars_.size()));
  values.head(nb) = jb_;
  Eigen::Index e = nb;
  for (std::size_t i = 0; i < soft_rows_.size(); ++i) {
    values(e++) = -1.0;
    values(e++) = 1.0;
  }
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    values(e++) = 1.0;
    values(e++) = -1.0;
    values(e++) = 1.0;
  }
}

bool ElasticNlp::hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const {
  return base_.hessianStructure(rows, cols);
}

void ElasticNlp::hessianValues(const Eigen::VectorXd& w, double objective_factor,
                               const Eigen::VectorXd& lambda, Eigen::VectorXd& values) {
  baseOf(w);
  const Eigen::VectorXd lam =
      lambda.size() >= m_ ? Eigen::VectorXd(lambda.head(m_)) : Eigen::VectorXd::Zero(m_);
  base_.hessianValues(w_, objective_factor, lam, values);
}

NlpPoint ElasticNlp::lift(const NlpPoint& b) {
  NlpPoint e;
  const int nv = numVariables(), nc = numConstraints();
  e.w.setZero(nv);
  e.w.head(n_) = b.w;
  Eigen::VectorXd wl, wh, gl, gh;
  base_.bounds(wl, wh, gl, gh);
  base_.constraints(b.w, gb_);
  const int nr = static_cast<int>(soft_rows_.size());
  for (int i = 0; i < nr; ++i) {
    const int r = soft_rows_[static_cast<std::size_t>(i)];
    e.w(n_ + 2 * i) = std::max(0.0, gb_(r) - gh(r));
    e.w(n_ + 2 * i + 1) = std::max(0.0, gl(r) - gb_(r));
  }
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    const int v = soft_vars_[j], c = n_ + 2 * (nr + static_cast<int>(j));
    e.w(c) = std::max(0.0, b.w(v) - wh(v));
    e.w(c + 1) = std::max(0.0, wl(v) - b.w(v));
  }
  // duals only where the base point has them: zeros would warm-start Ipopt from multipliers
  // far from any KKT point. The elastic variables' bound duals follow from their stationarity,
  // rho - lambda - z_p = 0 and rho + lambda - z_n = 0 (a row r: g_r - p + n), so a warm start
  // begins where the penalty already balances the row's multiplier; kept positive for the
  // interior point.
  const bool duals = b.lambda_g.size() == m_ && b.z_lo.size() == n_ && b.z_hi.size() == n_;
  if (!duals) return e;
  e.lambda_g.setZero(nc);
  e.z_lo.setZero(nv);
  e.z_hi.setZero(nv);
  e.lambda_g.head(m_) = b.lambda_g;
  e.z_lo.head(n_) = b.z_lo;
  e.z_hi.head(n_) = b.z_hi;
  const auto elasticDuals = [&e](int c, double rho, double lambda) {
    const double floor = 1e-3 * rho;
    e.z_lo(c) = std::max(rho - lambda, floor);
    e.z_lo(c + 1) = std::max(rho + lambda, floor);
  };
  for (int i = 0; i < nr; ++i) {
    const int r = soft_rows_[static_cast<std::size_t>(i)];
    elasticDuals(n_ + 2 * i, rho_g_(r), b.lambda_g(r));
  }
  for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
    const int v = soft_vars_[j], c = n_ + 2 * (nr + static_cast<int>(j));
    const double lambda = b.z_hi(v) - b.z_lo(v);
    e.lambda_g(m_ + static_cast<int>(j)) = lambda;
    e.z_lo(v) = e.z_hi(v) = 0.0;
    elasticDuals(c, rho_w_(v), lambda);
  }
  return e;
}

NlpPoint ElasticNlp::project(const NlpPoint& e) const {
  NlpPoint b;
  b.w = e.w.head(n_);
  if (e.lambda_g.size() == numConstraints()) b.lambda_g = e.lambda_g.head(m_);
  if (e.z_lo.size() == numVariables() && e.z_hi.size() == numVariables()) {
    b.z_lo = e.z_lo.head(n_);
    b.z_hi = e.z_hi.head(n_);
    if (b.lambda_g.size() == m_)
      for (std::size_t j = 0; j < soft_vars_.size(); ++j) {
        const double l = e.lambda_g(m_ + static_cast<int>(j));
        b.z_lo(soft_vars_[j]) = std::max(-l, 0.0);
        b.z_hi(soft_vars_[j]) = std::max(l, 0.0);
      }
  }
  return b;
}

}  // namespace cotrans
