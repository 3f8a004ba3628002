#include "cotrans/sim/mujoco_plant.hpp"

#include <string>
#include <tuple>

#include <mujoco/mujoco.h>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {
namespace {

struct Case {
  std::string name;
  TeamModel team;
  std::vector<VecJ<double>> q;
};

std::vector<Case> cases(bool gravity = true) {
  const test::PaperTeam ex = test::paperTeam(gravity);
  test::AerialTeam aerial = test::makeAerialTeam(gravity);
  return {{"paper", ex.team, ex.q_start}, {"aerial", aerial.team, aerial.q}};
}

// a state on the grasp constraints near q: q perturbed, agents 2..N projected onto agent 1's
// object pose, velocities the minimum-norm ones of a random object twist
Eigen::VectorXd consistentState(const TeamModel& team, const std::vector<VecJ<double>>& q,
                                std::mt19937& rng, double dq, double dv) {
  std::vector<VecJ<double>> qp = q;
  for (VecJ<double>& qi : qp) qi += test::randomVector(static_cast<int>(qi.size()), rng, dq);
  Eigen::VectorXd x = teamState(team, qp);
  TeamData td(team);
  for (int it = 0; it < 50 && teamGraspViolation(team, td, x).pose > 1e-13; ++it)
    teamProject(team, td, x);  // one Gauss-Newton step each
  EXPECT_LT(teamGraspViolation(team, td, x).pose, 1e-12);
  teamSetObjectVelocity(team, td, x, test::randomVector(team.m(), rng, dv));
  return x;
}

TEST(TeamMjcf, CompilesWithOneMotorPerJointAWeldPerGraspAndTheObstacles) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    Ellipsoid obstacle;
    obstacle.center = Eigen::Vector3d(2.5, -2.2, 1.0);
    MujocoModel mj(teamToMjcf(c.team, {obstacle}));
    const mjModel* m = mj.model();
    EXPECT_EQ(m->nq, c.team.nu() + 7);
    EXPECT_EQ(m->nv, c.team.nu() + 6);
    EXPECT_EQ(m->nu, c.team.nu());
    EXPECT_EQ(m->neq, c.team.agents());
    for (int e = 0; e < m->neq; ++e) EXPECT_EQ(m->eq_type[e], mjEQ_WELD);
    EXPECT_GE(mj_name2id(m, mjOBJ_GEOM, "obstacle1"), 0);
    const int obj = mj_name2id(m, mjOBJ_BODY, kMjcfObjectName);
    ASSERT_GE(obj, 0);
    EXPECT_DOUBLE_EQ(m->body_mass[obj], c.team.object.mass);
  }
}

TEST(TeamMjcf, JointDampingAndFrictionReachEveryAgentJointAndNotTheObject) {
  const Case c = cases().front();
  TeamMjcfOptions o;
  o.joint_damping = 0.3;
  o.joint_frictionloss = 0.05;
  MujocoModel mj(teamToMjcf(c.team, {}, o));
  const mjModel* m = mj.model();
  for (int k = 0; k < m->nv; ++k) {
    const bool agent = k < c.team.nu();
    EXPECT_DOUBLE_EQ(m->dof_damping[k], agent ? 0.3 : 0.0) << k;
    EXPECT_DOUBLE_EQ(m->dof_frictionloss[k], agent ? 0.05 : 0.0) << k;
  }
}

// the weld's relpose is the grasp: at a state on the grasp constraints MuJoCo's own weld
// residuals (efc_pos of the equality rows) and our measured violation vanish
TEST(MujocoPlant, WeldsHoldAtStatesOnTheGraspConstraints) {
  std::mt19937 rng(71);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    MujocoPlant plant(c.team, {}, TeamMjcfOptions{});
    for (int s = 0; s < 10; ++s) {
      const Eigen::VectorXd x =
          s == 0 ? teamState(c.team, c.q) : consistentState(c.team, c.q, rng, 0.03, 0.3);
      plant.reset(x);
      EXPECT_LT((plant.state() - x).norm(), 1e-14);
      ASSERT_TRUE(plant.weldViolation().has_value());
      EXPECT_LT(plant.weldViolation()->position_m, 1e-9);
      EXPECT_LT(plant.weldViolation()->angle_rad, 1e-9);
      const mjData* d = plant.mujoco().data();
      int rows = 0;
      for (int r = 0; r < d->nefc; ++r)
        if (d->efc_type[r] == mjCNSTR_EQUALITY) {
          ++rows;
          EXPECT_LT(std::abs(d->efc_pos[r]), 1e-9);
          EXPECT_LT(std::abs(d->efc_vel[r]), 1e-9);  // the object moves with every grasp
        }
      EXPECT_EQ(rows, 6 * c.team.agents());
    }
  }
}

