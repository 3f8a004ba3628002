#include "cotrans/problem/transport_problem.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cotrans/common/text.hpp"
#include "cotrans/model/constraints.hpp"

namespace cotrans {

namespace {

// the link each volume (in agentVolumes order) belongs to
std::vector<std::string> volumeLinks(const RobotModel& r) {
  std::vector<std::string> names;
  for (const Link& l : r.links)
    for (std::size_t k = 0; k < l.volumes.size(); ++k) names.push_back(l.name);
  return names;
}

void shrink(double& lower, double& upper, double eps) {
  if (std::isfinite(lower)) lower += eps;
  if (std::isfinite(upper)) upper -= eps;
}

// the robot of agent `a`: a preset through its factory (arm joint limits shrunk by joint_eps),
// a chain as given (its arm joints' limits shrunk the same way), named after the agent, with the
// object's task when it gives none; validated (std::invalid_argument naming the field)
RobotModel buildRobot(const AgentSpec& a, double joint_eps,
                      const std::vector<TaskComponent>& task) {
  if (a.type == RobotType::kPlanarMobileManipulator) {
    PlanarMobileManipulatorParams p = a.planar;
    shrink(p.a1_lower, p.a1_upper, joint_eps);
    shrink(p.a2_lower, p.a2_upper, joint_eps);
    return makePlanarMobileManipulator(a.name, p);
  }
  if (a.type == RobotType::kFloatingBaseManipulator) {
    FloatingBaseManipulatorParams p = a.floating;
    for (ArmJointSpec& j : p.arm) shrink(j.lower, j.upper, joint_eps);
    return makeFloatingBaseManipulator(a.name, p);
  }
  RobotModel r = a.chain;
  r.name = a.name;
  if (r.task.empty()) r.task = task;
  for (int k : r.arm_joints)
    if (k >= 0 && k < r.nq()) {
      Joint& j = r.joints[static_cast<std::size_t>(k)];
      shrink(j.lower, j.upper, joint_eps);
    }
  r.validate();
  return r;
}

// the agent's joint input bounds (AgentSpec::tau_max, dtau_max: one per joint or one for
// all) onto its robot's joints
void applyJointInputBounds(const SpecChecker& ck, const std::string& ap, const AgentSpec& a,
                           RobotModel& r) {
  const int n = r.nq();
  auto apply = [&](const Eigen::VectorXd& v, const std::string& field, double Joint::*bound) {
    if (v.size() == 0) return;
    const std::string path = ap + ".limits." + field;
    if (v.size() != 1 && v.size() != n)
      ck.fail(path, std::to_string(n) + " entries (one per joint) or one expected, got " +
                        std::to_string(v.size()));
    for (int k = 0; k < n; ++k) {
      const double b = v(v.size() == 1 ? 0 : k);
      ck.positiveOrInf(path + "[" + std::to_string(v.size() == 1 ? 0 : k) + "]", b);
      r.joints[static_cast<std::size_t>(k)].*bound = b;
    }
  };
  apply(a.tau_max, "tau_max", &Joint::effort_limit);
  apply(a.dtau_max, "dtau_max", &Joint::effort_rate_limit);
}

void objectPose(const ObjectModel& obj, const VecT<double>& x_O, Eigen::Vector3d& p_O,
                Eigen::Matrix3d& R_O) {
  poseFromObjectCoordinates(obj, x_O, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), p_O,
                            R_O);
}

// the logical checks of the timing, weights and epsilons beyond their ranges
void checkTimingAndWeights(const SpecChecker& ck, const ProblemSpec& spec, int m) {
  if (spec.horizon < 1)
    ck.fail("horizon", "at least 1 stage expected, got " + std::to_string(spec.horizon));
  if (!spec.gravity.allFinite()) ck.fail("gravity", "finite vector expected");
  ck.positiveDiagonal("weights.Q", spec.Q, 2 * m, "Q");
  ck.positiveDiagonal("weights.R", spec.R, m, "R");
  ck.positiveDiagonal("weights.P", spec.P, 2 * m, "P");
  ck.positiveDiagonal("weights.track", spec.track_weight, 2 * m, "the tracking weight");
  ck.positive("epsilons.terminal", spec.epsilon_terminal);
  ck.positive("epsilons.det", spec.det_eps);
  if (!(spec.joint_eps >= 0.0) || !std::isfinite(spec.joint_eps))
    ck.fail("epsilons.joint", "finite non-negative value expected");
  if (!(spec.clearance >= 0.0) || !std::isfinite(spec.clearance))
    ck.fail("epsilons.clearance", "finite non-negative value expected");
  ck.positive("convergence.position", spec.converged_position);
  ck.positive("convergence.orientation", spec.converged_orientation);
}

// the object model of the description
ObjectModel buildObject(const SpecChecker& ck, const ProblemSpec& spec) {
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
  return obj;
}

// the grasp of an agent that gives q but no grasp: the object's start pose in its end-effector
// frame, range-checked as a given grasp's p_EO (checkProblemRanges), since the effective scenario
// writes it out
Grasp derivedGrasp(const SpecChecker& ck, const std::string& ap, const RobotModel& r, RobotData& d,
                   const VecJ<double>& q, const Eigen::Vector3d& p_O, const Eigen::Matrix3d& R_O) {
  forwardKinematics(r, d, q);
  Grasp g;
  g.R_EO = d.R_E.transpose() * R_O;
  g.p_EO = d.R_E.transpose() * (p_O - d.p_E);
  if (!(g.p_EO.cwiseAbs().maxCoeff() <= kMaxLength))
    ck.fail(ap + ".q", "the grasp derived from q and object.start puts the object " +
                           SpecChecker::str(g.p_EO.norm()) +
                           " m from the end effector (at most 100 m along each axis)");
  return g;
}

// the team: robots, grasps, start configurations (by inverse kinematics where not given), load
// shares
void buildTeam(const SpecChecker& ck, const ProblemSpec& spec, const ObjectModel& obj,
               TeamModel& team, std::vector<CoupledAgentModel>& agents,
               std::vector<VecJ<double>>& q0) {
  const ObjectSpec& os = spec.object;
  const int m = obj.m();
  team.object = obj;
  const int N = static_cast<int>(spec.agents.size());
  if (N < kMinAgents || N > kMaxAgents)
    ck.fail("agents", "between " + std::to_string(kMinAgents) + " and " +
                          std::to_string(kMaxAgents) + " agents expected, got " +
                          std::to_string(N));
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
      r = buildRobot(a, spec.joint_eps, obj.task);
    } catch (const std::invalid_argument& e) {
      ck.fail(ap + ".robot", e.what());
    }
    applyJointInputBounds(ck, ap, a, r);
    r.gravity = spec.gravity;
    r.fluid_density = spec.fluid_density;
    if (r.task != obj.task)
      ck.fail(ap + (a.type == RobotType::kChain ? ".robot.task" : ".robot.type"),
              "the robot's task space differs from object.task");
    if (a.u_max.size() != m)
      ck.fail(ap + ".limits.u_max", std::to_string(m) + " entries expected (or one scalar), got " +
                                        std::to_string(a.u_max.size()));
    for (Eigen::Index k = 0; k < a.u_max.size(); ++k)
      ck.positive(ap + ".limits.u_max[" + std::to_string(k) + "]", a.u_max(k));
    ck.positiveOrInf(ap + ".limits.du_max", a.du_max);
    if (!(a.load_share > 0.0 && a.load_share <= 1.0))
      ck.fail(ap + ".load_share",
              "value in (0, 1] expected, got " + SpecChecker::str(a.load_share));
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
                  "joint " + jt.name + " = " + SpecChecker::str(q(k)) + " is outside its limits [" +
                      SpecChecker::str(jt.lower) + ", " + SpecChecker::str(jt.upper) + "]");
      }
    }
    if (a.grasp) {
      g = *a.grasp;
      if (!g.p_EO.allFinite()) ck.fail(ap + ".grasp.p_EO", "finite vector expected");
    } else {
      if (!a.q) ck.fail(ap, "give q, grasp or both (the grasp is derived from q)");
      g = derivedGrasp(ck, ap, r, d, q, p_O, R_O);
    }
    if (!a.q) {
      const IkResult ik = inverseKinematics(r, obj, g, p_O, R_O, jointRangeMidpoint(r), d);
      if (!ik.converged || !ik.within_limits)
        ck.fail(ap + ".q", "inverse kinematics of object.start failed (residual " +
                               SpecChecker::str(ik.residual) + ", within joint limits: " +
                               (ik.within_limits ? "yes" : "no") + "); give q explicitly");
      q = ik.q;
    }
    // an over-actuated robot's null-space controller holds its arm near the start posture
    if (r.nq() > r.m()) r.nullspace_posture = q;
    team.robots.push_back(r);
    team.grasps.push_back(g);
    CoupledAgentModel cm;
    cm.robot = r;
    cm.object = obj;
    cm.grasp = g;
    cm.c = a.load_share;
    agents.push_back(cm);
    q0.push_back(q);
  }
  if (std::abs(share_sum - 1.0) > 1e-9)
    ck.fail("agents[*].load_share",
            "load shares must sum to 1, they sum to " + SpecChecker::str(share_sum));
  try {
    team.validate();
    validateLoadShares(agents);
  } catch (const std::invalid_argument& e) {
    ck.fail("agents", e.what());
  }
}

