#include "cotrans/io/scenario_generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>

#include "cotrans/common/math.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/model/grasp.hpp"

namespace cotrans {

double uniform01(std::mt19937& engine) {
  // 27 + 26 bits of two outputs (std::mt19937's sequence is fixed by the standard)
  const std::uint32_t a = static_cast<std::uint32_t>(engine()) >> 5;
  const std::uint32_t b = static_cast<std::uint32_t>(engine()) >> 6;
  return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) / 9007199254740992.0;
}

double uniformReal(std::mt19937& engine, double lo, double hi) {
  return lo + (hi - lo) * uniform01(engine);
}

int uniformInt(std::mt19937& engine, int lo, int hi) {
  const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo) + 1;
  const std::uint64_t range = std::uint64_t{1} << 32;
  const std::uint64_t limit = range - range % span;  // accept [0, limit): no modulo bias
  for (;;) {
    const auto v = static_cast<std::uint64_t>(static_cast<std::uint32_t>(engine()));
    if (v < limit) return static_cast<int>(lo + static_cast<std::int64_t>(v % span));
  }
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGripOffset = 0.5;  // d of the paper's grasps: E to the plate's centre line

// draws are rounded so that the file is short and the same on every machine
double mm(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

struct PlanePose {
  double x, y, z, phi;
};

// the paper's planar robot's configuration holding the object at `o` through the grasp
// (dx, eta): a1 + a2 = phi - eta, z_O = h + l1 cos a1 + (l2 + d) cos(a1 + a2),
// y_O = y_B - l1 sin a1 - (l2 + d) sin(a1 + a2), x_O = x_B + dx (shared/spec/paper-scenario.md);
// a1 > 0 north of the plate, a1 < 0 south. False when the height is out of the arm's reach.
bool planarConfiguration(const PlanarMobileManipulatorParams& p, double dx, double eta, bool north,
                         const PlanePose& o, VecJ<double>& q) {
  const double t = wrapAngle(o.phi - eta);
  const double reach = p.l2 + kGripOffset;
  const double c = (o.z - p.h - reach * std::cos(t)) / p.l1;
  if (!(c > -1.0 && c < 1.0)) return false;
  const double a1 = north ? std::acos(c) : -std::acos(c);
  const double a2 = wrapAngle(t - a1);
  q.resize(4);
  q << o.x - dx, o.y + p.l1 * std::sin(a1) + reach * std::sin(t), a1, a2;
  return true;
}

struct Placed {
  GeneratedObstacleKind kind;
  double s;       // fraction of the straight path
  double extent;  // largest semi-axis
};

// one obstacle of `kind` near the straight path from a to b (length len, unit direction u,
// left normal n: north for a path along +x)
Ellipsoid drawObstacle(std::mt19937& eng, GeneratedObstacleKind kind, const PlanePose& a,
                       const PlanePose& b, double s) {
  const double px = a.x + s * (b.x - a.x), py = a.y + s * (b.y - a.y), pz = a.z + s * (b.z - a.z);
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const double ux = (b.x - a.x) / len, uy = (b.y - a.y) / len;
  const double nx = -uy, ny = ux;
  Ellipsoid e;
  double lateral = 0.0, z = pz;
  switch (kind) {
    case GeneratedObstacleKind::kDetour: {
      // at the plate's height, its bottom 0.5 to 0.65 m above the ground (the paper's sphere:
      // 0.553): the team ducks under it or goes round; never dead on the path (no symmetric
      // deadlock)
      if (uniformInt(eng, 0, 1) == 0) {
        e.semi_axes.setConstant(mm(uniformReal(eng, 0.25, 0.45)));
      } else {
        e.semi_axes =
            Eigen::Vector3d(mm(uniformReal(eng, 0.25, 0.5)), mm(uniformReal(eng, 0.25, 0.5)),
                            mm(uniformReal(eng, 0.25, 0.45)));
        e.R = Eigen::AngleAxisd(mm(uniformReal(eng, -kPi / 2, kPi / 2)), Eigen::Vector3d::UnitZ())
                  .toRotationMatrix();
      }
      const double side = uniformInt(eng, 0, 1) == 0 ? 1.0 : -1.0;
      lateral = side * uniformReal(eng, 0.05, 0.3);
      z = uniformReal(eng, 0.5, 0.65) + e.semi_axes.z();
      break;
    }
    case GeneratedObstacleKind::kAbove: {
      e.semi_axes = Eigen::Vector3d(mm(uniformReal(eng, 0.3, 0.6)), mm(uniformReal(eng, 0.3, 0.6)),
                                    mm(uniformReal(eng, 0.1, 0.25)));
      lateral = uniformReal(eng, -0.3, 0.3);
      // the plate's volume reaches 0.1 above its centre
      z = pz + 0.1 + e.semi_axes.z() + uniformReal(eng, 0.2, 0.4);
      break;
    }
    case GeneratedObstacleKind::kBelow: {
      e.semi_axes.setConstant(mm(uniformReal(eng, 0.15, 0.3)));
      lateral = uniformReal(eng, -0.3, 0.3);
      z = pz - 0.1 - uniformReal(eng, 0.25, 0.4) - e.semi_axes.z();
      break;
    }
    case GeneratedObstacleKind::kUnderArm: {
      // under the second links of one side's arms (they run 0.5 to 1.5 m from the path)
      e.semi_axes.setConstant(mm(uniformReal(eng, 0.15, 0.25)));
      const double side = uniformInt(eng, 0, 1) == 0 ? 1.0 : -1.0;
      lateral = side * uniformReal(eng, 0.9, 1.3);
      z = uniformReal(eng, 0.2, 0.45);
      break;
    }
  }
  e.center = Eigen::Vector3d(mm(px + lateral * nx), mm(py + lateral * ny), mm(z));
  return e;
}

// a grasp point: on the plate's north or south edge, at x along the plate
struct Slot {
  bool north;
  double x;
};

// the shipped plate (1 x 1 m, thin along its y axis) with another length along x and mass: its
// size, inertia (a uniform box) and volume
void setPlate(double length, double mass, ObjectSpec& ob) {
  ob.mass = mass;
  ob.size = Eigen::Vector3d(length, 0.05, 1.0);
  const Eigen::Vector3d sq = ob.size->cwiseProduct(*ob.size);
  ob.inertia = (ob.mass / 12.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()))
                   .asDiagonal();
  ob.volume = Ellipsoid{};
  ob.volume.semi_axes = Eigen::Vector3d(0.75 * length, 0.1, 0.75);  // encloses the plate
}

