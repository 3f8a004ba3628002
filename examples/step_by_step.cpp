// A team run driven step by step from the user's own loop: the paper's three agents, each a
// DecentralizedAgent (the paper's Section 4), stepped in priority order at every sampling
// instant (the leader first; each follower reads the predictions sent before it), on a
// ClosedLoop that owns the plant and checks every hard constraint at every plant step. Between
// steps the loop is the user's: here it prints the object's distance to the goal once a second.
// Exits 0 when the object reached its goal with every hard constraint held and the run equals
// the library's own runDecentralized bit for bit.
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include <cotrans/agent/decentralized_agent.hpp>
#include <cotrans/io/scenario_yaml.hpp>
#include <cotrans/sim/closed_loop.hpp>

int main() {
  const cotrans::Scenario scenario =
      cotrans::paperScenario().edited([](cotrans::ScenarioSpec& s) { s.duration = 20.0; });
  const int N = scenario.numAgents();
  // what the agents know of their task, shared by the three
  const std::shared_ptr<const cotrans::TeamTask> task = scenario.teamTask();
  std::vector<std::unique_ptr<cotrans::DecentralizedAgent>> agents;
  for (int i = 0; i < N; ++i)
    agents.push_back(std::make_unique<cotrans::DecentralizedAgent>(
        task, i, cotrans::makeSolver("sqp-rti", scenario.solver())));

  // the messages of this instant, by sender (the paper assumes delivery without delay)
  std::vector<std::optional<cotrans::Prediction>> sent(static_cast<std::size_t>(N));
  const cotrans::DecentralizedAgent::PredictionOf prediction_of =
      [&](int l) -> const cotrans::Prediction* {
    const std::optional<cotrans::Prediction>& p = sent[static_cast<std::size_t>(l)];
    return p ? &*p : nullptr;
  };
  auto team = [&](int j, double t, const Eigen::VectorXd& x_measured,
                  std::vector<cotrans::VecT<double>>& u, cotrans::RunResult&) {
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      cotrans::DecentralizedAgent& a = *agents[ui];
      a.step(j, t, x_measured, prediction_of, prediction_of(0));
      sent[ui] = a.prediction(j, t);
      u[ui] = a.u();
    }
  };

  cotrans::ClosedLoopOptions options;
  options.solver = "sqp-rti";
  cotrans::ClosedLoop loop(scenario, options);
  while (loop.step(team)) {
    if (loop.sample() % 10 != 0) continue;
    const cotrans::VecT<double> x_O = agents[0]->objectPose(loop.state());
    std::printf("t = %5.1f s  object %.3f m from its goal\n", loop.time(),
                (x_O.head(3) - scenario.x_des().head(3)).norm());
  }
  const cotrans::RunResult& mine = loop.result();
  const cotrans::RunResult library = cotrans::runDecentralized(scenario, options);
  bool same = mine.samples.size() == library.samples.size();
  for (std::size_t k = 0; same && k < mine.samples.size(); ++k)
    same = mine.samples[k].q == library.samples[k].q && mine.samples[k].qd == library.samples[k].qd;
  const bool held = mine.constraints.allHeld();
  std::printf(
      "converged %s (at %.2f s), every hard constraint held %s, equal to runDecentralized %s\n",
      mine.converged ? "yes" : "no", mine.time_to_converge_s, held ? "yes" : "no",
      same ? "yes" : "no");
  return mine.converged && held && same ? 0 : 1;
}
