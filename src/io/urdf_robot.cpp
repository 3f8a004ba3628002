#include "cotrans/io/urdf_robot.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "cotrans/common/types.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/problem/spec_checker.hpp"

namespace cotrans {

namespace {

constexpr std::size_t kMaxUrdfBytes = 4u << 20;

// urdfdom reports through console_bridge's process-wide handler: collected while it parses
class CollectLog final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      lines += (lines.empty() ? "" : "; ") + text;
  }
  std::string lines;
};

// Only printable ASCII, tabs and line breaks reach urdfdom: Debian's TinyXML 2.6.2 (under
// urdfdom) reads past the end of its input on a truncated UTF-8 sequence at the end (a
// heap-buffer-overflow that fuzz_urdf found), and a NUL would cut the text short.
void checkText(const std::string& text, const std::string& source) {
  int line = 1, column = 1;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c >= 0x80 || (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                          ": byte " + hex +
                          ": a URDF file must be ASCII text (printable characters, tabs and "
                          "line breaks)");
    }
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

// TinyXML parses nested elements by recursion: a hostile file nested deeply would overflow the
// stack. A URDF nests 4 or 5 levels (robot, link, collision, geometry, box); more than
// kMaxUrdfNesting is refused before urdfdom sees the text. Comments, declarations and CDATA are
// skipped, and quoted attribute values inside a tag.
constexpr int kMaxUrdfNesting = 64;
void checkNesting(const std::string& t, const std::string& source) {
  int depth = 0, line = 1;
  auto skipTo = [&](std::size_t& k, const char* end) {
    const std::size_t e = t.find(end, k);
    for (std::size_t i = k; i < std::min(e, t.size()); ++i) line += t[i] == '\n' ? 1 : 0;
    k = e == std::string::npos ? t.size() : e + std::char_traits<char>::length(end) - 1;
  };
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] == '\n') ++line;
    if (t[k] != '<') continue;
    if (t.compare(k, 4, "<!--") == 0) {
      skipTo(k, "-->");
    } else if (t.compare(k, 9, "<![CDATA[") == 0) {
      skipTo(k, "]]>");
    } else if (t.compare(k, 2, "<?") == 0 || t.compare(k, 2, "<!") == 0) {
      skipTo(k, ">");
    } else if (t.compare(k, 2, "</") == 0) {
      --depth;
      skipTo(k, ">");
    } else {  // an opening tag: to its '>' outside quotes; "/>" closes it at once
      char quote = 0, last = 0;
      std::size_t i = k + 1;
      for (; i < t.size(); ++i) {
        const char c = t[i];
        if (c == '\n') ++line;
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
        if (quote == 0 && c != ' ' && c != '\t' && c != '\n' && c != '\r') last = c;
      }
      if (last != '/' && ++depth > kMaxUrdfNesting)
        throw ScenarioError(source + ":" + std::to_string(line) +
                            ": XML elements nested more than " + std::to_string(kMaxUrdfNesting) +
                            " deep (a URDF nests 4 or 5)");
      k = i;
    }
  }
}

// at most this many links and joints in a URDF (a robot has tens): the walks stay short
constexpr std::size_t kMaxUrdfLinks = 1000;

urdf::ModelInterfaceSharedPtr parse(const std::string& text, const std::string& source) {
  checkText(text, source);
  checkNesting(text, source);
  static std::mutex m;  // one handler at a time
  std::lock_guard<std::mutex> lock(m);
  CollectLog log;
  console_bridge::useOutputHandler(&log);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    log.lines += (log.lines.empty() ? "" : "; ") + std::string(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model)
    throw ScenarioError(source + ": not a valid URDF" +
                        (log.lines.empty() ? std::string() : " (urdfdom: " + log.lines + ")"));
  if (model->links_.size() > kMaxUrdfLinks || model->joints_.size() > kMaxUrdfLinks)
    throw ScenarioError(source + ": " + std::to_string(model->links_.size()) + " links and " +
                        std::to_string(model->joints_.size()) + " joints, at most " +
                        std::to_string(kMaxUrdfLinks) + " of each are accepted");
  return model;
}