// the start: the agents' grasps agree on the object's pose, every agent reaches the goal inside
// its joint limits, no start configuration is singular, nothing starts in collision
void checkStart(const SpecChecker& ck, const ProblemSpec& spec, const ObjectModel& obj,
                const TeamModel& team, const std::vector<CoupledAgentModel>& agents,
                const std::vector<VecJ<double>>& q0) {
  const ObjectSpec& os = spec.object;
  std::vector<std::vector<WorldEllipsoid<double>>> vols(spec.agents.size());
  std::vector<VecT<double>> x_Oi(spec.agents.size());
  for (std::size_t i = 0; i < spec.agents.size(); ++i) {
    const std::string ap = agentPath(i);
    const CoupledAgentModel& a = agents[i];
    RobotData d(a.robot);
    forwardKinematics(a.robot, d, q0[i]);
    computeJacobian(a.robot, d);
    GraspKinematicsTpl<double> gk;
    computeGraspKinematics(a.robot, obj, a.grasp, d, VecJ<double>::Zero(a.nq()), gk);
    x_Oi[i] = gk.x_O;
    const double dev = objectTaskError(obj.task, gk.x_O, os.start).norm();
    if (!(dev <= kGraspTolerance)) {
      std::string what = "the object pose from this agent's kinematics at its start q is " +
                         SpecChecker::str(gk.x_O) + ", object.start is " +
                         SpecChecker::str(os.start);
      if (i > 0) what += ", agents[0] sees " + SpecChecker::str(x_Oi[0]);
      ck.fail(ap + ".grasp", what + " (discrepancy " + SpecChecker::str(dev) + " > " +
                                 SpecChecker::str(kGraspTolerance) + ")");
    }
    const double det = std::abs(manipulabilityDeterminant(d));
    if (!(det > spec.det_eps))
      ck.fail(ap + ".q",
              "the start configuration is singular: |det(J J^T)| = " + SpecChecker::str(det) +
                  " <= epsilons.det = " + SpecChecker::str(spec.det_eps));
    if (const auto r = goalReachable(a, q0[i], os.goal, ap)) ck.fail("object.goal", r->detail);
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
                      SpecChecker::str(so) + ")");
    for (std::size_t i = 0; i < vols.size(); ++i) {
      const std::vector<std::string> links = volumeLinks(team.robots[i]);
      for (std::size_t k = 0; k < vols[i].size(); ++k) {
        const double sv = ellipsoidSeparation<double>(vols[i][k], ow);
        if (!(sv > 0.0))
          ck.fail(op, agentPath(i) + " (" + team.robots[i].name + ") starts inside this " +
                          "obstacle: volume of link '" + links[k] + "' (separation " +
                          SpecChecker::str(sv) + ")");
      }
    }
  }
  for (std::size_t a = 0; a < vols.size(); ++a)
    for (std::size_t b = a + 1; b < vols.size(); ++b) {
      const std::vector<std::string> la = volumeLinks(team.robots[a]);
      const std::vector<std::string> lb = volumeLinks(team.robots[b]);
      for (std::size_t ka = 0; ka < vols[a].size(); ++ka)
        for (std::size_t kb = 0; kb < vols[b].size(); ++kb) {
          const double sv = ellipsoidSeparation<double>(vols[a][ka], vols[b][kb]);
          if (!(sv > 0.0))
            ck.fail(agentPath(b), "overlaps " + agentPath(a) + " at the start: link '" + lb[kb] +
                                      "' against link '" + la[ka] + "' (separation " +
                                      SpecChecker::str(sv) + ")");
        }
    }
}

