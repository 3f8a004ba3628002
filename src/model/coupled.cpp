#include "cotrans/model/coupled.hpp"

namespace cotrans {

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