[[noreturn]] void fail(const std::string& source, const std::string& where,
                       const std::string& what) {
  throw ScenarioError(source + ": " + where + ": " + what);
}

Eigen::Vector3d vec(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

Pose poseOf(const urdf::Pose& p) {
  Pose out;
  out.p = vec(p.position);
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  if (!(q.norm() > 0.0)) q = Eigen::Quaterniond::Identity();
  out.R = q.normalized().toRotationMatrix();
  return out;
}

bool finite(const Pose& p) {
  return p.p.allFinite() && p.R.allFinite();
}

// adds a body (mass, com and inertia about the com, in the target's frame) to a link
void addBody(Link& to, double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I) {
  if (m <= 0.0 && I.isZero(0.0)) return;
  const double M = to.mass + m;
  const Eigen::Vector3d com = M > 0.0 ? Eigen::Vector3d((to.mass * to.com + m * c) / M) : to.com;
  auto shifted = [&com](double mass, const Eigen::Vector3d& at, const Eigen::Matrix3d& Ic) {
    const Eigen::Vector3d d = at - com;  // parallel axis theorem
    return Eigen::Matrix3d(
        Ic + mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  to.inertia = shifted(to.mass, to.com, to.inertia) + shifted(m, c, I);
  to.mass = M;
  to.com = com;
}

// a URDF collision primitive as its smallest enclosing ellipsoid of the same axes
Ellipsoid enclosing(const urdf::Geometry& g, const Pose& at, const std::string& source,
                    const std::string& where) {
  Ellipsoid e;
  e.center = at.p;
  e.R = at.R;
  switch (g.type) {
    case urdf::Geometry::SPHERE:
      e.semi_axes.setConstant(static_cast<const urdf::Sphere&>(g).radius);
      break;
    case urdf::Geometry::BOX:
      e.semi_axes = 0.5 * std::sqrt(3.0) * vec(static_cast<const urdf::Box&>(g).dim);
      break;
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      // r^2 / a^2 + h^2 / b^2 = 1 at the rim, a^2 b the least: a = r sqrt(3/2), b = h sqrt 3
      e.semi_axes = Eigen::Vector3d(c.radius * std::sqrt(1.5), c.radius * std::sqrt(1.5),
                                    0.5 * c.length * std::sqrt(3.0));
      break;
    }
    default:
      fail(source, where,
           "a mesh collision has no bounding volume: give the link's volumes in the scenario "
           "(robot.volumes)");
  }
  if (!(e.semi_axes.minCoeff() > 0.0) || !e.semi_axes.allFinite() || !finite(at))
    fail(source, where, "a collision primitive of positive finite size expected");
  return e;
}

// Builds the chain along the path, lumping what hangs off it.
class ChainBuilder {
 public:
  ChainBuilder(const urdf::ModelInterface& model, const UrdfRobotOptions& o, std::string source)
      : model_(model), o_(o), source_(std::move(source)) {}

  RobotModel build();

 private:
  std::vector<urdf::LinkConstSharedPtr> path() const;
  // link's own body and volumes, then every link below it through fixed joints off the path,
  // into the chain's current link at T (link's frame in the current link's frame)
  void lumpSubtree(const urdf::Link& link, const Pose& T, const urdf::Joint* next_on_path);
  void addMovable(const urdf::Joint& j, const Pose& origin);
  void addJoint(const std::string& name, JointType type, const Eigen::Vector3d& axis,
                const Pose& origin, double lower, double upper, double velocity,
                const std::string& link_name);
  static bool carriesSomething(const urdf::Link& link, std::set<const urdf::Link*>& seen);

  const urdf::ModelInterface& model_;
  const UrdfRobotOptions& o_;
  std::string source_;
  RobotModel r_;
  std::set<std::string> used_;            // the links of options.volumes that were on the chain
  std::set<std::string> used_unbounded_;  // the joints of options.unbounded on the chain
  std::set<const urdf::Link*> lumped_;    // every link met once (a loop is an error)
};

std::vector<urdf::LinkConstSharedPtr> ChainBuilder::path() const {
  if (o_.ee_link.empty()) fail(source_, "ee_link", "the end-effector link must be named");
  urdf::LinkConstSharedPtr ee = model_.getLink(o_.ee_link);
  if (!ee) fail(source_, "ee_link", "no link '" + o_.ee_link + "' in the URDF");
  urdf::LinkConstSharedPtr root = model_.getRoot();
  if (!o_.root_link.empty()) {
    root = model_.getLink(o_.root_link);
    if (!root) fail(source_, "root_link", "no link '" + o_.root_link + "' in the URDF");
  }
  std::vector<urdf::LinkConstSharedPtr> up;
  std::set<const urdf::Link*> seen;
  for (urdf::LinkConstSharedPtr l = ee; l; l = l->getParent()) {
    if (!seen.insert(l.get()).second)
      fail(source_, "link '" + l->name + "'", "the links form a loop: a tree is expected");
    up.push_back(l);
    if (l->name == root->name) return {up.rbegin(), up.rend()};
  }
  fail(source_, "ee_link",
       "link '" + o_.ee_link + "' is not below the root link '" + root->name + "'");
}

bool ChainBuilder::carriesSomething(const urdf::Link& link, std::set<const urdf::Link*>& seen) {
  if (!seen.insert(&link).second) return false;  // (a loop: reported where it is met)
  if ((link.inertial && link.inertial->mass > 0.0) || !link.collision_array.empty() ||
      link.collision)
    return true;
  for (const urdf::LinkSharedPtr& c : link.child_links)
    if (c && carriesSomething(*c, seen)) return true;
  return false;
}

void ChainBuilder::lumpSubtree(const urdf::Link& link, const Pose& T,
                               const urdf::Joint* next_on_path) {
  const std::string where = "link '" + link.name + "'";
  if (!lumped_.insert(&link).second)
    fail(source_, where, "the links form a loop: a tree is expected");
  if (!r_.links.empty()) {  // (a body fixed to the world moves nothing)
    Link& to = r_.links.back();
    if (link.inertial) {
      const urdf::Inertial& in = *link.inertial;
      if (!(in.mass >= 0.0) || !std::isfinite(in.mass))
        fail(source_, where, "inertial mass: a finite non-negative number expected");
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      if (!I.allFinite()) fail(source_, where, "inertia: finite entries expected");
      const double tol = 1e-12 * std::max(1.0, I.diagonal().cwiseAbs().sum());
      if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues().minCoeff() < -tol)
        fail(source_, where, "inertia: a positive semi-definite tensor expected");
      const Pose at = compose(T, poseOf(in.origin));
      if (!finite(at)) fail(source_, where, "inertial origin: finite values expected");
      addBody(to, in.mass, at.p, at.R * I * at.R.transpose());
    }
    const auto given = o_.volumes.find(link.name);
    if (given != o_.volumes.end()) {
      used_.insert(link.name);
      for (const Ellipsoid& v : given->second) {
        Ellipsoid e = v;
        e.center = T.p + T.R * v.center;
        e.R = T.R * v.R;
        to.volumes.push_back(e);
      }
    } else {
      for (const urdf::CollisionSharedPtr& c : link.collision_array)
        if (c && c->geometry)
          to.volumes.push_back(
              enclosing(*c->geometry, compose(T, poseOf(c->origin)), source_, where));
    }
  }
  for (const urdf::JointSharedPtr& j : link.child_joints) {
    if (!j || j.get() == next_on_path) continue;
    const urdf::LinkConstSharedPtr child = model_.getLink(j->child_link_name);
    if (!child) continue;
    if (j->type == urdf::Joint::FIXED) {
      lumpSubtree(*child, compose(T, poseOf(j->parent_to_joint_origin_transform)), nullptr);
    } else if (std::set<const urdf::Link*> seen; carriesSomething(*child, seen)) {
      fail(source_, "joint '" + j->name + "'",
           "a movable joint off the chain from the root to '" + o_.ee_link +
               "' carries a body (mass or collision): a serial chain is expected (make it fixed, "
               "or choose another ee_link)");
    }
  }
}

void ChainBuilder::addJoint(const std::string& name, JointType type, const Eigen::Vector3d& axis,
                            const Pose& origin, double lower, double upper, double velocity,
                            const std::string& link_name) {
  if (static_cast<int>(r_.joints.size()) >= kMaxJoints)
    fail(source_, "joint '" + name + "'",
         "more than " + std::to_string(kMaxJoints) + " joints on the chain (kMaxJoints)");
  r_.joints.push_back(makeJoint(name, type, axis, origin, lower, upper, velocity));
  Link l;
  l.name = link_name;
  r_.links.push_back(l);
}

void ChainBuilder::addMovable(const urdf::Joint& j, const Pose& origin) {
  const std::string where = "joint '" + j.name + "'";
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d axis = vec(j.axis);
  if (j.type != urdf::Joint::FLOATING) {  // (a floating joint has none)
    if (!axis.allFinite() || !(axis.norm() > 1e-12))
      fail(source_, where, "axis: a non-zero vector expected");
    axis.normalize();
  }
  double lower = -inf, upper = inf, velocity = inf;
  const bool unbounded =
      std::find(o_.unbounded.begin(), o_.unbounded.end(), j.name) != o_.unbounded.end();
  if (unbounded) used_unbounded_.insert(j.name);
  if (!unbounded && j.limits &&
      (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::PRISMATIC)) {
    lower = j.limits->lower;
    upper = j.limits->upper;
    if (!(lower < upper)) fail(source_, where, "limit: lower < upper expected");
  }
  if (j.limits && j.limits->velocity > 0.0) velocity = j.limits->velocity;
  if (!std::isfinite(velocity) && velocity != inf)
    fail(source_, where, "limit velocity: a finite number expected");
  // effort: Problem 1's torque bound (Joint::effort_limit); 0, as velocity 0, is no bound
  double effort = inf;
  if (j.limits && j.limits->effort > 0.0) effort = j.limits->effort;
  if (!std::isfinite(effort) && effort != inf)
    fail(source_, where, "limit effort: a finite number expected");
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      addJoint(j.name, JointType::kRevolute, axis, origin, lower, upper, velocity,
               j.child_link_name);
      r_.joints.back().effort_limit = effort;
      return;
    case urdf::Joint::PRISMATIC:
      addJoint(j.name, JointType::kPrismatic, axis, origin, lower, upper, velocity,
               j.child_link_name);
      r_.joints.back().effort_limit = effort;
      return;
    case urdf::Joint::PLANAR: {
      // x, y in the plane normal to the axis, then the rotation about it
      const Eigen::Matrix3d Rn =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
      addJoint(j.name + "_x", JointType::kPrismatic, Rn.col(0), origin, -inf, inf, inf,
               j.name + "_x_link");
      addJoint(j.name + "_y", JointType::kPrismatic, Rn.col(1), Pose{}, -inf, inf, inf,
               j.name + "_y_link");
      addJoint(j.name + "_yaw", JointType::kRevolute, axis, Pose{}, -inf, inf, inf,
               j.child_link_name);
      return;
    }
    case urdf::Joint::FLOATING: {
      // x, y, z, then x-y-z Euler angles; the pitch kept off its singularity (as the
      // floating-base preset's theta_limit)
      const double theta = FloatingBaseManipulatorParams{}.theta_limit;
      addJoint(j.name + "_x", JointType::kPrismatic, Eigen::Vector3d::UnitX(), origin, -inf, inf,
               inf, j.name + "_x_link");
      addJoint(j.name + "_y", JointType::kPrismatic, Eigen::Vector3d::UnitY(), Pose{}, -inf, inf,
               inf, j.name + "_y_link");
      addJoint(j.name + "_z", JointType::kPrismatic, Eigen::Vector3d::UnitZ(), Pose{}, -inf, inf,
               inf, j.name + "_z_link");
      addJoint(j.name + "_roll", JointType::kRevolute, Eigen::Vector3d::UnitX(), Pose{}, -inf, inf,
               inf, j.name + "_roll_link");
      addJoint(j.name + "_pitch", JointType::kRevolute, Eigen::Vector3d::UnitY(), Pose{}, -theta,
               theta, inf, j.name + "_pitch_link");
      addJoint(j.name + "_yaw", JointType::kRevolute, Eigen::Vector3d::UnitZ(), Pose{}, -inf, inf,
               inf, j.child_link_name);
      return;
    }
    default:
      fail(source_, where,
           "joint type not supported (revolute, continuous, prismatic, planar, "
           "floating or fixed expected)");
  }
}

