#include "cotrans/solver/solver_factory.hpp"

#include <algorithm>
#include <stdexcept>

#include "cotrans/solver/config.hpp"
#include "cotrans/solver/sqp_solver.hpp"
#if COTRANS_HAS_IPOPT
#include "cotrans/solver/ipopt_solver.hpp"
#endif

namespace cotrans {

std::vector<std::string> availableSolvers() {
#if COTRANS_HAS_IPOPT
  return {"ipopt", "sqp", "sqp-rti"};
#else
  return {"sqp", "sqp-rti"};
#endif
}

bool solverAvailable(const std::string& name) {
  const std::vector<std::string> names = availableSolvers();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::unique_ptr<NlpSolver> makeSolver(const std::string& name, const NlpSolverSettings& s) {
  if (name == "ipopt") {
#if COTRANS_HAS_IPOPT
    return std::make_unique<IpoptSolver>(s);
#else
    throw std::invalid_argument(
        "cotrans was built without Ipopt (COTRANS_WITH_IPOPT=OFF); use sqp or sqp-rti");
#endif
  }
  if (name == "sqp" || name == "sqp-rti") {
    SqpSettings q;
    q.mode = name == "sqp" ? SqpMode::kFull : SqpMode::kRealTime;
    q.max_iterations = s.max_iterations;
    return std::make_unique<SqpSolver>(q);
  }
  throw std::invalid_argument("unknown solver '" + name + "'");
}

}  // namespace cotrans
