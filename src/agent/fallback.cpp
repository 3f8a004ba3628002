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

}  // namespace cotrans