RobotModel ChainBuilder::build() {
  const std::vector<urdf::LinkConstSharedPtr> links = path();
  Pose pending = o_.base;  // the next joint frame (or E) in the chain's current link frame
  for (std::size_t k = 0; k < links.size(); ++k) {
    const urdf::Link& link = *links[k];
    const urdf::Joint* next = k + 1 < links.size() ? links[k + 1]->parent_joint.get() : nullptr;
    if (k > 0) {
      const urdf::Joint& j = *link.parent_joint;
      const Pose origin = compose(pending, poseOf(j.parent_to_joint_origin_transform));
      if (!finite(origin))
        fail(source_, "joint '" + j.name + "'", "origin: finite values expected");
      if (j.type == urdf::Joint::FIXED) {
        pending = origin;
      } else {
        addMovable(j, origin);
        pending = Pose{};
      }
    }
    lumpSubtree(link, pending, next);
  }
  if (r_.joints.empty())
    fail(source_, "ee_link", "no movable joint between the root link and '" + o_.ee_link + "'");
  r_.ee = compose(pending, o_.ee);
  for (const std::string& j : o_.unbounded)
    if (!used_unbounded_.count(j))
      fail(source_, "unbounded",
           "joint '" + j + "' is not a revolute or prismatic joint of the chain to '" + o_.ee_link +
               "'");
  for (const auto& [link, volumes] : o_.volumes)
    if (!used_.count(link))
      fail(source_, "volumes",
           "link '" + link + "' is not on the chain to '" + o_.ee_link +
               "' (nor fixed below a link of it)");
  int volumes = 0;
  for (const Link& l : r_.links) volumes += static_cast<int>(l.volumes.size());
  if (volumes > kMaxVolumes)
    fail(source_, "collision",
         std::to_string(volumes) + " volumes on the chain, at most " + std::to_string(kMaxVolumes) +
             " expected (kMaxVolumes)");
  return std::move(r_);
}

}  // namespace

RobotModel robotFromUrdf(const std::string& urdf_text, const UrdfRobotOptions& options,
                         const std::string& source) {
  if (urdf_text.size() > kMaxUrdfBytes)
    throw ScenarioError(source + ": the URDF is " + std::to_string(urdf_text.size()) +
                        " bytes, at most " + std::to_string(kMaxUrdfBytes) + " are accepted");
  const urdf::ModelInterfaceSharedPtr model = parse(urdf_text, source);
  return ChainBuilder(*model, options, source).build();
}

RobotModel robotFromUrdfFile(const std::string& path, const UrdfRobotOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ScenarioError(path + ": cannot open the URDF file (" +
                        (fs::exists(path, ec) ? "not a regular file" : "no such file") + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open the URDF file");
  std::string text(kMaxUrdfBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ScenarioError(path + ": cannot read the URDF file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  return robotFromUrdf(text, options, path);
}

}  // namespace cotrans