// the plate: the shipped one (1 x 1 m, thin along its y axis) with a drawn length along x (the
// longer the more agents hold one edge: per_side); its mass, inertia and volume; returns the
// length
double drawPlate(std::mt19937& eng, int n, int per_side, ObjectSpec& ob) {
  const double length = per_side == 3   ? mm(uniformReal(eng, 1.2, 1.5))
                        : per_side == 2 ? mm(uniformReal(eng, 0.9, 1.3))
                                        : mm(uniformReal(eng, 0.8, 1.2));
  setPlate(length, mm(uniformReal(eng, 0.4, 0.3 + 0.15 * n)), ob);
  return length;
}

// grasp points along each edge: evenly spread from end to end, jittered; the leader's first (a
// random agent of its side)
std::vector<Slot> drawGraspSlots(std::mt19937& eng, double length, int n_north, int n_south,
                                 bool leader_north) {
  auto spread = [&](int count) {
    std::vector<double> xs;
    if (count == 1) {
      xs.push_back(mm(uniformReal(eng, -0.15, 0.15) * length));
      return xs;
    }
    const double w = length / 2 - uniformReal(eng, 0.0, 0.08);
    for (int k = 0; k < count; ++k)
      xs.push_back(mm(-w + 2.0 * w * k / (count - 1) + uniformReal(eng, -0.03, 0.03)));
    return xs;
  };
  const std::vector<double> xs_north = spread(n_north), xs_south = spread(n_south);
  std::vector<Slot> slots;
  for (double x : xs_north) slots.push_back({true, x});
  for (double x : xs_south) slots.push_back({false, x});
  // the leader first: a random agent of its side
  const int lead =
      leader_north ? uniformInt(eng, 0, n_north - 1) : n_north + uniformInt(eng, 0, n_south - 1);
  std::rotate(slots.begin(), slots.begin() + lead, slots.begin() + lead + 1);
  return slots;
}

