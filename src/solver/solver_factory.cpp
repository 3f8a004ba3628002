#include "cotrans/solver/solver_factory.hpp"

#include <algorithm>
#include <stdexcept>

#include "cotrans/solver/ipopt_solver.hpp"
#include "cotrans/solver/sqp_solver.hpp"

namespace cotrans {

std::vector<std::string> availableSolvers() {
  return {"ipopt", "sqp", "sqp-rti"};
}

std::unique_ptr<NlpSolver> makeSolver(const std::string& name, const NlpSolverSettings& s) {
  if (name == "ipopt") return std::make_unique<IpoptSolver>(s);
  if (name == "sqp" || name == "sqp-rti") {
    SqpSettings q;
    q.mode = name == "sqp" ? SqpMode::kFull : SqpMode::kRealTime;
    q.max_iterations = std::min(s.max_iterations, 50);
    return std::make_unique<SqpSolver>(q);
  }
  throw std::invalid_argument("unknown solver '" + name + "'");
}

}  // namespace cotrans
