// An outside project embedding cotrans: builds the paper's team and checks that every agent sees
// the object at the same pose, and that MuJoCo accepts the generated model.
#include <cmath>
#include <iostream>

#include <cotrans/model/mjcf.hpp>
#include <cotrans/model/paper_example.hpp>
#include <cotrans/sim/mujoco_model.hpp>

int main() {
  const cotrans::PaperExample ex = cotrans::makePaperExample();
  double worst = 0.0;
  for (std::size_t i = 0; i < ex.agents.size(); ++i) {
    cotrans::CoupledAgentData d(ex.agents[i]);
    cotrans::computeCoupledTerms(ex.agents[i], d, ex.q_start[i], cotrans::VecJ<double>::Zero(4));
    worst = std::max(worst, (d.grasp.x_O - ex.x_O_start).norm());
  }
  cotrans::MujocoModel mj(cotrans::robotToMjcf(ex.team.robots[0]));
  std::cout << "consumer: worst object-pose disagreement " << worst << ", MuJoCo nv " << mj.nv()
            << "\n";
  return (worst < 1e-9 && mj.nv() == 4) ? 0 : 1;
}
