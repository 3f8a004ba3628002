#include "cotrans/agent/team_configuration.hpp"

#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cotrans/io/scenario_yaml.hpp"

namespace cotrans {
namespace {

int volumesOf(const RobotModel& r) {
  int n = 0;
  for (const Link& l : r.links) n += static_cast<int>(l.volumes.size());
  return n;
}

// the paper's team without its third agent, the shares renormalized in the file
Scenario twoAgents() {
  ScenarioSpec spec = paperScenario().spec();
  spec.agents.pop_back();
  spec.agents[0].load_share = 0.4;
  spec.agents[1].load_share = 0.6;
  return buildScenario(spec, "paper without agent 3");
}

std::vector<Scenario> teams() {
  std::vector<Scenario> v;
  v.push_back(twoAgents());
  v.push_back(paperScenario());
  v.push_back(loadScenarioFile(std::string(COTRANS_SOURCE_DIR) + "/scenarios/four_agents.yaml"));
  return v;
}

// every live agent's derived problem under cfg: one leader (the first live agent), shares that
// sum to 1 in the ratio of the scenario's, the leader carrying every other robot
void expectConsistent(const Scenario& sc, const TeamConfiguration& cfg) {
  const int N = sc.team().agents();
  cfg.validate(N);
  int total_volumes = 0;
  for (const RobotModel& r : sc.team().robots) total_volumes += volumesOf(r);
  double share_sum = 0.0, scenario_sum = 0.0;
  for (const int i : cfg.live) scenario_sum += sc.agents()[static_cast<std::size_t>(i)].c;
  int leaders = 0;
  for (const int i : cfg.live) {
    const ConfiguredAgent a = configureAgent(*sc.teamTask(), cfg, i);
    const RobotModel& r = sc.team().robots[static_cast<std::size_t>(i)];
    share_sum += a.c;
    EXPECT_NEAR(a.c, sc.agents()[static_cast<std::size_t>(i)].c / scenario_sum, 1e-15);
    EXPECT_EQ(a.settings.num_other_volumes, total_volumes - volumesOf(r));
    EXPECT_EQ(a.settings.prefetch, cfg.passive.empty() && sc.settingsOf(i).prefetch);
    if (i == cfg.leader()) {
      ++leaders;
      EXPECT_EQ(a.role, AgentRole::kLeader);
      EXPECT_EQ(a.settings.role, AgentRole::kLeader);
      EXPECT_EQ(a.carried.size(), static_cast<std::size_t>(N - 1));
      EXPECT_EQ(a.settings.num_attached_volumes, total_volumes - volumesOf(r));
      EXPECT_EQ(a.settings.follower_arm_speed_limits.size(), a.carried.size());
      EXPECT_EQ(a.settings.follower_q_lower.size(), a.carried.size());
      for (std::size_t k = 0; k < a.carried.size(); ++k) {
        const int l = a.carried[k];
        EXPECT_NE(l, i);
        // live followers by priority first, then the passive robots
        if (k + 1 < cfg.live.size())
          EXPECT_EQ(l, cfg.live[k + 1]);
        else
          EXPECT_TRUE(cfg.isPassive(l));
        EXPECT_EQ(a.settings.follower_q_lower[k].size(),
                  sc.team().robots[static_cast<std::size_t>(l)].nq());
      }
    } else {
      EXPECT_EQ(a.role, AgentRole::kFollower);
      EXPECT_EQ(a.settings.role, AgentRole::kFollower);
      EXPECT_TRUE(a.carried.empty());
      EXPECT_EQ(a.settings.num_attached_volumes, 0);
      EXPECT_TRUE(a.settings.follower_arm_speed_limits.empty());
      EXPECT_TRUE(a.settings.follower_q_lower.empty());
    }
  }
  EXPECT_EQ(leaders, 1);
  EXPECT_NEAR(share_sum, 1.0, 1e-12);
  for (const int p : cfg.passive)
    EXPECT_THROW(configureAgent(*sc.teamTask(), cfg, p), std::invalid_argument);
}

TEST(TeamConfiguration, InitialIsTheScenariosTeam) {
  for (const Scenario& sc : teams()) {
    const int N = sc.team().agents();
    const TeamConfiguration cfg = TeamConfiguration::initial(N);
    EXPECT_EQ(cfg.epoch, 0);
    EXPECT_EQ(cfg.leader(), 0);
    expectConsistent(sc, cfg);
    for (int i = 0; i < N; ++i) {
      const ConfiguredAgent a = configureAgent(*sc.teamTask(), cfg, i);
      const AgentOcpSettings& s = sc.settingsOf(i);
      // the scenario's own settings and shares, exactly
      EXPECT_EQ(a.c, sc.agents()[static_cast<std::size_t>(i)].c);
      EXPECT_EQ(a.settings.role, s.role);
      EXPECT_EQ(a.settings.num_attached_volumes, s.num_attached_volumes);
      EXPECT_EQ(a.settings.follower_arm_speed_limits, s.follower_arm_speed_limits);
      EXPECT_EQ(a.settings.follower_q_lower.size(), s.follower_q_lower.size());
    }
  }
}

TEST(TeamConfiguration, KillingTheLeaderMakesTheNextAgentLeadWithRenormalizedShares) {
  for (const Scenario& sc : teams()) {
    const int N = sc.team().agents();
    const TeamConfiguration cfg = TeamConfiguration::initial(N).without(0);
    EXPECT_EQ(cfg.epoch, 1);
    EXPECT_EQ(cfg.leader(), 1);
    EXPECT_EQ(cfg.passive, std::vector<int>{0});
    EXPECT_EQ(cfg.live.size(), static_cast<std::size_t>(N - 1));
    expectConsistent(sc, cfg);
    const ConfiguredAgent leader = configureAgent(*sc.teamTask(), cfg, 1);
    EXPECT_EQ(leader.carried.back(), 0) << "the dead leader's robot is carried";
    // the leader's bounds on the passive robot are that robot's own
    EXPECT_EQ(leader.settings.follower_arm_speed_limits.back(),
              sc.team().robots[0].arm_speed_limit);
  }
}

TEST(TeamConfiguration, KillingAFollowerKeepsTheLeader) {
  for (const Scenario& sc : teams()) {
    const int N = sc.team().agents();
    const TeamConfiguration cfg = TeamConfiguration::initial(N).without(N - 1);
    EXPECT_EQ(cfg.leader(), 0);
    expectConsistent(sc, cfg);
    if (N > 2) {
      const TeamConfiguration two = cfg.without(1);  // two deaths
      EXPECT_EQ(two.epoch, 2);
      EXPECT_EQ(two.passive, (std::vector<int>{1, N - 1}));
      expectConsistent(sc, two);
    }
  }
}

TEST(TeamConfiguration, RestartedAgentRejoinsAsTheLowestPriorityFollower) {
  for (const Scenario& sc : teams()) {
    const int N = sc.team().agents();
    const TeamConfiguration dead = TeamConfiguration::initial(N).without(0);
    const TeamConfiguration back = dead.rejoined(0);
    EXPECT_EQ(back.epoch, 2);
    EXPECT_TRUE(back.passive.empty());
    EXPECT_EQ(back.leader(), 1);
    EXPECT_EQ(back.live.back(), 0);
    EXPECT_EQ(back.priorityOf(0), N - 1);
    expectConsistent(sc, back);
    // its share back, the shares of the whole team again
    EXPECT_EQ(configureAgent(*sc.teamTask(), back, 0).c, sc.agents()[0].c);
  }
}

TEST(TeamConfiguration, InvalidTransitionsAndConfigurationsAreRefused) {
  const TeamConfiguration cfg = TeamConfiguration::initial(3);
  EXPECT_THROW(cfg.rejoined(0), std::invalid_argument);  // not passive
  EXPECT_THROW(cfg.without(0).without(0), std::invalid_argument);
  TeamConfiguration bad = cfg;
  bad.live = {0, 0, 1};
  EXPECT_THROW(bad.validate(3), std::invalid_argument);
  bad.live = {0, 1};
  EXPECT_THROW(bad.validate(3), std::invalid_argument);  // agent 3 neither live nor passive
  bad.live.clear();
  bad.passive = {0, 1, 2};
  EXPECT_THROW(bad.validate(3), std::invalid_argument);  // nobody live
}

// the safe-stop test: the holding wrench of each live agent (its renormalized share of the
// object and its own arm; a passive robot holds its own weight) against (1 - margin) u_max
TEST(TeamConfiguration, CarryTestComparesTheHoldingWrenchesWithTheInputBounds) {
  const Scenario sc = paperScenario();
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  const TeamConfiguration cfg = TeamConfiguration::initial(3).without(0);
  std::string why;
  EXPECT_TRUE(canCarry(*sc.teamTask(), TeamConfiguration::initial(3), x, 0.2, &why)) << why;
  EXPECT_TRUE(canCarry(*sc.teamTask(), cfg, x, 0.2, &why)) << why;
  // agent 3 alone: 7.85 of its 8.5 to hold the plate and its arm at the start
  EXPECT_FALSE(canCarry(*sc.teamTask(), cfg.without(1), x, 0.2, &why));
  EXPECT_NE(why.find("agent 3"), std::string::npos) << why;
  EXPECT_TRUE(canCarry(*sc.teamTask(), cfg.without(1), x, 0.0, &why)) << why;
}

}  // namespace
}  // namespace cotrans
