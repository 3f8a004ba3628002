// Links only cotrans::cotrans_model: every agent of the paper's team (built here from
// makePlanarMobileManipulator with the paper's numbers, scenarios/paper.yaml), at its start
// configuration and at rest, sees the object at the start pose, and the input that holds it
// against gravity is finite. Exits 0 when both hold.
#include <cmath>
#include <iostream>
#include <numbers>
#include <string>

#include <cotrans/common/math.hpp>
#include <cotrans/model/coupled.hpp>

int main() {
  constexpr double pi = std::numbers::pi;
  const double s2 = std::sqrt(2.0), eps = 0.05;  // eps: epsilons.joint
  cotrans::ObjectModel plate;                    // a 1 x 0.05 x 1 m plate of 0.5 kg
  plate.name = "plate";
  plate.mass = 0.5;
  const Eigen::Vector3d sq = Eigen::Vector3d(1.0, 0.05, 1.0).cwiseAbs2();  // solid box
  plate.inertia =
      (plate.mass / 12.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()))
          .asDiagonal();
  plate.volume.semi_axes = Eigen::Vector3d(0.75, 0.1, 0.75);
  plate.task = {cotrans::TaskComponent::kVx, cotrans::TaskComponent::kVy,
                cotrans::TaskComponent::kVz, cotrans::TaskComponent::kWx};
  const cotrans::VecT<double> x_O_start(Eigen::Vector4d(0, -(1.5 + s2 / 2), 0.2 + s2 / 2, pi / 2));
  const double dx[3] = {-0.5, 0.0, 0.5}, eta[3] = {0.0, pi, pi}, c[3] = {0.3, 0.5, 0.2};
  const double x_B[3] = {0.5, 0.0, -0.5}, y_B[3] = {0.0, -(3 + s2), -(3 + s2)};
  int bad = 0;
  for (int i = 0; i < 3; ++i) {
    cotrans::PlanarMobileManipulatorParams p;
    p.a1_lower = i == 0 ? eps : -pi / 2 + eps;  // agents 2 and 3 mirror agent 1
    p.a1_upper = i == 0 ? pi / 2 - eps : -eps;
    p.a2_lower = -pi / 2 + eps;
    p.a2_upper = pi / 2 - eps;
    cotrans::CoupledAgentModel a;
    a.robot = cotrans::makePlanarMobileManipulator("agent" + std::to_string(i + 1), p);
    a.object = plate;
    a.grasp.p_EO = Eigen::Vector3d(dx[i], 0.0, 0.5);
    a.grasp.R_EO = cotrans::axisAngle<double>(Eigen::Vector3d::UnitX(), eta[i]);
    a.c = c[i];
    const double a1 = i == 0 ? pi / 4 : -pi / 4;
    const cotrans::VecJ<double> q(Eigen::Vector4d(x_B[i], y_B[i], a1, a1));
    cotrans::CoupledAgentData d(a);
    cotrans::computeCoupledTerms(a, d, q, cotrans::VecJ<double>::Zero(a.nq()));
    const double dev = (d.grasp.x_O - x_O_start).norm();
    const cotrans::VecT<double> u_g = cotrans::gravityCompensatingInput(d);
    std::cout << "agent " << i + 1 << ": object pose off by " << dev << ", u_g = ["
              << u_g.transpose() << "]\n";
    if (!(dev < 1e-9) || !u_g.allFinite()) ++bad;
  }
  return bad == 0 ? 0 : 1;
}
