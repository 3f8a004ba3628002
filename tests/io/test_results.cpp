#include "cotrans/io/results.hpp"
#include "cotrans/io/scenario_yaml.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace cotrans {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

// one short closed loop shared by the tests of this file
class Results : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sc_ = new Scenario(paperScenario().edited([](ScenarioSpec& e) { e.duration = 0.3; }));
    result_ = new RunResult(runDecentralized(*sc_));
    // one directory per process: CTest runs each test of the suite as a process of its own,
    // in parallel, and each removes its directory when it ends
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("cotrans_test_results_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete sc_;
    delete result_;
    delete dir_;
  }
  static Scenario* sc_;
  static RunResult* result_;
  static fs::path* dir_;
};
Scenario* Results::sc_ = nullptr;
RunResult* Results::result_ = nullptr;
fs::path* Results::dir_ = nullptr;

TEST_F(Results, SummaryJsonHasEveryDocumentedField) {
  const fs::path p = *dir_ / "summary.json";
  writeSummaryJson(*sc_, *result_, p);
  std::ifstream f(p);
  const nlohmann::json j = nlohmann::json::parse(f);
  for (const char* k : {"scenario",
                        "controller",
                        "solver",
                        "steps",
                        "sim_time_s",
                        "wall_time_s",
                        "agents",
                        "final_error",
                        "converged",
                        "time_to_converge_s",
                        "min_obstacle_clearance_m",
                        "min_inter_agent_clearance_m",
                        "max_abs_input",
                        "input_bound",
                        "min_singularity_margin",
                        "infeasible_solves",
                        "fallbacks",
                        "max_grasp_inconsistency",
                        "max_obstacle_function",
                        "min_obstacle_separation",
                        "min_agent_separation",
                        "min_arm_speed_margin",
                        "obstacles",
                        "task_components",
                        "x_O_start",
                        "x_O_goal"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["scenario"], "paper");
  EXPECT_EQ(j["steps"], 3);
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 0.3, 1e-9);
  ASSERT_EQ(j["agents"].size(), 3u);
  for (const auto& a : j["agents"]) {
    for (const char* k : {"p50", "p99", "max"}) EXPECT_TRUE(a["solve_time_ms"].contains(k)) << k;
    EXPECT_TRUE(a["iterations"].contains("p50"));
    EXPECT_TRUE(a["iterations"].contains("max"));
    for (const char* k : {"failures", "infeasible", "fallbacks", "max_tracking_residual"})
      EXPECT_TRUE(a.contains(k)) << k;
    EXPECT_LE(a["solve_time_ms"]["p50"].get<double>(), a["solve_time_ms"]["max"].get<double>());
  }
  for (const char* k : {"position_m", "orientation_rad", "velocity"})
    EXPECT_TRUE(j["final_error"][k].is_number()) << k;
  // 0.3 s cannot reach the goal: "never converged" is null, not a number
  EXPECT_FALSE(j["converged"].get<bool>());
  EXPECT_TRUE(j["time_to_converge_s"].is_null());
  // the paper's obstacle, and real clearances (not the 1e9 sentinel)
  ASSERT_EQ(j["obstacles"].size(), 1u);
  EXPECT_NEAR(j["obstacles"][0]["semi_axes"][0].get<double>(), std::sqrt(0.2), 1e-12);
  EXPECT_EQ(j["obstacles"][0]["R"].size(), 3u);
  const double clear = j["min_obstacle_clearance_m"].get<double>();
  EXPECT_GT(clear, 0.0);
  EXPECT_LT(clear, 10.0);
  EXPECT_DOUBLE_EQ(clear, result_->min_obstacle_clearance_m);
  EXPECT_GT(j["min_inter_agent_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(j["input_bound"].size(), 4u);
}

TEST_F(Results, TrajectoryCsvHasOneRowPerSampleAndTheDocumentedColumns) {
  const fs::path p = *dir_ / "trajectory.csv";
  writeTrajectoryCsv(*sc_, *result_, p);
  std::ifstream f(p);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  const std::vector<std::string> header = splitCsvLine(line);
  EXPECT_EQ(header, trajectoryCsvColumns(*sc_));
  // t, x_O (4), v_O (4), per agent q (4), qd (4), u (4), e (8), pE (3), pB (3), 8 margins,
  // the weld violation (2)
  EXPECT_EQ(header.size(), 1u + 4 + 4 + 3 * (4 + 4 + 4 + 8 + 3 + 3) + 8 + 2);
  EXPECT_EQ(header.front(), "t");
  EXPECT_EQ(header[1], "x_O_x");
  EXPECT_EQ(header.back(), "weld_angle_rad");
  std::size_t rows = 0;
  double last_t = -1.0;
  while (std::getline(f, line)) {
    const std::vector<std::string> cells = splitCsvLine(line);
    ASSERT_EQ(cells.size(), header.size()) << "row " << rows;
    const double t = std::stod(cells[0]);
    EXPECT_GT(t, last_t);
    last_t = t;
    for (const std::string& c : cells) EXPECT_NO_THROW((void)std::stod(c)) << c;
    ++rows;
  }
  EXPECT_EQ(rows, result_->samples.size());
  // t = 0 and every log_period (0.01 s) of the 0.3 s run
  EXPECT_EQ(rows, 31u);
}

TEST_F(Results, SolvesCsvHasOneRowPerInstantAndAgentWithStatus) {
  const fs::path p = *dir_ / "solves.csv";
  writeSolvesCsv(*sc_, *result_, p);
  std::ifstream f(p);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  EXPECT_EQ(line,
            "t,solver,role,solve_ms,iterations,status,fallback,tracking_residual,preparation_ms,"
            "feedback_ms,prefetch_ms");
  int rows = 0;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = splitCsvLine(line);
    ASSERT_EQ(c.size(), 11u) << line;
    // preparation and feedback are parts of the solve; the prefetch ran outside it
    EXPECT_LE(std::stod(c[8]) + std::stod(c[9]), std::stod(c[3]) + 1e-9) << line;
    EXPECT_GE(std::stod(c[10]), 0.0) << line;
    EXPECT_TRUE(c[5] == "solved" || c[5] == "acceptable" || c[5] == "max_iterations") << line;
    EXPECT_EQ(c[6], "none") << line;
    EXPECT_EQ(c[2], c[1] == "1" ? "leader" : "follower") << line;
    ++rows;
  }
  EXPECT_EQ(rows, 3 * result_->steps);
}

// plans.csv: a row per agent, sampling instant and horizon node; at node 0 every agent's
// predicted object position is where the object is (its grasps are rigid), at t = 0 the start
TEST_F(Results, PlansCsvHasOneRowPerAgentInstantAndNode) {
  const fs::path p = *dir_ / "plans.csv";
  writePlansCsv(*sc_, *result_, p);
  std::ifstream f(p);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  EXPECT_EQ(line, "t,agent,node,pE_x,pE_y,pE_z,pO_x,pO_y,pO_z");
  const int nodes = sc_->settingsOf(0).horizon + 1;
  int rows = 0;
  std::vector<std::vector<double>> node0;  // the node-0 rows at t = 0
  while (std::getline(f, line)) {
    const std::vector<std::string> c = splitCsvLine(line);
    ASSERT_EQ(c.size(), 9u) << line;
    std::vector<double> v;
    for (const std::string& x : c) v.push_back(std::stod(x));
    EXPECT_EQ(v[1], 1 + (rows / nodes) % 3) << line;  // agents in order, nodes in order
    EXPECT_EQ(v[2], rows % nodes) << line;
    if (v[0] == 0.0 && v[2] == 0.0) node0.push_back(v);
    ++rows;
  }
  EXPECT_EQ(rows, 3 * result_->steps * nodes);
  ASSERT_EQ(node0.size(), 3u);
  for (const std::vector<double>& v : node0)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[6 + k], result_->samples[0].x_O(k), 1e-6);
}

