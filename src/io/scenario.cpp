#include "cotrans/io/scenario.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "cotrans/io/files.hpp"
#include "cotrans/io/scenario_limits.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "paper_scenario_yaml.hpp"

namespace cotrans {

namespace {

class Checker {
 public:
  explicit Checker(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw ScenarioError(source_ + ": " + path + ": " + what);
  }
  void positive(const std::string& path, double v) const {
    if (!(std::isfinite(v) && v > 0.0)) fail(path, "finite positive value expected, got " + str(v));
  }
  void positiveOrInf(const std::string& path, double v) const {
    if (!(v > 0.0)) fail(path, "positive value (or .inf) expected, got " + str(v));
  }
  void positiveDiagonal(const std::string& path, const Eigen::VectorXd& v, Eigen::Index n,
                        const std::string& what) const {
    if (v.size() != n)
      fail(path, std::to_string(n) + " diagonal entries expected (or one scalar), got " +
                     std::to_string(v.size()));
    for (Eigen::Index k = 0; k < v.size(); ++k)
      if (!(std::isfinite(v(k)) && v(k) > 0.0))
        fail(path + "[" + std::to_string(k) + "]", "finite positive value expected (" + what +
                                                       " must be positive definite), got " +
                                                       str(v(k)));
  }
  /// v in [lo, hi] (finite)
  void range(const std::string& path, double v, double lo, double hi,
             const std::string& unit = "") const {
    if (!(std::isfinite(v) && v >= lo && v <= hi))
      fail(path, "value in [" + str(lo) + ", " + str(hi) + "]" + (unit.empty() ? "" : " " + unit) +
                     " expected, got " + str(v));
  }
  /// v in [lo, hi], or +infinity when inf_ok
  void rangeOrInf(const std::string& path, double v, double lo, double hi,
                  const std::string& unit = "") const {
    if (std::isinf(v) && v > 0) return;
    if (!(v >= lo && v <= hi))
      fail(path, "value in [" + str(lo) + ", " + str(hi) + "]" + (unit.empty() ? "" : " " + unit) +
                     " or .inf expected, got " + str(v));
  }
  void range(const std::string& path, const Eigen::VectorXd& v, double lo, double hi,
             const std::string& unit = "") const {
    for (Eigen::Index k = 0; k < v.size(); ++k)
      range(path + "[" + std::to_string(k) + "]", v(k), lo, hi, unit);
  }
  /// a rigid body's rotational inertia: symmetric, positive definite, principal moments within
  /// [kMinInertia, kMaxInertia] and obeying the triangle inequality (a physical body)
  void inertia(const std::string& path, const Eigen::Matrix3d& I) const {
    if (!I.allFinite() || (I - I.transpose()).norm() > 1e-9 * (1.0 + I.norm()))
      fail(path, "finite symmetric 3 x 3 matrix expected");
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    if (!(ev(0) >= kMinInertia && ev(2) <= kMaxInertia))
      fail(path, "positive definite inertia with principal moments in [" + str(kMinInertia) + ", " +
                     str(kMaxInertia) + "] kg m^2 expected, got " + str(Eigen::VectorXd(ev)));
    if (ev(0) + ev(1) < ev(2) * (1.0 - 1e-9))
      fail(path, "principal moments " + str(Eigen::VectorXd(ev)) +
                     " violate the triangle inequality I1 + I2 >= I3 (no rigid body has them)");
  }
  /// joint limits: lower < upper, each finite within +-kMaxJointLimit or infinite
  void jointLimits(const std::string& path, double lo, double hi) const {
    auto ok = [](double v) { return std::isinf(v) || std::abs(v) <= kMaxJointLimit; };
    if (!(ok(lo) && ok(hi) && lo < hi))
      fail(path, "[lower, upper] with lower < upper, each within +-" + str(kMaxJointLimit) +
                     " or infinite, expected, got [" + str(lo) + ", " + str(hi) + "]");
  }
  static std::string str(double v) {
    std::ostringstream os;
    os.precision(6);
    os << v;
    return os.str();
  }
  static std::string str(const Eigen::VectorXd& v) {
    std::ostringstream os;
    os.precision(6);
    os << "[";
    for (Eigen::Index k = 0; k < v.size(); ++k) os << (k ? ", " : "") << v(k);
    os << "]";
    return os.str();
  }