// The same generator's team against our closed-chain dynamics: at rest on the grasp
// constraints, under random joint torques, MuJoCo's accelerations are teamForwardDynamics'. (In
// motion they differ by design: MuJoCo's weld rows impose J qacc = a_ref and leave out the
// Jdot qd term of the rigid grasp, which its Baumgarte terms correct over the next steps.)
TEST(MujocoPlant, AccelerationsAtRestMatchOurClosedChainDynamics) {
  std::mt19937 rng(72);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    MujocoPlant plant(c.team, {}, TeamMjcfOptions{});  // impedance 0.9999, MuJoCo's most rigid
    TeamData td(c.team);
    const mjModel* m = plant.mujoco().model();
    mjData* d = plant.mujoco().data();
    double worst = 0.0;
    for (int s = 0; s < 10; ++s) {
      const Eigen::VectorXd x = consistentState(c.team, c.q, rng, 0.03, 0.0);
      const Eigen::VectorXd tau = test::randomVector<Eigen::VectorXd>(c.team.nu(), rng, 3.0);
      plant.reset(x);
      for (int k = 0; k < c.team.nu(); ++k) d->ctrl[k] = tau(k);  // motors in team order
      mj_forward(m, d);
      Eigen::VectorXd xdot;
      teamForwardDynamics(c.team, td, x, tau, xdot);
      for (int i = 0; i < c.team.agents(); ++i) {
        const int n = c.team.robots[static_cast<std::size_t>(i)].nq();
        const Eigen::VectorXd qdd = xdot.segment(c.team.stateOffset(i) + n, n);
        const Eigen::Map<const Eigen::VectorXd> qacc(d->qacc + c.team.inputOffset(i), n);
        const double err = (qacc - qdd).cwiseAbs().maxCoeff() / (1.0 + qdd.cwiseAbs().maxCoeff());
        worst = std::max(worst, err);
      }
    }
    EXPECT_LT(worst, 2e-2);  // MuJoCo's constraint regularization at impedance 0.9999
    RecordProperty(c.name + "_worst_relative_qacc_error", std::to_string(worst));
  }
}

// the whole plant against ours: both integrate the same team from the same moving state with the
// same constant wrenches, without gravity, for half a second
TEST(MujocoPlant, FollowsOurPlantOverHalfASecondOfFreeMotion) {
  std::mt19937 rng(73);
  for (const Case& c : cases(false)) {
    SCOPED_TRACE(c.name);
    const Eigen::VectorXd x0 = consistentState(c.team, c.q, rng, 0.03, 0.2);
    MujocoPlant mj(c.team, {}, TeamMjcfOptions{});
    Rk4TeamPlant rk(c.team);
    mj.reset(x0);
    rk.reset(x0);
    std::vector<VecT<double>> u;
    for (int i = 0; i < c.team.agents(); ++i) u.push_back(test::randomVector(c.team.m(), rng, 0.3));
    double max_weld = 0.0;
    for (int s = 0; s < 500; ++s) {
      mj.step(u, 1e-3);
      rk.step(u, 1e-3);
      max_weld = std::max(max_weld, mj.weldViolation()->position_m);
    }
    const double dx = (mj.state() - rk.state()).cwiseAbs().maxCoeff();
    const double moved = (rk.state() - x0).cwiseAbs().maxCoeff();
    EXPECT_GT(moved, 0.02);       // the team did move
    EXPECT_LT(dx, 0.02 * moved);  // first-order Euler against RK4, soft against rigid grasps
    EXPECT_LT(max_weld, 1e-4);
    RecordProperty(c.name + "_state_difference", std::to_string(dx));
  }
}

