// The NLP solvers by name, as `cotrans run --solver` and the closed loops choose them.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cotrans/solver/nlp.hpp"

namespace cotrans {

/// Names of the NLP solvers: "ipopt" (the reference), "sqp" (SQP with the Riccati interior
/// point QP, to convergence) and "sqp-rti" (one real-time iteration per sampling instant).
std::vector<std::string> availableSolvers();
/// The solver of that name with the scenario's settings (max_iterations, tolerances). Throws
/// std::invalid_argument for an unknown name.
std::unique_ptr<NlpSolver> makeSolver(const std::string& name, const NlpSolverSettings& settings);

}  // namespace cotrans
