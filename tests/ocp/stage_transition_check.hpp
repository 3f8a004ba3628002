// Shared by the OCP tests: Nlp::stageTransition (the SQP's rollout) is the map the dynamics
// rows compare x_{k+1} with, Phi_k = g_dyn,k + x_{k+1}, at every stage, and is refused outside
// the stages.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "cotrans/solver/nlp.hpp"

namespace cotrans::test {

inline void expectStageTransitionIsTheDynamicsRowsMap(Nlp& nlp, const Eigen::VectorXd& w,
                                                      const std::string& label) {
  Eigen::VectorXd g, phi;
  nlp.constraints(w, g);
  OcpLayout lay;
  ASSERT_TRUE(nlp.ocpLayout(lay)) << label;
  for (int k = 0; k < lay.N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    ASSERT_TRUE(nlp.stageTransition(k, w, phi)) << label;
    const int n = lay.x_size[kk + 1];
    ASSERT_EQ(phi.size(), n) << label;
    const Eigen::VectorXd expect =
        g.segment(lay.dyn_row[kk], n) + w.segment(lay.x_start[kk + 1], n);
    EXPECT_LE((phi - expect).cwiseAbs().maxCoeff(), 1e-13 * (1.0 + expect.cwiseAbs().maxCoeff()))
        << label << " stage " << k;
  }
  EXPECT_FALSE(nlp.stageTransition(lay.N, w, phi)) << label;
  EXPECT_FALSE(nlp.stageTransition(-1, w, phi)) << label;
}

}  // namespace cotrans::test