 private:
  std::string source_;
};

std::string agentPath(std::size_t i) {
  return "agents[" + std::to_string(i) + "]";
}

int countVolumes(const RobotModel& r) {
  int n = 0;
  for (const Link& l : r.links) n += static_cast<int>(l.volumes.size());
  return n;
}

// the link each volume (in agentVolumes order) belongs to
std::vector<std::string> volumeLinks(const RobotModel& r) {
  std::vector<std::string> names;
  for (const Link& l : r.links)
    for (std::size_t k = 0; k < l.volumes.size(); ++k) names.push_back(l.name);
  return names;
}

VecT<double> taskError(const ObjectModel& obj, const VecT<double>& a, const VecT<double>& b) {
  VecT<double> e = a - b;
  for (int r = 0; r < obj.m(); ++r)
    if (obj.taskRow(r) >= 3) e(r) = wrapAngle(e(r));
  return e;
}

void shrink(double& lower, double& upper, double eps) {
  if (std::isfinite(lower)) lower += eps;
  if (std::isfinite(upper)) upper -= eps;
}

RobotModel buildRobot(const AgentSpec& a, double joint_eps) {
  if (a.type == RobotType::kPlanarMobileManipulator) {
    PlanarMobileManipulatorParams p = a.planar;
    shrink(p.a1_lower, p.a1_upper, joint_eps);
    shrink(p.a2_lower, p.a2_upper, joint_eps);
    return makePlanarMobileManipulator(a.name, p);
  }
  FloatingBaseManipulatorParams p = a.floating;
  for (ArmJointSpec& j : p.arm) shrink(j.lower, j.upper, joint_eps);
  return makeFloatingBaseManipulator(a.name, p);
}

void objectPose(const ObjectModel& obj, const VecT<double>& x_O, Eigen::Vector3d& p_O,
                Eigen::Matrix3d& R_O) {
  poseFromObjectCoordinates(obj, x_O, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), p_O,
                            R_O);
}

// every numeric field's range and every count's limit (docs/scenario-format.md, "Limits and
// ranges"): physically meaningful values, and sizes that a run can finish
void checkRanges(const Checker& ck, const ScenarioSpec& spec) {
  const double pi = 3.14159265358979323846;
  ck.range("dt", spec.dt, kMinDt, kMaxDt, "s");
  if (spec.horizon < 1 || spec.horizon > kMaxHorizon)
    ck.fail("horizon", "at least 1 and at most " + std::to_string(kMaxHorizon) +
                           " stages expected, got " + std::to_string(spec.horizon));
  ck.range("duration", spec.duration, spec.dt, kMaxDuration, "s (at least dt)");
  ck.range("plant_dt", spec.plant_dt, kMinDt * 1e-2, spec.dt, "s (at most dt)");
  const double samples = spec.duration / spec.dt;
  if (samples > kMaxSamples)
    ck.fail("duration", "duration / dt = " + Checker::str(samples) +
                            " sampling instants, at most " + Checker::str(kMaxSamples) +
                            " expected");
  if (spec.dt / spec.plant_dt > kMaxPlantStepsPerSample)
    ck.fail("plant_dt", "dt / plant_dt = " + Checker::str(spec.dt / spec.plant_dt) +
                            " plant steps per sampling period, at most " +
                            Checker::str(kMaxPlantStepsPerSample) + " expected");
  if (spec.duration / spec.plant_dt > kMaxPlantSteps)
    ck.fail("plant_dt", "duration / plant_dt = " + Checker::str(spec.duration / spec.plant_dt) +
                            " plant steps, at most " + Checker::str(kMaxPlantSteps) + " expected");
  ck.range("gravity", Eigen::VectorXd(spec.gravity), -kMaxGravity, kMaxGravity, "m/s^2");

  const ObjectSpec& os = spec.object;
  ck.range("object.mass", os.mass, kMinMass, kMaxMass, "kg");
  if (os.size) ck.range("object.size", Eigen::VectorXd(*os.size), kMinLength, kMaxLength, "m");
  ck.inertia("object.inertia", os.inertia);
  ck.range("object.volume.center", Eigen::VectorXd(os.volume.center), -kMaxLength, kMaxLength, "m");
  ck.range("object.volume.semi_axes", Eigen::VectorXd(os.volume.semi_axes), kMinLength, kMaxLength,
           "m");
  ck.range("object.start", Eigen::VectorXd(os.start), -kMaxPosition, kMaxPosition, "(m, rad)");
  ck.range("object.goal", Eigen::VectorXd(os.goal), -kMaxPosition, kMaxPosition, "(m, rad)");

  if (spec.obstacles.size() > static_cast<std::size_t>(kMaxObstacles))
    ck.fail("obstacles", "at most " + std::to_string(kMaxObstacles) + " obstacles expected, got " +
                             std::to_string(spec.obstacles.size()));
  for (std::size_t j = 0; j < spec.obstacles.size(); ++j) {
    const std::string op = "obstacles[" + std::to_string(j) + "]";
    ck.range(op + ".center", Eigen::VectorXd(spec.obstacles[j].center), -kMaxPosition, kMaxPosition,
             "m");
    ck.range(op + ".semi_axes", Eigen::VectorXd(spec.obstacles[j].semi_axes), kMinLength,
             kMaxPosition, "m");
  }

  for (std::size_t i = 0; i < spec.agents.size() && i <= static_cast<std::size_t>(kMaxAgents);
       ++i) {
    const AgentSpec& a = spec.agents[i];
    const std::string rp = agentPath(i) + ".robot";
    if (a.type == RobotType::kPlanarMobileManipulator) {
      const PlanarMobileManipulatorParams& p = a.planar;
      ck.range(rp + ".h", p.h, kMinLength, kMaxLength, "m");
      ck.range(rp + ".l1", p.l1, kMinLength, kMaxLength, "m");
      ck.range(rp + ".l2", p.l2, kMinLength, kMaxLength, "m");
      ck.range(rp + ".base_mass", p.base_mass, kMinMass, kMaxMass, "kg");
      ck.range(rp + ".link_mass", p.link_mass, kMinMass, kMaxMass, "kg");
      ck.range(rp + ".link_radius", p.link_radius, kMinLength, kMaxLength, "m");
      ck.range(rp + ".link_volume_radius", p.link_volume_radius, kMinLength, kMaxLength, "m");
      ck.range(rp + ".base_size", Eigen::VectorXd(p.base_size), kMinLength, kMaxLength, "m");
      ck.range(rp + ".base_volume", Eigen::VectorXd(p.base_volume), kMinLength, kMaxLength, "m");
      ck.jointLimits(rp + ".a1_limits", p.a1_lower, p.a1_upper);
      ck.jointLimits(rp + ".a2_limits", p.a2_lower, p.a2_upper);
      ck.rangeOrInf(rp + ".base_speed_limit", p.base_speed_limit, kMinSpeed, kMaxSpeed);
      ck.rangeOrInf(rp + ".arm_speed_limit", p.arm_speed_limit, kMinSpeed, kMaxSpeed);
    } else {
      const FloatingBaseManipulatorParams& p = a.floating;
      ck.range(rp + ".base_mass", p.base_mass, kMinMass, kMaxMass, "kg");
      ck.inertia(rp + ".base_inertia", p.base_inertia);
      ck.range(rp + ".base_volume", Eigen::VectorXd(p.base_volume), kMinLength, kMaxLength, "m");
      ck.range(rp + ".link_radius", p.link_radius, kMinLength, kMaxLength, "m");
      if (!(p.theta_limit > 0.0 && p.theta_limit < pi / 2))
        ck.fail(rp + ".theta_limit",
                "value in (0, pi/2) rad expected (pi/2 is the Euler-angle singularity), got " +
                    Checker::str(p.theta_limit));
      ck.rangeOrInf(rp + ".arm_speed_limit", p.arm_speed_limit, kMinSpeed, kMaxSpeed);
      ck.range(rp + ".nullspace_damping", p.nullspace_damping, 0.0, kMaxNullspaceDamping, "1/s");
      ck.range(rp + ".nullspace_stiffness", p.nullspace_stiffness, 0.0, kMaxNullspaceDamping,
               "1/s^2");
      if (p.arm.size() > static_cast<std::size_t>(kMaxJoints - 6))
        ck.fail(rp + ".arm",
                "at most " + std::to_string(kMaxJoints - 6) +
                    " arm joints expected (kMaxJoints = " + std::to_string(kMaxJoints) +
                    " with the 6-DOF base), got " + std::to_string(p.arm.size()));
      for (std::size_t k = 0; k < p.arm.size(); ++k) {
        const ArmJointSpec& j = p.arm[k];
        const std::string jp = rp + ".arm[" + std::to_string(k) + "]";
        if (!j.axis.allFinite() || !(j.axis.norm() > 1e-9) || j.axis.norm() > 1e9)
          ck.fail(jp + ".axis", "finite non-zero vector expected");
        ck.range(jp + ".origin.p", Eigen::VectorXd(j.origin.p), -kMaxLength, kMaxLength, "m");
        ck.range(jp + ".length", j.length, kMinLength, kMaxLength, "m");
        ck.range(jp + ".mass", j.mass, kMinMass, kMaxMass, "kg");
        ck.jointLimits(jp + ".limits", j.lower, j.upper);
      }
    }
    const std::string ap = agentPath(i);
    if (a.grasp)
      ck.range(ap + ".grasp.p_EO", Eigen::VectorXd(a.grasp->p_EO), -kMaxLength, kMaxLength, "m");
    if (a.q) ck.range(ap + ".q", Eigen::VectorXd(*a.q), -kMaxPosition, kMaxPosition, "(m, rad)");
    ck.range(ap + ".limits.u_max", a.u_max, kMinInput, kMaxInput, "(N, N m)");
    ck.rangeOrInf(ap + ".limits.du_max", a.du_max, kMinInput, kMaxInputRate, "per s");
  }

  auto weight = [&](const std::string& path, const Eigen::VectorXd& w) {
    for (Eigen::Index k = 0; k < w.size(); ++k)
      if (!(std::isfinite(w(k)) && w(k) >= kMinWeight && w(k) <= kMaxWeight))
        ck.fail(path + "[" + std::to_string(k) + "]",
                "value in [" + Checker::str(kMinWeight) + ", " + Checker::str(kMaxWeight) +
                    "] expected (weights are positive definite and bounded), got " +
                    Checker::str(w(k)));
  };
  weight("weights.Q", spec.Q);
  weight("weights.R", spec.R);
  weight("weights.P", spec.P);
  weight("weights.track", spec.track_weight);
  ck.range("epsilons.terminal", spec.epsilon_terminal, 1e-9, kMaxPosition);
  ck.range("epsilons.det", spec.det_eps, 1e-12, 1e6);
  ck.range("epsilons.joint", spec.joint_eps, 0.0, 1.0, "rad");
  ck.range("epsilons.clearance", spec.clearance, 0.0, 10.0);

  const ControllerSpec& c = spec.controller;
  ck.range("controller.terminal_penalty", c.terminal_penalty, 0.0, kMaxWeight);
  if (c.substeps < 1 || c.substeps > kMaxSubsteps)
    ck.fail("controller.substeps", "integer in [1, " + std::to_string(kMaxSubsteps) +
                                       "] expected, got " + std::to_string(c.substeps));
  ck.range("controller.brake_gain", c.brake_gain, 0.0, 1e3, "1/s");
  ck.range("controller.recovery_penalty", c.recovery_penalty, 1e-6, 1e9);
  ck.range("controller.track_tolerance", c.track_tolerance, 1e-9, kMaxPosition);

  const NlpSolverSettings& v = spec.solver;
  if (v.max_iterations < 1 || v.max_iterations > kMaxSolverIterations)
    ck.fail("solver.max_iterations", "integer in [1, " + std::to_string(kMaxSolverIterations) +
                                         "] expected, got " + std::to_string(v.max_iterations));
  ck.range("solver.tolerance", v.tolerance, 1e-14, 1.0);
  ck.range("solver.constraint_tolerance", v.constraint_tolerance, 1e-14, 1.0);
  ck.range("solver.max_cpu_time_s", v.max_cpu_time_s, 1e-6, 3600.0, "s");
  if (v.print_level < 0 || v.print_level > 12)
    ck.fail("solver.print_level",
            "integer in [0, 12] expected (Ipopt's range), got " + std::to_string(v.print_level));
  ck.range("convergence.position", spec.converged_position, 1e-9, kMaxPosition, "m");
  ck.range("convergence.orientation", spec.converged_orientation, 1e-9, pi, "rad");

  const PlantSpec& p = spec.plant;
  ck.range("plant.mujoco_timestep", p.mujoco_timestep, kMinDt * 1e-2, 1.0, "s");
  if (p.type == "mujoco" && spec.plant_dt / p.mujoco_timestep > kMaxPlantStepsPerSample)
    ck.fail("plant.mujoco_timestep",
            "plant_dt / mujoco_timestep = " + Checker::str(spec.plant_dt / p.mujoco_timestep) +
                " MuJoCo steps per plant step, at most " + Checker::str(kMaxPlantStepsPerSample) +
                " expected");
  ck.range("plant.weld.solref", Eigen::VectorXd(p.weld_solref), 1e-9, 1e3);
  ck.range("plant.joint_damping", p.joint_damping, 0.0, 1e6);
  ck.range("plant.joint_friction", p.joint_friction, 0.0, 1e6);
  ck.range("plant.mismatch.mass_scale", p.mismatch.mass_scale, 1e-3, 1e3);
  ck.range("plant.mismatch.inertia_scale", p.mismatch.inertia_scale, 1e-3, 1e3);
  ck.range("plant.noise.q", p.noise_q, 0.0, 10.0);
  ck.range("plant.noise.qd", p.noise_qd, 0.0, 10.0);
}

}  // namespace