// load shares: drawn weights, normalized, rounded, the last takes the rest (sum exactly 1);
// false when the rest is too small
bool drawLoadShares(std::mt19937& eng, int n, std::vector<double>& shares) {
  shares.assign(static_cast<std::size_t>(n), 0.0);
  double wsum = 0.0;
  for (double& c : shares) wsum += (c = uniformReal(eng, 0.7, 1.3));
  double rest = 1.0;
  for (std::size_t i = 0; i + 1 < shares.size(); ++i) rest -= (shares[i] = mm(shares[i] / wsum));
  shares.back() = rest;
  return rest > 0.05;
}

// agents: the shipped north robot (agents[0] of paper.yaml) or south robot (agents[1]), the
// same grasp orientation, limits and speed bounds; bases where the start pose puts them. False
// when a grasp is out of its robot's reach at the start
bool placeAgents(const ScenarioSpec& base, const std::vector<Slot>& slots,
                 const std::vector<double>& shares, const PlanePose& start, ScenarioSpec& s) {
  const AgentSpec& north_base = base.agents[0];
  const AgentSpec& south_base = base.agents[1];
  s.agents.clear();
  int north_count = 0, south_count = 0;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Slot& sl = slots[i];
    AgentSpec a = sl.north ? north_base : south_base;
    a.name = sl.north ? "north" + std::to_string(++north_count)
                      : "south" + std::to_string(++south_count);
    const double eta = sl.north ? 0.0 : kPi;
    Grasp g = *a.grasp;  // R_EO = R_x(eta) as written in paper.yaml
    g.p_EO = Eigen::Vector3d(-sl.x, 0.0, kGripOffset);
    a.grasp = g;
    a.load_share = shares[i];
    VecJ<double> q;
    if (!planarConfiguration(a.planar, -sl.x, eta, sl.north, start, q)) return false;
    a.q = q;
    s.agents.push_back(a);
  }
  return true;
}

// obstacles: the first forces a detour, the others of any kind; those that meet the plate or
// the arms along the path are spaced along it so that the team meets one at a time. False when
// one finds no place in 30 tries
bool drawObstacles(std::mt19937& eng, int k_obs, const PlanePose& start, const PlanePose& goal,
                   ScenarioSpec& s, std::vector<GeneratedObstacleKind>& kinds) {
  s.obstacles.clear();
  kinds.clear();
  std::vector<Placed> placed;
  const double len = std::hypot(goal.x - start.x, goal.y - start.y);
  for (int j = 0; j < k_obs; ++j) {
    const auto kind = j == 0 ? GeneratedObstacleKind::kDetour
                             : static_cast<GeneratedObstacleKind>(uniformInt(eng, 0, 3));
    bool ok = false;
    for (int tries = 0; tries < 30 && !ok; ++tries) {
      // the first between 30 and 70 % of the path, the others anywhere from 20 to 85 %
      const double sj = j == 0 ? uniformReal(eng, 0.3, 0.7) : uniformReal(eng, 0.2, 0.85);
      const Ellipsoid e = drawObstacle(eng, kind, start, goal, sj);
      const double extent = e.semi_axes.maxCoeff();
      ok = true;
      if (kind != GeneratedObstacleKind::kAbove)
        for (const Placed& p : placed)
          if (p.kind != GeneratedObstacleKind::kAbove &&
              std::abs(p.s - sj) * len < p.extent + extent + 0.8)
            ok = false;
      if (ok) {
        placed.push_back({kind, sj, extent});
        s.obstacles.push_back(e);
        kinds.push_back(kind);
      }
    }
    if (!ok) return false;
  }
  return true;
}