TEST_F(Results, ClearanceSamplesAreSignedDistancesConsistentWithSigma) {
  for (const TrajectorySample& s : result_->samples) {
    EXPECT_EQ(s.obstacle_clearance_m > 0.0, s.obstacle_separation > 0.0);
    EXPECT_EQ(s.agent_clearance_m > 0.0, s.agent_separation > 0.0);
    EXPECT_GE(s.obstacle_clearance_m, result_->min_obstacle_clearance_m);
  }
  // the object starts 2.5 m before the sphere of radius sqrt(0.2): the clearance is metres, not
  // a scaled sigma
  EXPECT_GT(result_->samples.front().obstacle_clearance_m, 0.3);
  EXPECT_LT(result_->samples.front().obstacle_clearance_m, 2.5);
}

nlohmann::json writeAndRead(const Scenario& sc, const RunResult& r, const fs::path& p) {
  writeSummaryJson(sc, r, p);
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

TEST_F(Results, SummaryJsonKeepsLargeMeasuredValues) {
  RunResult r = *result_;
  r.min_obstacle_clearance_m = 2.5e9;
  r.min_inter_agent_clearance_m = 1e9;  // the sentinel's value, but measured: not missing
  r.max_obstacle_function = -3e12;
  r.min_singularity_margin = 1e9;
  const nlohmann::json j = writeAndRead(*sc_, r, *dir_ / "large.json");
  EXPECT_EQ(j["min_obstacle_clearance_m"].get<double>(), 2.5e9);
  EXPECT_EQ(j["min_inter_agent_clearance_m"].get<double>(), 1e9);
  EXPECT_EQ(j["max_obstacle_function"].get<double>(), -3e12);
  EXPECT_EQ(j["min_singularity_margin"].get<double>(), 1e9);
}

TEST_F(Results, SummaryJsonNullOnlyWhereNothingWasMeasured) {
  const Scenario sc = sc_->edited([](ScenarioSpec& e) {
    e.obstacles.clear();
    for (AgentSpec& a : e.agents)
      a.planar.arm_speed_limit = std::numeric_limits<double>::infinity();
  });
  const nlohmann::json j = writeAndRead(sc, *result_, *dir_ / "missing.json");
  for (const char* k : {"min_obstacle_clearance_m", "min_obstacle_separation",
                        "max_obstacle_function", "min_arm_speed_margin"})
    EXPECT_TRUE(j[k].is_null()) << k;
  for (const char* k :
       {"min_inter_agent_clearance_m", "min_agent_separation", "min_singularity_margin"})
    EXPECT_TRUE(j[k].is_number()) << k;
  const MeasuredExtrema me = measuredExtrema(sc, *result_);
  EXPECT_FALSE(me.obstacle);
  EXPECT_FALSE(me.arm_speed);
  EXPECT_TRUE(me.agent_pair);
}

TEST_F(Results, SummaryJsonTimeToConvergeIsNullOnlyWhenNotConverged) {
  RunResult r = *result_;
  r.converged = true;
  r.time_to_converge_s = 0.0;  // converged at the start: a real 0, not missing
  EXPECT_EQ(writeAndRead(*sc_, r, *dir_ / "conv.json")["time_to_converge_s"].get<double>(), 0.0);
  r.converged = false;
  EXPECT_TRUE(writeAndRead(*sc_, r, *dir_ / "conv.json")["time_to_converge_s"].is_null());
}

TEST_F(Results, SummaryJsonWritesInfiniteBoundsAsStringsNeverNull) {
  const Scenario sc = sc_->withAgentSettingsEdited([](int i, AgentOcpSettings& st) {
    if (i == 0) st.u_max(0) = std::numeric_limits<double>::infinity();
  });
  const nlohmann::json j = writeAndRead(sc, *result_, *dir_ / "inf.json");
  EXPECT_EQ(j["input_bound"][0], "inf");
  EXPECT_TRUE(j["input_bound"][1].is_number());
}

TEST_F(Results, SummaryJsonMarksAnInterruptedRun) {
  RunResult r = *result_;
  EXPECT_FALSE(writeAndRead(*sc_, r, *dir_ / "int.json")["interrupted"].get<bool>());
  r.interrupted = true;
  r.interrupted_by = "SIGTERM";
  const nlohmann::json j = writeAndRead(*sc_, r, *dir_ / "int.json");
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_EQ(j["interrupted_by"], "SIGTERM");
}

TEST_F(Results, SummaryJsonSurvivesInvalidUtf8InAMessage) {
  RunResult r = *result_;
  r.plant_failed = true;
  r.plant_error = "bad \xff\xfe bytes";
  const nlohmann::json j = writeAndRead(*sc_, r, *dir_ / "utf8.json");
  EXPECT_TRUE(j["plant_error"].is_string());
}

TEST_F(Results, WritersFailOnADirectoryInTheWayAndLeaveNoTemporaryFile) {
  const fs::path d = *dir_ / "blocked";
  fs::create_directories(d / "summary.json");
  fs::create_directories(d / "trajectory.csv");
  EXPECT_THROW(writeSummaryJson(*sc_, *result_, d / "summary.json"), std::runtime_error);
  EXPECT_THROW(writeTrajectoryCsv(*sc_, *result_, d / "trajectory.csv"), std::runtime_error);
  int n = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(d)) {
    EXPECT_TRUE(e.is_directory()) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 2);
}

TEST(Percentile, NearestRankOfSortedValues) {
  EXPECT_EQ(percentile({}, 0.5), 0.0);
  EXPECT_EQ(percentile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_EQ(percentile({3.0, 1.0, 2.0}, 1.0), 3.0);
  EXPECT_EQ(percentile({3.0, 1.0, 2.0}, 0.0), 1.0);
}

}  // namespace
}  // namespace cotrans