// A passive robot (a dead agent's after a leader failover: Plant::setPassive) applies its
// passive torque in both plants alike: the team under gravity, agent 1 passive (its drives
// compensating its own gravity and braking it), the others under constant wrenches, a fifth of
// a second; and the passive robot's input is ignored
TEST(MujocoPlant, PassiveRobotFollowsOurPlant) {
  std::mt19937 rng(74);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Eigen::VectorXd x0 = consistentState(c.team, c.q, rng, 0.03, 0.2);
    MujocoPlant mj(c.team, {}, TeamMjcfOptions{});
    Rk4TeamPlant rk(c.team), rk_other(c.team);
    mj.reset(x0);
    rk.reset(x0);
    rk_other.reset(x0);
    mj.setPassive(0, true);
    rk.setPassive(0, true);
    rk_other.setPassive(0, true);
    EXPECT_THROW(rk.setPassive(c.team.agents(), true), std::invalid_argument);
    EXPECT_THROW(mj.setPassive(-1, true), std::invalid_argument);
    std::vector<VecT<double>> u;
    for (int i = 0; i < c.team.agents(); ++i) u.push_back(test::randomVector(c.team.m(), rng, 0.3));
    std::vector<VecT<double>> u_other = u;
    u_other[0] *= -5.0;  // ignored: the robot is passive
    for (int s = 0; s < 200; ++s) {
      mj.step(u, 1e-3);
      rk.step(u, 1e-3);
      rk_other.step(u_other, 1e-3);
    }
    EXPECT_EQ(rk.state(), rk_other.state());
    const double dx = (mj.state() - rk.state()).cwiseAbs().maxCoeff();
    const double moved = (rk.state() - x0).cwiseAbs().maxCoeff();
    EXPECT_GT(moved, 0.005);
    EXPECT_LT(dx, 0.02 * moved);
    RecordProperty(c.name + "_passive_state_difference", std::to_string(dx));
  }
}

// A plant step of k MuJoCo timesteps is k MuJoCo steps, the torques recomputed at each; a dt
// that is not a whole multiple of the timestep is rejected.
TEST(MujocoPlant, StepTakesWholeMujocoTimestepsAndRejectsOtherDts) {
  const Case c = cases().front();
  TeamMjcfOptions o;
  o.timestep = 2e-3;
  MujocoPlant one(c.team, {}, o), many(c.team, {}, o);
  one.reset(teamState(c.team, c.q));
  many.reset(teamState(c.team, c.q));
  std::vector<VecT<double>> u(3, VecT<double>(Eigen::Vector4d(1.0, -0.5, 0.3, 0.2)));
  EXPECT_THROW(one.step(u, 1e-3), std::invalid_argument);
  EXPECT_THROW(one.step(u, 3e-3), std::invalid_argument);
  EXPECT_NO_THROW(one.step(u, 8e-3));
  for (int s = 0; s < 4; ++s) many.step(u, 2e-3);
  EXPECT_EQ(one.state(), many.state());
  EXPECT_GT((one.state() - teamState(c.team, c.q)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_DOUBLE_EQ(one.timestep(), 2e-3);
}

// The scenario's MuJoCo step: the longest divisor of plant_dt of at most plant.mujoco_timestep.
TEST(MujocoPlant, ScenarioTimestepDividesThePlantStep) {
  Scenario sc = loadScenarioFile(std::string(COTRANS_SOURCE_DIR) + "/scenarios/paper.yaml");
  for (const auto& [plant_dt, max_step, want] : {std::tuple{0.01, 1e-3, 1e-3},
                                                 {0.01, 3e-3, 2.5e-3},
                                                 {0.001, 2e-3, 1e-3},
                                                 {0.005, 1e-3, 1e-3},
                                                 {0.01, 0.01, 0.01}}) {
    const double step = plant_dt, longest = max_step;  // (a lambda cannot capture a binding)
    sc = sc.edited([step, longest](ScenarioSpec& e) {
      e.plant_dt = step;
      e.plant.mujoco_timestep = longest;
    });
    EXPECT_NEAR(mujocoOptions(sc).timestep, want, 1e-15) << plant_dt << " " << max_step;
  }
}

}  // namespace
}  // namespace cotrans