const AgentOcpSettings& Scenario::settingsOf(int i) const {
  if (static_cast<std::size_t>(i) < agent_settings.size())
    return agent_settings[static_cast<std::size_t>(i)];
  return i == 0 ? leader : follower;
}

Scenario buildScenario(const ScenarioSpec& spec, const std::string& source) {
  const Checker ck(source);
  Scenario s;
  s.name = spec.name;
  s.source = source;
  s.spec = spec;
  if (const std::string p = nameProblem(spec.name); !p.empty()) ck.fail("name", p);

  checkRanges(ck, spec);

  // timing
  ck.positive("dt", spec.dt);
  ck.positive("plant_dt", spec.plant_dt);
  ck.positive("plant.mujoco_timestep", spec.plant.mujoco_timestep);
  ck.positive("duration", spec.duration);
  if (spec.horizon < 1)
    ck.fail("horizon", "at least 1 stage expected, got " + std::to_string(spec.horizon));
  const double ratio = spec.dt / spec.plant_dt;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    ck.fail("plant_dt",
            "dt = " + Checker::str(spec.dt) +
                " must be a whole multiple of plant_dt = " + Checker::str(spec.plant_dt));
  if (spec.duration < spec.dt) ck.fail("duration", "at least one sampling period (dt) expected");
  // the step counts are ints: bounded by the limits below (scenario_limits.hpp)
  if (!spec.gravity.allFinite()) ck.fail("gravity", "finite vector expected");
  if (spec.controller.substeps < 1) ck.fail("controller.substeps", "at least 1 expected");
  if (!(spec.controller.terminal_penalty >= 0.0) ||
      !std::isfinite(spec.controller.terminal_penalty))
    ck.fail("controller.terminal_penalty", "finite non-negative value expected");

  // object
  const ObjectSpec& os = spec.object;
  ObjectModel obj;
  obj.name = os.name;
  obj.mass = os.mass;
  obj.inertia = os.inertia;
  obj.volume = os.volume;
  obj.task = os.task;
  obj.gravity = spec.gravity;
  try {
    obj.validate();
  } catch (const std::invalid_argument& e) {
    ck.fail("object", e.what());
  }
  const int m = obj.m();
  if (os.start.size() != m)
    ck.fail("object.start", std::to_string(m) + " task coordinates expected, got " +
                                std::to_string(os.start.size()));
  if (os.goal.size() != m)
    ck.fail("object.goal", std::to_string(m) + " task coordinates expected, got " +
                               std::to_string(os.goal.size()));

  // weights and epsilons
  ck.positiveDiagonal("weights.Q", spec.Q, 2 * m, "Q");
  ck.positiveDiagonal("weights.R", spec.R, m, "R");
  ck.positiveDiagonal("weights.P", spec.P, 2 * m, "P");
  ck.positiveDiagonal("weights.track", spec.track_weight, 2 * m, "the tracking weight");
  ck.positive("epsilons.terminal", spec.epsilon_terminal);
  ck.positive("epsilons.det", spec.det_eps);
  if (!(spec.joint_eps >= 0.0) || !std::isfinite(spec.joint_eps))
    ck.fail("epsilons.joint", "finite non-negative value expected");
  if (!(spec.controller.speed_margin >= 0.0 && spec.controller.speed_margin < 1.0))
    ck.fail("controller.speed_margin", "a value in [0, 1) expected");
  if (!(spec.controller.follower_input_margin >= 0.0 &&
        spec.controller.follower_input_margin < 1.0))
    ck.fail("controller.follower_input_margin", "a value in [0, 1) expected");
  if (!(spec.controller.position_margin >= 0.0 && spec.controller.position_margin <= 0.5))
    ck.fail("controller.position_margin", "a value in [0, 0.5] (rad or m) expected");
  if (!(spec.controller.det_margin >= 0.0 && spec.controller.det_margin <= 10.0))
    ck.fail("controller.det_margin", "a value in [0, 10] expected");
  if (!(spec.controller.brake_gain >= 0.0) || !std::isfinite(spec.controller.brake_gain))
    ck.fail("controller.brake_gain", "finite non-negative value expected");
  if (!(spec.controller.disturbance_gain >= 0.0 && spec.controller.disturbance_gain <= 1.0))
    ck.fail("controller.disturbance_gain", "value in [0, 1] expected");
  if (!(spec.controller.track_tolerance > 0.0))
    ck.fail("controller.track_tolerance", "positive value expected");
  if (!(spec.clearance >= 0.0) || !std::isfinite(spec.clearance))
    ck.fail("epsilons.clearance", "finite non-negative value expected");
  ck.positive("convergence.position", spec.converged_position);
  ck.positive("convergence.orientation", spec.converged_orientation);
  if (spec.solver.max_iterations < 1) ck.fail("solver.max_iterations", "at least 1 expected");
  ck.positive("solver.tolerance", spec.solver.tolerance);
  ck.positive("solver.constraint_tolerance", spec.solver.constraint_tolerance);
  ck.positive("solver.max_cpu_time_s", spec.solver.max_cpu_time_s);

  // agents
  const int N = static_cast<int>(spec.agents.size());
  if (N < kMinAgents || N > kMaxAgents)
    ck.fail("agents", "between " + std::to_string(kMinAgents) + " and " +
                          std::to_string(kMaxAgents) + " agents expected, got " +
                          std::to_string(N));
  s.team.object = obj;
  double share_sum = 0.0;
  for (std::size_t i = 0; i < spec.agents.size(); ++i) {
    const AgentSpec& a = spec.agents[i];
    const std::string ap = agentPath(i);
    if (a.name.empty()) ck.fail(ap + ".name", "non-empty string expected");
    for (std::size_t j = 0; j < i; ++j)
      if (spec.agents[j].name == a.name)
        ck.fail(ap + ".name", "'" + a.name + "' is also the name of " + agentPath(j));
    RobotModel r;
    try {
      r = buildRobot(a, spec.joint_eps);
    } catch (const std::invalid_argument& e) {
      ck.fail(ap + ".robot", e.what());
    }
    r.gravity = spec.gravity;
    if (r.task != obj.task)
      ck.fail(ap + ".robot.type", "the robot's task space differs from object.task");
    if (a.u_max.size() != m)
      ck.fail(ap + ".limits.u_max", std::to_string(m) + " entries expected (or one scalar), got " +
                                        std::to_string(a.u_max.size()));
    for (Eigen::Index k = 0; k < a.u_max.size(); ++k)
      ck.positive(ap + ".limits.u_max[" + std::to_string(k) + "]", a.u_max(k));
    ck.positiveOrInf(ap + ".limits.du_max", a.du_max);
    if (!(a.load_share > 0.0 && a.load_share <= 1.0))
      ck.fail(ap + ".load_share", "value in (0, 1] expected, got " + Checker::str(a.load_share));
    share_sum += a.load_share;

    // start configuration and grasp
    RobotData d(r);
    Eigen::Vector3d p_O;
    Eigen::Matrix3d R_O;
    objectPose(obj, os.start, p_O, R_O);
    Grasp g;
    VecJ<double> q;
    if (a.q) {
      q = *a.q;
      if (q.size() != r.nq())
        ck.fail(ap + ".q", std::to_string(r.nq()) + " joint positions expected, got " +
                               std::to_string(q.size()));
      for (int k = 0; k < r.nq(); ++k) {
        const Joint& jt = r.joints[static_cast<std::size_t>(k)];
        if (!(q(k) >= jt.lower && q(k) <= jt.upper))
          ck.fail(ap + ".q[" + std::to_string(k) + "]",
                  "joint " + jt.name + " = " + Checker::str(q(k)) + " is outside its limits [" +
                      Checker::str(jt.lower) + ", " + Checker::str(jt.upper) + "]");
      }
    }
    if (a.grasp) {
      g = *a.grasp;
      if (!g.p_EO.allFinite()) ck.fail(ap + ".grasp.p_EO", "finite vector expected");
    } else {
      if (!a.q) ck.fail(ap, "give q, grasp or both (the grasp is derived from q)");
      forwardKinematics(r, d, q);
      g.R_EO = d.R_E.transpose() * R_O;
      g.p_EO = d.R_E.transpose() * (p_O - d.p_E);
    }
    if (!a.q) {
      const IkResult ik = inverseKinematics(r, obj, g, p_O, R_O, jointRangeMidpoint(r), d);
      if (!ik.converged || !ik.within_limits)
        ck.fail(ap + ".q", "inverse kinematics of object.start failed (residual " +
                               Checker::str(ik.residual) + ", within joint limits: " +
                               (ik.within_limits ? "yes" : "no") + "); give q explicitly");
      q = ik.q;
    }
    // an over-actuated robot's null-space controller holds its arm near the start posture
    if (r.nq() > r.m()) r.nullspace_posture = q;
    s.team.robots.push_back(r);
    s.team.grasps.push_back(g);
    CoupledAgentModel cm;
    cm.robot = r;
    cm.object = obj;
    cm.grasp = g;
    cm.c = a.load_share;
    s.agents.push_back(cm);
    s.q0.push_back(q);
  }
  if (std::abs(share_sum - 1.0) > 1e-9)
    ck.fail("agents[*].load_share",
            "load shares must sum to 1, they sum to " + Checker::str(share_sum));
  try {
    s.team.validate();
    validateLoadShares(s.agents);
  } catch (const std::invalid_argument& e) {
    ck.fail("agents", e.what());
  }

  // the start: grasps agree, reachable goal, no singularity, no collision
  std::vector<std::vector<WorldEllipsoid<double>>> vols(spec.agents.size());
  std::vector<VecT<double>> x_Oi(spec.agents.size());
  for (std::size_t i = 0; i < spec.agents.size(); ++i) {
    const std::string ap = agentPath(i);
    const CoupledAgentModel& a = s.agents[i];
    RobotData d(a.robot);
    forwardKinematics(a.robot, d, s.q0[i]);
    computeJacobian(a.robot, d);
    GraspKinematicsTpl<double> gk;
    computeGraspKinematics(a.robot, obj, a.grasp, d, VecJ<double>::Zero(a.nq()), gk);
    x_Oi[i] = gk.x_O;
    const double dev = taskError(obj, gk.x_O, os.start).norm();
    if (!(dev <= kGraspTolerance)) {
      std::string what = "the object pose from this agent's kinematics at its start q is " +
                         Checker::str(gk.x_O) + ", object.start is " + Checker::str(os.start);
      if (i > 0) what += ", agents[0] sees " + Checker::str(x_Oi[0]);
      ck.fail(ap + ".grasp", what + " (discrepancy " + Checker::str(dev) + " > " +
                                 Checker::str(kGraspTolerance) + ")");
    }
    const double det = std::abs(manipulabilityDeterminant(d));
    if (!(det > spec.det_eps))
      ck.fail(ap + ".q",
              "the start configuration is singular: |det(J J^T)| = " + Checker::str(det) +
                  " <= epsilons.det = " + Checker::str(spec.det_eps));
    Eigen::Vector3d p_goal;
    Eigen::Matrix3d R_goal;
    objectPose(obj, os.goal, p_goal, R_goal);
    const IkResult ik = inverseKinematics(a.robot, obj, a.grasp, p_goal, R_goal, s.q0[i], d);
    if (!ik.converged || !ik.within_limits)
      ck.fail("object.goal", ap + " (" + a.robot.name +
                                 ") cannot reach the goal inside its joint limits (residual " +
                                 Checker::str(ik.residual) + ")");
    forwardKinematics(a.robot, d, s.q0[i]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> v;
    const int nv = agentVolumes(a.robot, d, v);
    vols[i].assign(v.begin(), v.begin() + nv);
  }
  Eigen::Vector3d p_O;
  Eigen::Matrix3d R_O;
  objectPose(obj, os.start, p_O, R_O);
  const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
  for (std::size_t j = 0; j < spec.obstacles.size(); ++j) {
    const std::string op = "obstacles[" + std::to_string(j) + "]";
    const Ellipsoid& o = spec.obstacles[j];
    if (!o.center.allFinite()) ck.fail(op + ".center", "finite vector expected");
    for (int k = 0; k < 3; ++k)
      ck.positive(op + ".semi_axes[" + std::to_string(k) + "]", o.semi_axes(k));
    const WorldEllipsoid<double> ow = toWorld<double>(o);
    const double so = ellipsoidSeparation<double>(ov, ow);
    if (!(so > 0.0))
      ck.fail(op, "the object (" + obj.name + ") starts inside this obstacle (separation " +
                      Checker::str(so) + ")");
    for (std::size_t i = 0; i < vols.size(); ++i) {
      const std::vector<std::string> links = volumeLinks(s.team.robots[i]);
      for (std::size_t k = 0; k < vols[i].size(); ++k) {
        const double sv = ellipsoidSeparation<double>(vols[i][k], ow);
        if (!(sv > 0.0))
          ck.fail(op, agentPath(i) + " (" + s.team.robots[i].name + ") starts inside this " +
                          "obstacle: volume of link '" + links[k] + "' (separation " +
                          Checker::str(sv) + ")");
      }
    }
  }
  for (std::size_t a = 0; a < vols.size(); ++a)
    for (std::size_t b = a + 1; b < vols.size(); ++b) {
      const std::vector<std::string> la = volumeLinks(s.team.robots[a]);
      const std::vector<std::string> lb = volumeLinks(s.team.robots[b]);
      for (std::size_t ka = 0; ka < vols[a].size(); ++ka)
        for (std::size_t kb = 0; kb < vols[b].size(); ++kb) {
          const double sv = ellipsoidSeparation<double>(vols[a][ka], vols[b][kb]);
          if (!(sv > 0.0))
            ck.fail(agentPath(b), "overlaps " + agentPath(a) + " at the start: link '" + lb[kb] +
                                      "' against link '" + la[ka] + "' (separation " +
                                      Checker::str(sv) + ")");
        }
    }

  s.x_des = os.goal;
  s.obstacles = spec.obstacles;
  s.dt = spec.dt;
  s.duration = spec.duration;
  s.plant_dt = spec.plant_dt;
  s.solver = spec.solver;
  s.converged_position = spec.converged_position;
  s.converged_orientation = spec.converged_orientation;

  // per-agent OCP settings with the counts derived from the team
  int total_volumes = 0;
  for (const RobotModel& r : s.team.robots) total_volumes += countVolumes(r);
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const AgentSpec& a = spec.agents[ui];
    AgentOcpSettings o;
    o.role = i == 0 ? AgentRole::kLeader : AgentRole::kFollower;
    o.horizon = spec.horizon;
    o.dt = spec.dt;
    o.substeps = spec.controller.substeps;
    o.Q = spec.Q;
    o.R = spec.R;
    o.P = spec.P;
    o.terminal = spec.controller.terminal;
    o.epsilon_terminal = spec.epsilon_terminal;
    o.terminal_penalty = spec.controller.terminal_penalty;
    o.u_max = a.u_max;
    o.du_max = a.du_max;
    o.det_eps = spec.det_eps;
    o.clearance = spec.clearance;
    o.speed_margin = spec.controller.speed_margin;
    o.position_margin = spec.controller.position_margin;
    o.det_margin = spec.controller.det_margin;
    o.brake_gain = spec.controller.brake_gain;
    o.recovery = spec.controller.recovery;
    o.recovery_penalty = spec.controller.recovery_penalty;
    o.track_tolerance = spec.controller.track_tolerance;
    o.track_weight = spec.track_weight;
    o.gravity_compensated_cost = spec.controller.gravity_compensated_cost;
    o.lqr_terminal_weight = spec.controller.lqr_terminal_weight;
    o.num_obstacles = static_cast<int>(spec.obstacles.size());
    o.num_other_volumes = total_volumes - countVolumes(s.team.robots[ui]);
    if (i == 0) {
      if (spec.controller.carry_follower_volumes)
        o.num_attached_volumes = total_volumes - countVolumes(s.team.robots[0]);
      if (spec.controller.bound_follower_joints)
        for (int l = 1; l < N; ++l) {
          const RobotModel& rl = s.team.robots[static_cast<std::size_t>(l)];
          Eigen::VectorXd lo(rl.nq()), hi(rl.nq());
          for (int j = 0; j < rl.nq(); ++j) {
            lo(j) = rl.joints[static_cast<std::size_t>(j)].lower;
            hi(j) = rl.joints[static_cast<std::size_t>(j)].upper;
          }
          o.follower_q_lower.push_back(lo);
          o.follower_q_upper.push_back(hi);
        }
      if (spec.controller.bound_follower_arm_speeds)
        for (int l = 1; l < N; ++l)
          o.follower_arm_speed_limits.push_back(
              s.team.robots[static_cast<std::size_t>(l)].arm_speed_limit);
      const bool any_follower_rows =
          spec.controller.bound_follower_joints || spec.controller.bound_follower_arm_speeds ||
          spec.controller.bound_follower_singularity || spec.controller.bound_follower_inputs;
      if (spec.controller.exact_follower_kinematics && any_follower_rows && N > 1)
        o.follower_models.assign(s.agents.begin() + 1, s.agents.end());
      o.bound_follower_singularity = spec.controller.bound_follower_singularity &&
                                     spec.controller.exact_follower_kinematics && N > 1;
      if (spec.controller.bound_follower_inputs && spec.controller.exact_follower_kinematics)
        for (int l = 1; l < N; ++l)
          o.follower_u_max.push_back(spec.agents[static_cast<std::size_t>(l)].u_max);
      o.follower_input_margin = spec.controller.follower_input_margin;
    }
    s.agent_settings.push_back(o);
  }
  s.leader = s.agent_settings[0];
  s.follower = s.agent_settings[1];
  return s;
}

const char* paperScenarioYaml() {
  return kPaperScenarioYaml;
}

Scenario paperScenario() {
  return loadScenarioString(kPaperScenarioYaml, "scenarios/paper.yaml (built in)");
}

}  // namespace cotrans
