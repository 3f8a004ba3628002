// Ipopt (3.11, MUMPS) behind the NlpSolver interface: exact first derivatives from the NLP,
// limited-memory quasi-Newton Hessian, warm start from the previous primal-dual point.
#pragma once

#include <memory>

#include "cotrans/solver/config.hpp"
#include "cotrans/solver/nlp.hpp"

#if !COTRANS_HAS_IPOPT
#error "cotrans was built without Ipopt (COTRANS_WITH_IPOPT=OFF); use sqp or sqp-rti"
#endif

namespace cotrans {

class IpoptSolver final : public NlpSolver {
 public:
  explicit IpoptSolver(const NlpSolverSettings& settings = {});
  ~IpoptSolver() override;
  std::string name() const override { return "ipopt"; }
  NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cotrans