void checkPlanarRanges(const SpecChecker& ck, const std::string& rp,
                       const PlanarMobileManipulatorParams& p) {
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
}

void checkFloatingRanges(const SpecChecker& ck, const std::string& rp,
                         const FloatingBaseManipulatorParams& p) {
  const double pi = 3.14159265358979323846;
  ck.range(rp + ".base_mass", p.base_mass, kMinMass, kMaxMass, "kg");
  ck.inertia(rp + ".base_inertia", p.base_inertia);
  ck.range(rp + ".base_volume", Eigen::VectorXd(p.base_volume), kMinLength, kMaxLength, "m");
  ck.range(rp + ".link_radius", p.link_radius, kMinLength, kMaxLength, "m");
  if (!(p.theta_limit > 0.0 && p.theta_limit < pi / 2))
    ck.fail(rp + ".theta_limit",
            "value in (0, pi/2) rad expected (pi/2 is the Euler-angle singularity), got " +
                SpecChecker::str(p.theta_limit));
  ck.rangeOrInf(rp + ".arm_speed_limit", p.arm_speed_limit, kMinSpeed, kMaxSpeed);
  ck.range(rp + ".nullspace_damping", p.nullspace_damping, 0.0, kMaxNullspaceDamping, "1/s");
  ck.range(rp + ".nullspace_stiffness", p.nullspace_stiffness, 0.0, kMaxNullspaceDamping, "1/s^2");
  if (p.arm.size() > static_cast<std::size_t>(kMaxJoints - 6))
    ck.fail(rp + ".arm", "at most " + std::to_string(kMaxJoints - 6) +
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
    ck.range(jp + ".buoyancy_volume", j.buoyancy_volume, 0.0, kMaxBuoyancyVolume, "m^3");
  }
  ck.range(rp + ".base_buoyancy.volume", p.base_buoyancy_volume, 0.0, kMaxBuoyancyVolume, "m^3");
  ck.range(rp + ".base_buoyancy.center", Eigen::VectorXd(p.base_buoyancy_center), -kMaxLength,
           kMaxLength, "m");
}

