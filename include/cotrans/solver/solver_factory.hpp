// The NLP solvers by name, as `cotrans run --solver` and the closed loops choose them.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cotrans/solver/nlp.hpp"

namespace cotrans {

/// Names of the NLP solvers this build has: "ipopt" (the reference; only when cotrans was built
/// with COTRANS_WITH_IPOPT=ON, see cotrans/solver/config.hpp), "sqp" (SQP with the Riccati
/// interior point QP, to convergence) and "sqp-rti" (one real-time iteration per sampling
/// instant).
std::vector<std::string> availableSolvers();
/// Whether `name` is one of availableSolvers().
bool solverAvailable(const std::string& name);
/// The solver of that name with the scenario's settings (max_iterations, tolerances). Throws
/// std::invalid_argument for an unknown name, and for "ipopt" in a build without Ipopt ("cotrans
/// was built without Ipopt (COTRANS_WITH_IPOPT=OFF); use sqp or sqp-rti").
std::unique_ptr<NlpSolver> makeSolver(const std::string& name, const NlpSolverSettings& settings);

}  // namespace cotrans