// one draw; false when a draw step fails (then the caller draws again)
bool drawScenario(std::mt19937& eng, const ScenarioSpec& base, const GeneratorOptions& opt,
                  std::uint32_t seed, ScenarioSpec& s, std::vector<GeneratedObstacleKind>& kinds) {
  s = base;
  s.name = "generated-" + std::to_string(seed);
  s.duration = opt.duration;
  const int n = opt.agents;  // both fixed by generateScenario
  const int k_obs = opt.obstacles;
  // at least one agent on each side, at most three on one side
  const int n_north = uniformInt(eng, std::max(1, n - 3), std::min(3, n - 1));
  const int n_south = n - n_north;
  const bool leader_north = uniformInt(eng, 0, 1) == 0;
  const int per_side = std::max(n_north, n_south);

  ObjectSpec& ob = s.object;
  const double length = drawPlate(eng, n, per_side, ob);

  // start and goal of the plate
  const PlanePose start{0.0, mm(uniformReal(eng, -2.6, -1.8)), mm(uniformReal(eng, 0.8, 1.0)),
                        kPi / 2 + mm(uniformReal(eng, -0.1, 0.1))};
  const double path = k_obs >= 2 ? uniformReal(eng, 3.5, 5.0) : uniformReal(eng, 2.5, 4.5);
  const double heading = uniformReal(eng, -0.3, 0.3);
  const PlanePose goal{mm(path * std::cos(heading)), mm(start.y + path * std::sin(heading)),
                       mm(std::clamp(start.z + uniformReal(eng, -0.12, 0.12), 0.78, 1.05)),
                       kPi / 2 + mm(uniformReal(eng, -0.12, 0.12))};
  ob.start.resize(4);
  ob.start << start.x, start.y, start.z, start.phi;
  ob.goal.resize(4);
  ob.goal << goal.x, goal.y, goal.z, goal.phi;

  const std::vector<Slot> slots = drawGraspSlots(eng, length, n_north, n_south, leader_north);
  std::vector<double> shares;
  if (!drawLoadShares(eng, n, shares)) return false;
  if (!placeAgents(base, slots, shares, start, s)) return false;
  return drawObstacles(eng, k_obs, start, goal, s, kinds);
}

// The controller options of a generated team (docs/generated-scenarios.md, "Controller"): the
// shipped paper.yaml's, with the leader's exact follower rows (the followers' configurations at
// every planned object pose, their singularity rows, the inputs they need and those inputs'
// rates, the input rows soft with an exact penalty) and a singularity margin of 30 %. Measured
// over seeds 1 to 30: with paper.yaml's options 8 runs broke a hard constraint under sqp-rti;
// with these 1 under sqp-rti and 1 under sqp (25 converged under each).
void generatedController(ControllerSpec& c) {
  c.exact_follower_kinematics = true;
  c.bound_follower_singularity = true;
  c.bound_follower_inputs = true;
  c.bound_follower_input_rates = true;
  c.soft_follower_inputs = true;
  c.det_margin = 0.3;
}

}  // namespace