// the ranges of a chain's link at path `lp` (mass 0: a massless link, zero inertia)
void checkLinkRanges(const SpecChecker& ck, const std::string& lp, const Link& l) {
  if (l.mass != 0.0) ck.range(lp + ".mass", l.mass, kMinMass, kMaxMass, "kg (or 0: massless)");
  ck.range(lp + ".com", Eigen::VectorXd(l.com), -kMaxLength, kMaxLength, "m");
  if (l.mass != 0.0)
    ck.inertia(lp + ".inertia", l.inertia);
  else if (!l.inertia.isZero(0.0))
    ck.fail(lp + ".inertia", "zero inertia expected for a massless link (mass 0)");
  ck.range(lp + ".buoyancy.volume", l.buoyancy_volume, 0.0, kMaxBuoyancyVolume, "m^3");
  ck.range(lp + ".buoyancy.center", Eigen::VectorXd(l.buoyancy_center), -kMaxLength, kMaxLength,
           "m");
  if (l.mass == 0.0 && l.buoyancy_volume > 0.0)
    ck.fail(lp + ".buoyancy", "a massless link displaces no fluid (give the next link's body it)");
  for (std::size_t e = 0; e < l.volumes.size(); ++e) {
    const std::string vp = lp + ".volumes[" + std::to_string(e) + "]";
    ck.range(vp + ".center", Eigen::VectorXd(l.volumes[e].center), -kMaxLength, kMaxLength, "m");
    ck.range(vp + ".semi_axes", Eigen::VectorXd(l.volumes[e].semi_axes), kMinLength, kMaxLength,
             "m");
  }
}

