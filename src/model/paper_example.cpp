#include "cotrans/model/paper_example.hpp"

#include <cmath>
#include <numbers>

namespace cotrans {

PaperExample makePaperExample(bool gravity) {
  constexpr double pi = std::numbers::pi;
  const double s2 = std::sqrt(2.0);
  PaperExample ex;
  const double eps = ex.joint_eps;
  const Eigen::Vector3d g = gravity ? Eigen::Vector3d(0, 0, -9.81) : Eigen::Vector3d::Zero();

  ObjectModel obj;
  obj.name = "plate";
  obj.mass = 0.5;
  // a 1 x 1 x 0.05 m plate; its frame is R_x(pi/2) from the world at the start, so the plate's
  // thin direction is the object's y axis
  const Eigen::Vector3d size(1.0, 0.05, 1.0);
  const Eigen::Vector3d sq = size.cwiseProduct(size);
  obj.inertia =
      (obj.mass / 12.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()))
          .asDiagonal();
  obj.volume.semi_axes = Eigen::Vector3d(0.75, 0.1, 0.75);  // encloses the plate
  obj.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz, TaskComponent::kWx};
  obj.gravity = g;
  obj.validate();

  const std::array<double, 3> dx = {-0.5, 0.0, 0.5};
  const std::array<double, 3> eta = {0.0, pi, pi};
  const std::array<double, 3> c = {0.3, 0.5, 0.2};
  const double yB = -(3.0 + s2);  // -4.4142
  ex.q_start = {VecJ<double>(Eigen::Vector4d(0.5, 0.0, pi / 4, pi / 4)),
                VecJ<double>(Eigen::Vector4d(0.0, yB, -pi / 4, -pi / 4)),
                VecJ<double>(Eigen::Vector4d(-0.5, yB, -pi / 4, -pi / 4))};
  for (const VecJ<double>& q : ex.q_start) {
    VecJ<double> qg = q;
    qg(0) += 5.0;
    ex.q_goal.push_back(qg);
  }
  ex.x_O_start = VecT<double>(Eigen::Vector4d(0.0, -(1.5 + s2 / 2), 0.2 + s2 / 2, pi / 2));
  ex.x_O_goal = ex.x_O_start;
  ex.x_O_goal(0) = 5.0;

  ex.team.object = obj;
  for (int i = 0; i < 3; ++i) {
    PlanarMobileManipulatorParams p;
    if (i == 0) {  // eps < a11 < pi/2 - eps
      p.a1_lower = eps;
      p.a1_upper = pi / 2 - eps;
    } else {  // -pi/2 + eps < a_i1 < -eps (agent 3 mirrors agent 2: erratum)
      p.a1_lower = -pi / 2 + eps;
      p.a1_upper = -eps;
    }
    p.a2_lower = -pi / 2 + eps;
    p.a2_upper = pi / 2 - eps;
    RobotModel r = makePlanarMobileManipulator("agent" + std::to_string(i + 1), p);
    r.gravity = g;
    Grasp gr;
    gr.p_EO = Eigen::Vector3d(dx[static_cast<std::size_t>(i)], 0.0, 0.5);
    gr.R_EO = axisAngle<double>(Eigen::Vector3d::UnitX(), eta[static_cast<std::size_t>(i)]);
    ex.team.robots.push_back(r);
    ex.team.grasps.push_back(gr);
    CoupledAgentModel a;
    a.robot = r;
    a.object = obj;
    a.grasp = gr;
    a.c = c[static_cast<std::size_t>(i)];
    ex.agents.push_back(a);
  }
  ex.team.validate();
  validateLoadShares(ex.agents);
  ex.obstacle.center = Eigen::Vector3d(2.5, -(1.5 + s2 / 2), 1.0);
  ex.obstacle.semi_axes = Eigen::Vector3d::Constant(std::sqrt(0.2));
  return ex;
}

}  // namespace cotrans