std::string checkGeneratedScenario(const ScenarioSpec& spec, const GeneratorOptions& opt) {
  std::optional<Scenario> built;
  try {
    built.emplace(buildScenario(spec, spec.name));
  } catch (const ScenarioError& e) {
    return std::string("buildScenario: ") + e.what();
  }
  const Scenario& sc = *built;
  const ObjectModel& obj = sc.team().object;
  const std::array<const char*, 2> which = {"start", "goal"};
  for (int w = 0; w < 2; ++w) {
    const VecT<double>& x_O = w == 0 ? spec.object.start : spec.object.goal;
    Eigen::Vector3d p_O;
    Eigen::Matrix3d R_O;
    poseFromObjectCoordinates(obj, x_O, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), p_O,
                              R_O);
    const WorldEllipsoid<double> ov = objectVolume<double>(obj, p_O, R_O);
    std::vector<std::vector<WorldEllipsoid<double>>> vols(sc.agents().size());
    for (std::size_t i = 0; i < sc.agents().size(); ++i) {
      const CoupledAgentModel& a = sc.agents()[i];
      const std::string who = std::string(which[static_cast<std::size_t>(w)]) + ": agents[" +
                              std::to_string(i) + "] (" + a.robot.name + ")";
      RobotData d(a.robot);
      VecJ<double> q = sc.q0()[i];
      if (w == 1) {
        const IkResult ik = inverseKinematics(a.robot, obj, a.grasp, p_O, R_O, sc.q0()[i], d);
        if (!ik.converged || !ik.within_limits) return who + ": inverse kinematics failed";
        q = ik.q;
      }
      for (int k = 0; k < a.robot.nq(); ++k) {
        const Joint& jt = a.robot.joints[static_cast<std::size_t>(k)];
        if ((std::isfinite(jt.lower) && q(k) < jt.lower + opt.joint_margin) ||
            (std::isfinite(jt.upper) && q(k) > jt.upper - opt.joint_margin))
          return who + ": joint " + jt.name + " = " + fmt(q(k)) + " within " +
                 fmt(opt.joint_margin) + " of its limits [" + fmt(jt.lower) + ", " + fmt(jt.upper) +
                 "]";
      }
      forwardKinematics(a.robot, d, q);
      computeJacobian(a.robot, d);
      const double det = std::abs(manipulabilityDeterminant(d));
      if (!(det >= opt.singularity_factor * spec.det_eps))
        return who + ": |det(J J^T)| = " + fmt(det) + " below " + fmt(opt.singularity_factor) +
               " x epsilons.det";
      std::array<WorldEllipsoid<double>, kMaxVolumes> v;
      const int nv = agentVolumes(a.robot, d, v);
      vols[i].assign(v.begin(), v.begin() + nv);
    }
    const double obstacle_min = spec.clearance + opt.obstacle_margin;
    for (std::size_t j = 0; j < spec.obstacles.size(); ++j) {
      const WorldEllipsoid<double> ow = toWorld<double>(spec.obstacles[j]);
      const std::string where = std::string(which[static_cast<std::size_t>(w)]) + ": obstacles[" +
                                std::to_string(j) + "]";
      const double so = ellipsoidSeparation<double>(ov, ow);
      if (!(so >= obstacle_min))
        return where + ": the object's separation " + fmt(so) + " < " + fmt(obstacle_min);
      for (std::size_t i = 0; i < vols.size(); ++i)
        for (const WorldEllipsoid<double>& av : vols[i]) {
          const double sv = ellipsoidSeparation<double>(av, ow);
          if (!(sv >= obstacle_min))
            return where + ": agents[" + std::to_string(i) + "]'s separation " + fmt(sv) + " < " +
                   fmt(obstacle_min);
        }
    }
    const double agent_min = spec.clearance + opt.agent_margin;
    for (std::size_t a = 0; a < vols.size(); ++a)
      for (std::size_t b = a + 1; b < vols.size(); ++b)
        for (const WorldEllipsoid<double>& va : vols[a])
          for (const WorldEllipsoid<double>& vb : vols[b]) {
            const double sv = ellipsoidSeparation<double>(va, vb);
            if (!(sv >= agent_min))
              return std::string(which[static_cast<std::size_t>(w)]) + ": agents[" +
                     std::to_string(a) + "] and agents[" + std::to_string(b) + "]: separation " +
                     fmt(sv) + " < " + fmt(agent_min);
          }
  }
  return {};
}

const char* obstacleKindName(GeneratedObstacleKind kind) {
  switch (kind) {
    case GeneratedObstacleKind::kDetour:
      return "detour";
    case GeneratedObstacleKind::kAbove:
      return "above";
    case GeneratedObstacleKind::kBelow:
      return "below";
    case GeneratedObstacleKind::kUnderArm:
      return "under-arm";
  }
  return "?";
}