// the ranges and counts of a chain description at path `rp` (agents[i].robot); its consistency
// (unit axes, rotations, the task rows) is RobotModel::validate's
void checkChainRanges(const SpecChecker& ck, const std::string& rp, const RobotModel& c) {
  if (c.joints.empty() || c.joints.size() > static_cast<std::size_t>(kMaxJoints))
    ck.fail(rp + ".joints", "between 1 and " + std::to_string(kMaxJoints) +
                                " joints expected (kMaxJoints), got " +
                                std::to_string(c.joints.size()));
  if (c.links.size() != c.joints.size())
    ck.fail(rp + ".joints", "one link per joint expected (" + std::to_string(c.joints.size()) +
                                " joints, " + std::to_string(c.links.size()) + " links)");
  int volumes = 0;
  for (std::size_t k = 0; k < c.joints.size(); ++k) {
    const Joint& j = c.joints[k];
    const std::string jp = rp + ".joints[" + std::to_string(k) + "]";
    ck.range(jp + ".origin.p", Eigen::VectorXd(j.origin.p), -kMaxLength, kMaxLength, "m");
    ck.jointLimits(jp + ".limits", j.lower, j.upper);
    ck.rangeOrInf(jp + ".velocity_limit", j.velocity_limit, kMinSpeed, kMaxSpeed);
    checkLinkRanges(ck, jp + ".link", c.links[k]);
    volumes += static_cast<int>(c.links[k].volumes.size());
  }
  if (volumes > kMaxVolumes)
    ck.fail(rp + ".joints", "at most " + std::to_string(kMaxVolumes) +
                                " link volumes in all expected, got " + std::to_string(volumes));
  ck.range(rp + ".ee.p", Eigen::VectorXd(c.ee.p), -kMaxLength, kMaxLength, "m");
  for (std::size_t k = 0; k < c.arm_joints.size(); ++k) {
    const int a = c.arm_joints[k];
    const std::string p = rp + ".arm_joints[" + std::to_string(k) + "]";
    if (a < 0 || a >= c.nq())
      ck.fail(p, "joint index in [0, " + std::to_string(c.nq()) + ") expected, got " +
                     std::to_string(a));
    for (std::size_t l = 0; l < k; ++l)
      if (c.arm_joints[l] == a) ck.fail(p, "joint listed twice");
  }
  ck.rangeOrInf(rp + ".arm_speed_limit", c.arm_speed_limit, kMinSpeed, kMaxSpeed);
  ck.range(rp + ".nullspace_damping", c.nullspace_damping, 0.0, kMaxNullspaceDamping, "1/s");
  ck.range(rp + ".nullspace_stiffness", c.nullspace_stiffness, 0.0, kMaxNullspaceDamping, "1/s^2");
  ck.range(rp + ".passive_damping", c.passive_damping, 0.0, kMaxPassiveDamping, "N m s/rad");
}

}  // namespace

std::string agentPath(std::size_t i) {
  return "agents[" + std::to_string(i) + "]";
}

RobotModel robotChainOf(const AgentSpec& a) {
  switch (a.type) {
    case RobotType::kPlanarMobileManipulator:
      return makePlanarMobileManipulator(a.name, a.planar);
    case RobotType::kFloatingBaseManipulator:
      return makeFloatingBaseManipulator(a.name, a.floating);
    case RobotType::kChain:
      break;
  }
  return a.chain;
}

void expandRobotPresets(ProblemSpec& spec) {
  for (AgentSpec& a : spec.agents) {
    if (a.type == RobotType::kChain) continue;
    a.chain = robotChainOf(a);
    a.type = RobotType::kChain;
  }
}

