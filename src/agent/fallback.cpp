#include "cotrans/agent/fallback.hpp"

#include <algorithm>
#include <cmath>

namespace cotrans {

const char* toString(FallbackKind k) {
  switch (k) {
    case FallbackKind::kNone:
      return "none";
    case FallbackKind::kShiftedPlan:
      return "shifted-plan";
    case FallbackKind::kBrake:
      return "brake";
    case FallbackKind::kRecovery:
      return "recovery";
  }
  return "?";
}

Eigen::VectorXd shiftPlan(const Eigen::VectorXd& w, int horizon, int nx, int nu) {
  const int stride = nx + nu;
  Eigen::VectorXd s = w;  // u_{N-1}, x_N and any trailing variables stay
  s.head((horizon - 1) * stride) = w.segment(stride, (horizon - 1) * stride);
  s.segment((horizon - 1) * stride, nx) = w.segment(horizon * stride, nx);
  return s;
}

VecT<double> withinInputSet(VecT<double> u, const VecT<double>& u_prev,
                            const Eigen::VectorXd& u_max, double rate_step) {
  for (Eigen::Index c = 0; c < u.size(); ++c) {
    if (std::isfinite(rate_step))
      u(c) = std::clamp(u(c), u_prev(c) - rate_step, u_prev(c) + rate_step);
    if (c < u_max.size()) u(c) = std::clamp(u(c), -u_max(c), u_max(c));
  }
  return u;
}

VecT<double> brakingInput(const VecT<double>& u_g, const VecT<double>& v_O,
                          const VecT<double>& u_prev, const Eigen::VectorXd& u_max,
                          double rate_step, double brake_gain) {
  VecT<double> u = u_g - brake_gain * v_O;
  for (int c = 0; c < u.size(); ++c) {
    double v = std::clamp(u(c), -u_max(c), u_max(c));
    if (std::isfinite(rate_step)) v = std::clamp(v, u_prev(c) - rate_step, u_prev(c) + rate_step);
    // the rate clip may leave the box when u_prev was outside it (never, for our inputs)
    u(c) = std::clamp(v, -u_max(c), u_max(c));
  }
  return u;
}

VecT<double> nearestSafeInput(const Eigen::MatrixXd& C, const Eigen::VectorXd& d,
                              const VecT<double>& u_b, const VecT<double>& lo,
                              const VecT<double>& hi, int sweeps, double& violation,
                              double& brake_violation) {
  const int m = static_cast<int>(u_b.size());
  // the box as rows too: du <= hi - u_b, -du <= u_b - lo
  const int nr = static_cast<int>(C.rows()) + 2 * m;
  Eigen::MatrixXd A(nr, m);
  Eigen::VectorXd b(nr);
  A.topRows(C.rows()) = C;
  b.head(C.rows()) = d;
  for (int c = 0; c < m; ++c) {
    A.row(C.rows() + 2 * c).setZero();
    A(C.rows() + 2 * c, c) = 1.0;
    b(C.rows() + 2 * c) = hi(c) - u_b(c);
    A.row(C.rows() + 2 * c + 1).setZero();
    A(C.rows() + 2 * c + 1, c) = -1.0;
    b(C.rows() + 2 * c + 1) = u_b(c) - lo(c);
  }
  Eigen::VectorXd norm2(nr);
  for (int i = 0; i < nr; ++i) norm2(i) = A.row(i).squaredNorm();
  auto worst = [&](const Eigen::VectorXd& du) {
    double v = 0.0;
    for (int i = 0; i < static_cast<int>(C.rows()); ++i)
      if (norm2(i) > 0.0) v = std::max(v, (A.row(i).dot(du) - b(i)) / std::sqrt(norm2(i)));
    return v;
  };
  // min 1/2 |du|^2 s.t. A du <= b: du = -A^T lambda, lambda >= 0, one row at a time
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(nr), du = Eigen::VectorXd::Zero(m);
  brake_violation = worst(du);
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    double change = 0.0;
    for (int i = 0; i < nr; ++i) {
      if (!(norm2(i) > 1e-300)) continue;
      const double v = A.row(i).dot(du) - b(i);
      const double l = std::max(0.0, lambda(i) + v / norm2(i));
      const double dl = l - lambda(i);
      if (dl != 0.0) {
        du -= dl * A.row(i).transpose();
        lambda(i) = l;
        change = std::max(change, std::abs(dl) * std::sqrt(norm2(i)));
      }
    }
    if (change < 1e-12) break;
  }
  VecT<double> u = u_b + du;
  for (int c = 0; c < m; ++c) u(c) = std::clamp(u(c), lo(c), hi(c));
  violation = worst(Eigen::VectorXd(u - u_b));
  return u;
}

}  // namespace cotrans