ScenarioSpec generateScenario(std::uint32_t seed, const GeneratorOptions& opt,
                              GenerationReport* report) {
  const std::string src = "generator";
  if (opt.agents != 0 && (opt.agents < kGeneratorMinAgents || opt.agents > kGeneratorMaxAgents))
    throw ScenarioError(src + ": agents: " + std::to_string(kGeneratorMinAgents) + " to " +
                        std::to_string(kGeneratorMaxAgents) + " expected (0: drawn), got " +
                        std::to_string(opt.agents));
  if (opt.obstacles < -1 || opt.obstacles > kGeneratorMaxObstacles)
    throw ScenarioError(src + ": obstacles: 0 to " + std::to_string(kGeneratorMaxObstacles) +
                        " expected (-1: drawn), got " + std::to_string(opt.obstacles));
  if (!(std::isfinite(opt.duration) && opt.duration >= 1.0 && opt.duration <= 1e5))
    throw ScenarioError(src + ": duration: a value in [1, 1e5] s expected, got " +
                        fmt(opt.duration));
  if (opt.max_attempts < 1) throw ScenarioError(src + ": max_attempts: at least 1 expected");
  for (double m : {opt.joint_margin, opt.singularity_factor, opt.obstacle_margin, opt.agent_margin})
    if (!(std::isfinite(m) && m >= 0.0))
      throw ScenarioError(src + ": margins: finite non-negative values expected");

  ScenarioSpec base = parseScenarioSpec(paperScenarioYaml(), "scenarios/paper.yaml");
  generatedController(base.controller);
  std::mt19937 eng(seed);
  // team size and obstacle count once per seed: drawing them again with every retry would
  // favour what passes the checks more often (fewer obstacles)
  GeneratorOptions fixed = opt;
  if (fixed.agents == 0) fixed.agents = uniformInt(eng, kGeneratorMinAgents, kGeneratorMaxAgents);
  if (fixed.obstacles < 0) fixed.obstacles = uniformInt(eng, 0, kGeneratorMaxObstacles);
  std::string last = "no draw completed", previous;
  std::vector<GeneratedObstacleKind> kinds;
  for (int attempt = 0; attempt < opt.max_attempts; ++attempt) {
    ScenarioSpec s;
    if (!drawScenario(eng, base, fixed, seed, s, kinds)) {
      previous = "a draw step failed (reach, load shares or obstacle spacing)";
      continue;
    }
    last = checkGeneratedScenario(s, fixed);
    if (last.empty()) {
      if (report != nullptr) *report = {attempt + 1, kinds, previous};
      return s;
    }
    previous = last;
  }
  throw ScenarioError(src + ": seed " + std::to_string(seed) + ": no draw passed the checks in " +
                      std::to_string(opt.max_attempts) + " attempts (last: " + last + ")");
}

ScenarioSpec scalingScenario(int agents, double duration) {
  const std::string src = "scaling team";
  if (agents < kMinAgents || agents > kMaxAgents)
    throw ScenarioError(src + ": agents: " + std::to_string(kMinAgents) + " to " +
                        std::to_string(kMaxAgents) + " expected, got " + std::to_string(agents));
  if (!(std::isfinite(duration) && duration >= 0.1 && duration <= 1e5))
    throw ScenarioError(src + ": duration: a value in [0.1, 1e5] s expected, got " + fmt(duration));
  ScenarioSpec s = parseScenarioSpec(paperScenarioYaml(), "scenarios/paper.yaml");
  const ScenarioSpec base = s;
  s.name = "scaling-" + std::to_string(agents);
  s.duration = duration;
  s.obstacles.clear();
  const int n_north = (agents + 1) / 2, n_south = agents / 2;
  const double length = std::max(1.0, kScalingSpacing * n_north);
  setPlate(length, mm(kScalingMassPerAgent * agents), s.object);
  const PlanePose start{0.0, -(1.5 + std::sqrt(0.5)), 0.2 + std::sqrt(0.5), kPi / 2};
  const PlanePose goal{3.0, start.y + 0.5, start.z, kPi / 2};
  s.object.start.resize(4);
  s.object.start << start.x, start.y, start.z, start.phi;
  s.object.goal.resize(4);
  s.object.goal << goal.x, goal.y, goal.z, goal.phi;
  // grasp points kScalingSpacing apart along each edge, centred; the leader: north1
  std::vector<Slot> slots;
  for (int k = 0; k < n_north; ++k)
    slots.push_back({true, mm(kScalingSpacing * (k - 0.5 * (n_north - 1)))});
  for (int k = 0; k < n_south; ++k)
    slots.push_back({false, mm(kScalingSpacing * (k - 0.5 * (n_south - 1)))});
  std::vector<double> shares(static_cast<std::size_t>(agents), mm(1.0 / agents));
  shares.back() = 1.0 - mm(1.0 / agents) * (agents - 1);
  if (!placeAgents(base, slots, shares, start, s))
    throw ScenarioError(src + ": a grasp is out of its robot's reach");  // not for these poses
  return s;
}

}  // namespace cotrans
