// Links only cotrans::cotrans_model: every agent of the paper's team, at its start configuration
// and at rest, sees the object at the start pose, and the input that holds it against gravity
// is finite. Exits 0 when both hold.
#include <iostream>

#include <cotrans/model/coupled.hpp>
#include <cotrans/model/paper_example.hpp>

int main() {
  const cotrans::PaperExample ex = cotrans::makePaperExample();
  int bad = 0;
  for (std::size_t i = 0; i < ex.agents.size(); ++i) {
    const cotrans::CoupledAgentModel& a = ex.agents[i];
    cotrans::CoupledAgentData d(a);
    const cotrans::VecJ<double> qd = cotrans::VecJ<double>::Zero(a.nq());
    cotrans::computeCoupledTerms(a, d, ex.q_start[i], qd);
    const double dev = (d.grasp.x_O - ex.x_O_start).norm();
    const cotrans::VecT<double> u_g = cotrans::gravityCompensatingInput(d);
    std::cout << "agent " << i + 1 << ": object pose off by " << dev << ", u_g = ["
              << u_g.transpose() << "]\n";
    if (!(dev < 1e-9) || !u_g.allFinite()) ++bad;
  }
  return bad == 0 ? 0 : 1;
}
