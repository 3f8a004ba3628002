#include "cotrans/solver/nlp.hpp"

namespace cotrans {

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved:
      return "solved";
    case SolveStatus::kAcceptable:
      return "acceptable";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kError:
      return "error";
  }
  return "unknown";
}

}  // namespace cotrans
