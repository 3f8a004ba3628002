#include "cotrans/model/coupled.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cotrans {

void validateLoadShares(const std::vector<CoupledAgentModel>& agents) {
  double sum = 0.0;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const double c = agents[i].c;
    if (!(c > 0.0 && c <= 1.0))
      throw std::invalid_argument("agent '" + agents[i].robot.name +
                                  "': c: load share in (0, 1] "
                                  "expected, got " +
                                  std::to_string(c));
    sum += c;
  }
  if (std::abs(sum - 1.0) > 1e-9)
    throw std::invalid_argument("load shares c_i must sum to 1, they sum to " +
                                std::to_string(sum));
}

void coupledDynamicsDerivatives(const CoupledAgentModel& model, CoupledAgentDataTpl<AD>& ad,
                                const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                                MatD& A, MatD& Bu) {
  const int nx = model.nx();
  const int m = model.m();
  const int total = nx + m;
  VecX<AD> xa(nx);
  VecT<AD> ua(m);
  seedAD(xa, x, 0, total);
  seedAD(ua, u, nx, total);
  coupledDynamics(model, ad, xa, ua);
  MatD jac;
  unpackAD(ad.xdot, total, f, jac);
  A = jac.leftCols(nx);
  Bu = jac.rightCols(m);
}

void objectStateDerivatives(const CoupledAgentModel& model, CoupledAgentDataTpl<AD>& ad,
                            const VecX<double>& x, VecT<double>& x_O, VecT<double>& v_O, MatD& dx_O,
                            MatD& dv_O) {
  const int n = model.nq();
  const int nx = model.nx();
  VecX<AD> xa(nx);
  seedAD(xa, x, 0, nx);
  RobotDataTpl<AD>& r = ad.robot;
  forwardKinematics(model.robot, r, xa.head(n));
  computeJacobian(model.robot, r);
  computeGraspKinematics(model.robot, model.object, model.grasp, r, xa.tail(n), ad.grasp);
  unpackAD(ad.grasp.x_O, nx, x_O, dx_O);
  unpackAD(ad.grasp.v_O, nx, v_O, dv_O);
}

}  // namespace cotrans
