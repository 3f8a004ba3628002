// Limits and physical ranges of the fields of a transport problem and a scenario
// (docs/scenario-format.md, "Limits and ranges"): physically meaningful values, and sizes that a
// run can finish.
#pragma once

namespace cotrans {

/// The team sizes a problem may have.
inline constexpr int kMinAgents = 2;
inline constexpr int kMaxAgents = 16;
/// Tolerance on the disagreement of the agents' object poses at the start.
inline constexpr double kGraspTolerance = 1e-6;

/// Limits and physical ranges of the scenario fields (docs/scenario-format.md, "Limits and
/// ranges"); buildTransportProblem and buildScenario enforce them.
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
inline constexpr double kMaxPassiveDamping = 1e4;  ///< N m s/rad, RobotModel::passive_damping
inline constexpr double kMinInput = 1e-6, kMaxInput = 1e6;    ///< u_max (N, N m)
inline constexpr double kMaxInputRate = 1e9;                  ///< du_max (per s)
inline constexpr double kMinWeight = 1e-6, kMaxWeight = 1e6;  ///< cost weight entries

/// Buoyancy (docs/model.md, "Buoyancy"): fluid.density (mercury: 13 534 kg/m^3) and the volume
/// one link displaces.
inline constexpr double kMaxFluidDensity = 2e4;     ///< kg/m^3
inline constexpr double kMaxBuoyancyVolume = 10.0;  ///< m^3
}  // namespace cotrans