int countVolumes(const RobotModel& r) {
  int n = 0;
  for (const Link& l : r.links) n += static_cast<int>(l.volumes.size());
  return n;
}

void checkProblemRanges(const SpecChecker& ck, const ProblemSpec& spec) {
  const double pi = 3.14159265358979323846;
  ck.range("dt", spec.dt, kMinDt, kMaxDt, "s");
  if (spec.horizon < 1 || spec.horizon > kMaxHorizon)
    ck.fail("horizon", "at least 1 and at most " + std::to_string(kMaxHorizon) +
                           " stages expected, got " + std::to_string(spec.horizon));
  ck.range("gravity", Eigen::VectorXd(spec.gravity), -kMaxGravity, kMaxGravity, "m/s^2");
  ck.range("fluid.density", spec.fluid_density, 0.0, kMaxFluidDensity, "kg/m^3");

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
    if (a.type == RobotType::kPlanarMobileManipulator)
      checkPlanarRanges(ck, rp, a.planar);
    else if (a.type == RobotType::kFloatingBaseManipulator)
      checkFloatingRanges(ck, rp, a.floating);
    else
      checkChainRanges(ck, rp, a.chain);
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
                "value in [" + SpecChecker::str(kMinWeight) + ", " + SpecChecker::str(kMaxWeight) +
                    "] expected (weights are positive definite and bounded), got " +
                    SpecChecker::str(w(k)));
  };
  weight("weights.Q", spec.Q);
  weight("weights.R", spec.R);
  weight("weights.P", spec.P);
  weight("weights.track", spec.track_weight);
  ck.range("epsilons.terminal", spec.epsilon_terminal, 1e-9, kMaxPosition);
  ck.range("epsilons.det", spec.det_eps, 1e-12, 1e6);
  ck.range("epsilons.joint", spec.joint_eps, 0.0, 1.0, "rad");
  ck.range("epsilons.clearance", spec.clearance, 0.0, 10.0);
  ck.range("convergence.position", spec.converged_position, 1e-9, kMaxPosition, "m");
  ck.range("convergence.orientation", spec.converged_orientation, 1e-9, pi, "rad");
}

TransportProblem buildTransportProblem(const ProblemSpec& spec, const std::string& source) {
  const SpecChecker ck(source);
  if (const std::string p = nameProblem(spec.name); !p.empty()) ck.fail("name", p);
  checkProblemRanges(ck, spec);
  TransportProblem p;
  p.spec_ = spec;
  p.source_ = source;
  const ObjectModel obj = buildObject(ck, spec);
  checkTimingAndWeights(ck, spec, obj.m());
  buildTeam(ck, spec, obj, p.team_, p.agents_, p.q0_);
  checkStart(ck, spec, obj, p.team_, p.agents_, p.q0_);
  return p;
}

const char* toString(GoalFault f) {
  switch (f) {
    case GoalFault::kSize:
      return "size";
    case GoalFault::kNonFinite:
      return "non_finite";
    case GoalFault::kRange:
      return "range";
    case GoalFault::kPitch:
      return "pitch";
    case GoalFault::kObstacle:
      return "obstacle";
    case GoalFault::kUnreachable:
      return "unreachable";
  }
  return "?";
}

std::optional<GoalRefusal> goalReachable(const CoupledAgentModel& a, const VecJ<double>& q0,
                                         const VecT<double>& x_des, const std::string& ap) {
  RobotData d(a.robot);
  Eigen::Vector3d p_goal;
  Eigen::Matrix3d R_goal;
  objectPose(a.object, x_des, p_goal, R_goal);
  const IkResult ik = inverseKinematics(a.robot, a.object, a.grasp, p_goal, R_goal, q0, d);
  if (ik.converged && ik.within_limits) return std::nullopt;
  return GoalRefusal{GoalFault::kUnreachable,
                     ap + " (" + a.robot.name +
                         ") cannot reach the goal inside its joint limits (residual " +
                         SpecChecker::str(ik.residual) + ")"};
}

