// Limits of scenario files and the reader's helpers (docs/scenario-format.md, "Limits and
// ranges"). A scenario file is a few kB; the limits keep a malformed or hostile file from
// exhausting memory, stack or time, and the ranges reject physically meaningless values.
// parseScenarioSpec checks the text limits and the list counts, buildScenario the ranges.
#pragma once

#include <cstddef>
#include <string>

namespace cotrans {

/// Limits of the reader.
inline constexpr std::size_t kMaxScenarioBytes = 1u << 20;  ///< file (or text) size, bytes
inline constexpr int kMaxYamlNesting = 32;                  ///< nested flow collections ([ ], { })
inline constexpr int kMaxYamlIndent = 128;                  ///< block indentation, columns
inline constexpr int kMaxExpressionDepth = 32;              ///< nesting of ( ), sqrt( ), signs
inline constexpr std::size_t kMaxExpressionLength = 256;    ///< characters of one number

/// The text of a scenario file: a regular file of at most kMaxScenarioBytes, read with a
/// bounded read. Throws ScenarioError naming the file (missing, a directory, not regular, too
/// large, unreadable).
std::string readScenarioText(const std::string& path);

/// Evaluates one number of a scenario file (a literal or an expression, docs/scenario-format.md):
/// returns an empty string and sets `value`, or returns why the text is not a number. NaN and
/// infinities are values here; the reader decides where they are allowed.
std::string evaluateScenarioNumber(const std::string& text, double& value);

/// Limits and physical ranges of the scenario fields (docs/scenario-format.md, "Limits and
/// ranges"); buildScenario enforces them.
inline constexpr int kMaxObstacles = 32;
inline constexpr int kMaxHorizon = 200;   ///< stages
inline constexpr int kMaxSubsteps = 100;  ///< RK4 substeps per stage
inline constexpr int kMaxSolverIterations = 10000;
inline constexpr double kMinDt = 1e-4, kMaxDt = 10.0;           ///< s
inline constexpr double kMaxDuration = 1e5;                     ///< s
inline constexpr double kMaxSamples = 1e5;                      ///< duration / dt
inline constexpr double kMaxPlantSteps = 1e7;                   ///< duration / plant_dt
inline constexpr double kMaxPlantStepsPerSample = 1e4;          ///< dt / plant_dt
inline constexpr double kMaxGravity = 100.0;                    ///< m/s^2, each component
inline constexpr double kMinMass = 1e-3, kMaxMass = 1e4;        ///< kg
inline constexpr double kMinInertia = 1e-9, kMaxInertia = 1e4;  ///< kg m^2, principal moments
inline constexpr double kMinLength = 1e-3, kMaxLength = 100.0;  ///< m, sizes and offsets
inline constexpr double kMaxPosition = 1e3;                 ///< m (rad), poses, obstacle centres, q
inline constexpr double kMaxJointLimit = 1e3;               ///< m, rad; finite joint limits
inline constexpr double kMinSpeed = 1e-6, kMaxSpeed = 1e3;  ///< speed limits
inline constexpr double kMaxNullspaceDamping = 1e3;         ///< 1/s, RobotModel::nullspace_damping
inline constexpr double kMinInput = 1e-6, kMaxInput = 1e6;  ///< u_max (N, N m)
inline constexpr double kMaxInputRate = 1e9;                ///< du_max (per s)
inline constexpr double kMinWeight = 1e-6, kMaxWeight = 1e6;  ///< cost weight entries
}  // namespace cotrans
