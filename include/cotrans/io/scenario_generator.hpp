// Seeded generator of random feasible transport scenarios (docs/generated-scenarios.md).
//
// A generated scenario is a team of 2 to 5 of the paper's planar mobile manipulators carrying a
// plate: agents north and south of it, grasping its north and south edges at points spread
// along x, a random start and goal pose of the plate (x, y displacement; small z and phi
// changes), and 0 to 3 ellipsoidal obstacles placed near the straight path. Every other value
// (weights, epsilons, controller, solver) is the shipped scenarios/paper.yaml's, but for the
// leader's exact follower rows and det_margin 0.3 (docs/generated-scenarios.md, "Controller").
//
// Every draw comes from a std::mt19937 seeded with the seed, through our own uniform from the
// engine's integers (std::mt19937's sequence is fixed by the standard; the standard
// distributions are not), and drawn lengths and angles are rounded to the millimetre and the
// milliradian: the same seed gives the same scenario on every machine.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cotrans/problem/limits.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans {

struct GeneratorOptions {
  int agents = 0;           ///< team size, 2..5; 0: drawn from 2..5
  int obstacles = -1;       ///< number of obstacles, 0..3; -1: drawn from 0..3
  double duration = 30.0;   ///< simulated seconds of the scenario
  int max_attempts = 2000;  ///< draws tried before giving up (ScenarioError)
  /// Margins of the acceptance checks, beyond the scenario's own bounds:
  double joint_margin = 0.1;        ///< rad inside the (eps-shrunk) joint limits
  double singularity_factor = 4.0;  ///< |det(J J^T)| >= this x epsilons.det
  double obstacle_margin = 0.15;    ///< sigma >= epsilons.clearance + this, obstacles
  double agent_margin = 0.05;       ///< sigma >= epsilons.clearance + this, agents' volumes
};

inline constexpr int kGeneratorMinAgents = 2;
inline constexpr int kGeneratorMaxAgents = 5;
inline constexpr int kGeneratorMaxObstacles = 3;

/// The kinds of obstacles the generator places (written in the scenario's name order).
enum class GeneratedObstacleKind {
  kDetour,    ///< at the plate's height on the path, passable underneath: forces a detour
  kAbove,     ///< a flat ellipsoid above the path: bounds how far the plate may rise
  kBelow,     ///< below the path: bounds how far the plate may duck
  kUnderArm,  ///< north or south of the path and lower, under the arms of one side
};

/// A portable uniform draw: [0, 1) from 53 bits of two engine outputs.
double uniform01(std::mt19937& engine);
/// Uniform in [lo, hi).
double uniformReal(std::mt19937& engine, double lo, double hi);
/// Uniform integer in [lo, hi] (rejection sampling, no modulo bias).
int uniformInt(std::mt19937& engine, int lo, int hi);

/// Checks a generated (or any planar-team) scenario the way the generator does: the start and
/// the goal reachable by inverse kinematics inside every joint limit with `joint_margin`,
/// |det(J J^T)| >= singularity_factor x epsilons.det at both, every agent volume and the object
/// clear of every obstacle (sigma >= clearance + obstacle_margin) and the agents clear of each
/// other (sigma >= clearance + agent_margin) at both, and buildScenario accepts it. Returns an
/// empty string when every check passes, else what failed.
std::string checkGeneratedScenario(const ScenarioSpec& spec, const GeneratorOptions& options);

/// How a scenario was generated.
struct GenerationReport {
  int attempts = 0;                                   ///< draws made (the last one passed)
  std::vector<GeneratedObstacleKind> obstacle_kinds;  ///< of spec.obstacles, in order
  std::string last_rejection;  ///< why the draw before the last failed ("" if none did)
};

/// The kind's name: detour, above, below, under-arm.
const char* obstacleKindName(GeneratedObstacleKind kind);

/// A random feasible scenario for `seed` (see the file comment). Draws until a draw passes
/// checkGeneratedScenario, at most options.max_attempts times (then throws ScenarioError);
/// throws ScenarioError on options out of range. The spec's name is `generated-<seed>`.
ScenarioSpec generateScenario(std::uint32_t seed, const GeneratorOptions& options = {},
                              GenerationReport* report = nullptr);

/// Grasp spacing along each edge of the scaling study's plate, m, and its mass per agent, kg.
inline constexpr double kScalingSpacing = 0.7;
inline constexpr double kScalingMassPerAgent = 0.2;

/// The scaling study's team of `agents` (kMinAgents..kMaxAgents; docs/scaling.md): the paper's
/// robots around a plate sized for them, ceil(N/2) north of it and floor(N/2) south, grasping
/// its edges kScalingSpacing apart (centred; the plate max(1, kScalingSpacing ceil(N/2)) m long,
/// kScalingMassPerAgent N kg), equal load shares, the paper's start pose and a goal 3 m along x
/// and 0.5 m north, no obstacles; every other value the shipped scenarios/paper.yaml's. Agent 1
/// (the leader) is north1. The same N gives the same scenario everywhere. Throws ScenarioError
/// for N or a duration out of range.
ScenarioSpec scalingScenario(int agents, double duration = 20.0);

}  // namespace cotrans