namespace {

// the goal pose's own hard constraints: the Euler pitch off its singularity, the object's volume
// clear of the obstacles
std::optional<GoalRefusal> goalPoseConstraints(const TransportProblem& problem,
                                               const VecT<double>& x) {
  const ObjectModel& obj = problem.team().object;
  for (int c = 0; c < obj.m(); ++c)
    if (obj.taskRow(c) == 4 && !(std::abs(x(c)) < 0.5 * 3.14159265358979323846))
      return GoalRefusal{GoalFault::kPitch, "x_des[" + std::to_string(c) +
                                                "] (pitch) = " + SpecChecker::str(x(c)) +
                                                ": |pitch| < pi/2 expected (Euler angles are "
                                                "singular there)"};
  Eigen::Vector3d p_O;
  Eigen::Matrix3d R_O;
  objectPose(obj, x, p_O, R_O);
  const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
  const double clearance = problem.spec().clearance;
  for (std::size_t j = 0; j < problem.obstacles().size(); ++j) {
    const double sigma = ellipsoidSeparation<double>(ov, toWorld<double>(problem.obstacles()[j]));
    if (!(sigma > clearance))
      return GoalRefusal{
          GoalFault::kObstacle,
          "at the goal the object (" + obj.name + ") is inside obstacles[" + std::to_string(j) +
              "] or within epsilons.clearance of it (sigma = " + SpecChecker::str(sigma) +
              ", at least " + SpecChecker::str(clearance) + " expected)"};
  }
  return std::nullopt;
}

}  // namespace

std::optional<GoalRefusal> checkGoal(const TransportProblem& problem,
                                     const std::vector<double>& x_des) {
  const int m = problem.team().m();
  if (x_des.size() != static_cast<std::size_t>(m))
    return GoalRefusal{GoalFault::kSize, std::to_string(x_des.size()) + " values, " +
                                             std::to_string(m) +
                                             " expected (the task dimension m)"};
  VecT<double> x(m);
  for (int c = 0; c < m; ++c) {
    const double v = x_des[static_cast<std::size_t>(c)];
    if (!std::isfinite(v))
      return GoalRefusal{GoalFault::kNonFinite, "x_des[" + std::to_string(c) + "] is not finite"};
    if (!(std::abs(v) <= kMaxPosition))
      return GoalRefusal{GoalFault::kRange, "x_des[" + std::to_string(c) +
                                                "] = " + SpecChecker::str(v) + " outside [-" +
                                                SpecChecker::str(kMaxPosition) + ", " +
                                                SpecChecker::str(kMaxPosition) + "] (m, rad)"};
    x(c) = v;
  }
  if (auto r = goalPoseConstraints(problem, x)) return r;
  for (int i = 0; i < problem.numAgents(); ++i)
    if (auto r = goalReachable(problem.agents()[static_cast<std::size_t>(i)],
                               problem.q0()[static_cast<std::size_t>(i)], x,
                               agentPath(static_cast<std::size_t>(i))))
      return r;
  return std::nullopt;
}

VecJ<double> goalConfiguration(const TransportProblem& problem, int i) {
  const CoupledAgentModel& a = problem.agents()[static_cast<std::size_t>(i)];
  RobotData d(a.robot);
  forwardKinematics(a.robot, d, problem.q0()[static_cast<std::size_t>(i)]);
  Eigen::Vector3d p_ref = d.p_E + d.R_E * a.grasp.p_EO, p_goal;
  Eigen::Matrix3d R_ref = d.R_E * a.grasp.R_EO, R_goal;
  poseFromObjectCoordinates(a.object, problem.x_des(), p_ref, R_ref, p_goal, R_goal);
  const IkResult ik = inverseKinematics(a.robot, a.object, a.grasp, p_goal, R_goal,
                                        problem.q0()[static_cast<std::size_t>(i)], d);
  if (!ik.converged)
    throw std::runtime_error("agent " + std::to_string(i + 1) +
                             ": no inverse kinematics for the goal pose");
  return ik.q;
}

}  // namespace cotrans
