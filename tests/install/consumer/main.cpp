// An outside project embedding cotrans: builds the paper's team (the built-in paper scenario) and
// checks that every agent sees the object at the same pose, and that MuJoCo accepts the
// generated model.
#include <cmath>
#include <iostream>

#include <cotrans/io/scenario_yaml.hpp>
#include <cotrans/model/mjcf.hpp>
#include <cotrans/sim/mujoco_model.hpp>

int main() {
  const cotrans::Scenario sc = cotrans::paperScenario();
  const cotrans::VecT<double> x_O_start = sc.spec().object.start;
  double worst = 0.0;
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    cotrans::CoupledAgentData d(sc.agents()[i]);
    cotrans::computeCoupledTerms(sc.agents()[i], d, sc.q0()[i], cotrans::VecJ<double>::Zero(4));
    worst = std::max(worst, (d.grasp.x_O - x_O_start).norm());
  }
  cotrans::MujocoModel mj(cotrans::robotToMjcf(sc.team().robots[0]));
  std::cout << "consumer: worst object-pose disagreement " << worst << ", MuJoCo nv " << mj.nv()
            << "\n";
  return (worst < 1e-9 && mj.nv() == 4) ? 0 : 1;
}
