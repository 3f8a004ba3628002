// The solvers by name: availableSolvers() is what this build has (cotrans/solver/config.hpp),
// and makeSolver builds each of them and refuses any other name.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "cotrans/solver/config.hpp"
#include "cotrans/solver/solver_factory.hpp"

namespace cotrans {
namespace {

TEST(SolverFactory, AvailableSolversAreThoseOfTheBuild) {
  const std::vector<std::string> names = availableSolvers();
  const bool has_ipopt = std::find(names.begin(), names.end(), "ipopt") != names.end();
  EXPECT_EQ(has_ipopt, COTRANS_HAS_IPOPT == 1);
  EXPECT_EQ(solverAvailable("ipopt"), has_ipopt);
  EXPECT_TRUE(solverAvailable("sqp"));
  EXPECT_TRUE(solverAvailable("sqp-rti"));
  EXPECT_FALSE(solverAvailable("nosuch"));
  EXPECT_FALSE(solverAvailable(""));
  for (const std::string& name : names) {
    const std::unique_ptr<NlpSolver> s = makeSolver(name, NlpSolverSettings{});
    ASSERT_NE(s, nullptr) << name;
    EXPECT_EQ(s->name(), name);
  }
}

TEST(SolverFactory, UnknownNameIsRefused) {
  EXPECT_THROW(makeSolver("nosuch", NlpSolverSettings{}), std::invalid_argument);
  EXPECT_THROW(makeSolver("IPOPT", NlpSolverSettings{}), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
