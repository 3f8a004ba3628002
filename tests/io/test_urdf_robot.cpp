#include "cotrans/io/urdf_robot.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "../robot_compare.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/problem/spec_checker.hpp"

namespace cotrans {
namespace {

const std::string kRoot = COTRANS_SOURCE_DIR "/";

std::string robotXml(const std::string& body) {
  return "<?xml version=\"1.0\"?><robot name=\"r\">" + body + "</robot>";
}

std::string link(const std::string& name, const std::string& inside = "") {
  return "<link name=\"" + name + "\">" + inside + "</link>";
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& inside = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + inside + "</joint>";
}

std::string pointMass(double m, const std::string& xyz) {
  return "<inertial><origin xyz=\"" + xyz + "\"/><mass value=\"" + std::to_string(m) +
         "\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>";
}

const std::string kRevLimit = "<limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"10\"/>";

std::string errorOf(const std::string& xml, const UrdfRobotOptions& o) {
  try {
    robotFromUrdf(xml, o, "test.urdf");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

UrdfRobotOptions toEe(const std::string& ee) {
  UrdfRobotOptions o;
  o.ee_link = ee;
  return o;
}

// the shipped URDF team is the paper's team, every field of every robot bit for bit (its run
// is too: apps.urdf_team_equals_paper)
TEST(UrdfRobot, UrdfTeamIsThePaperTeam) {
  const Scenario paper = paperScenario();
  const Scenario urdf = loadScenarioFile(kRoot + "scenarios/urdf_team.yaml");
  ASSERT_EQ(urdf.team().agents(), paper.team().agents());
  for (std::size_t i = 0; i < paper.team().robots.size(); ++i) {
    test::expectSameRobot(urdf.team().robots[i], paper.team().robots[i]);
    EXPECT_EQ(urdf.q0()[i], paper.q0()[i]) << i;
  }
}

// a joint's effort is Problem 1's torque bound (Joint::effort_limit); 0 is none, as velocity 0
TEST(UrdfRobot, EffortBecomesTheTorqueBound) {
  const std::string xml = robotXml(
      link("base") + link("l1", pointMass(1.0, "0.5 0 0")) + link("l2", pointMass(1.0, "0.5 0 0")) +
      joint("j1", "revolute", "base", "l1", "<axis xyz=\"0 0 1\"/>" + kRevLimit) +
      joint("j2", "revolute", "l1", "l2",
            "<origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/>"
            "<limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"0\"/>"));
  const RobotModel r = robotFromUrdf(xml, toEe("l2"), "test.urdf");
  ASSERT_EQ(r.nq(), 2);
  EXPECT_EQ(r.joints[0].effort_limit, 10.0);
  EXPECT_TRUE(std::isinf(r.joints[1].effort_limit));
  EXPECT_TRUE(std::isinf(r.joints[0].effort_rate_limit));  // URDF has none
  const RobotModel arm = robotFromUrdfFile(kRoot + "robots/six_axis_arm.urdf", toEe("tool0"));
  ASSERT_EQ(arm.nq(), 6);
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(arm.joints[static_cast<std::size_t>(k)].effort_limit, k < 3 ? 150.0 : 28.0) << k;
}

// fixed joints fold into the next joint's origin and into E; the masses below them (on the
// path and off it) lump into the link they hang from, with the parallel-axis theorem; the pose
// of E is the URDF's
TEST(UrdfRobot, FixedJointsFoldAndTheirMassesLump) {
  const std::string xml = robotXml(
      link("world") + link("mount") + link("l1", pointMass(1.0, "0 0 0.5")) +
      link("l1b", pointMass(3.0, "0.2 0 0")) + link("sensor", pointMass(0.5, "0 0.1 0")) +
      link("l2", pointMass(2.0, "0 0 0.25")) + link("tool") +
      joint("to_mount", "fixed", "world", "mount",
            "<origin xyz=\"1 2 0\" rpy=\"0 0 1.5707963267948966\"/>") +
      joint("j1", "revolute", "mount", "l1",
            "<origin xyz=\"0 0 0.3\"/><axis xyz=\"0 0 2\"/>" + kRevLimit) +
      joint("bolt", "fixed", "l1", "l1b",
            "<origin xyz=\"0 0 1\" rpy=\"1.5707963267948966 0 0\"/>") +
      joint("cam", "fixed", "l1", "sensor", "<origin xyz=\"0.1 0 0\"/>") +
      joint("j2", "continuous", "l1b", "l2", "<origin xyz=\"0 0.5 0\"/><axis xyz=\"1 0 0\"/>") +
      joint("flange", "fixed", "l2", "tool", "<origin xyz=\"0 0 0.5\"/>"));
  UrdfRobotOptions o = toEe("tool");
  o.ee.p = Eigen::Vector3d(0, 0, 0.1);
  const RobotModel r = robotFromUrdf(xml, o, "test.urdf");
  ASSERT_EQ(r.joints.size(), 2u);
  EXPECT_EQ(r.joints[0].name, "j1");
  EXPECT_EQ(r.joints[1].name, "j2");
  EXPECT_EQ(r.links[0].name, "l1");
  EXPECT_TRUE(r.joints[0].axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));  // normalized
  EXPECT_EQ(r.joints[0].lower, -1.0);
  EXPECT_EQ(r.joints[0].upper, 1.0);
  EXPECT_EQ(r.joints[0].velocity_limit, 2.0);
  EXPECT_TRUE(std::isinf(r.joints[1].lower) && std::isinf(r.joints[1].upper));  // continuous
  // j1's frame: the mount (1, 2, 0) yawed by 90 degrees, then 0.3 up
  EXPECT_TRUE(r.joints[0].origin.p.isApprox(Eigen::Vector3d(1, 2, 0.3), 1e-12));
  EXPECT_TRUE(r.joints[0].origin.R.isApprox(
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
  // j2's frame in l1: the bolt (0, 0, 1) rolled by 90 degrees, then (0, 0.5, 0) in it
  const Eigen::Matrix3d roll =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(r.joints[1].origin.p.isApprox(
      Eigen::Vector3d(0, 0, 1) + roll * Eigen::Vector3d(0, 0.5, 0), 1e-12));
  EXPECT_TRUE(r.joints[1].origin.R.isApprox(roll, 1e-12));
  // l1: its own 1 kg at (0, 0, 0.5), l1b's 3 kg at (0, 0, 1) + roll (0.2, 0, 0), the sensor's
  // 0.5 kg at (0.1, 0.1, 0): point masses, so the inertia is theirs about the common com
  const Eigen::Vector3d p[3] = {
      {0, 0, 0.5}, Eigen::Vector3d(0, 0, 1) + roll * Eigen::Vector3d(0.2, 0, 0), {0.1, 0.1, 0}};
  const double m[3] = {1.0, 3.0, 0.5};
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) c += m[k] * p[k] / 4.5;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d d = p[k] - c;
    I += m[k] * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  EXPECT_NEAR(r.links[0].mass, 4.5, 1e-12);
  EXPECT_TRUE(r.links[0].com.isApprox(c, 1e-12));
  EXPECT_TRUE(r.links[0].inertia.isApprox(I, 1e-12));
  EXPECT_NEAR(r.links[1].mass, 2.0, 1e-12);
  // E: the flange 0.5 up on l2, then the scenario's 0.1
  EXPECT_TRUE(r.ee.p.isApprox(Eigen::Vector3d(0, 0, 0.6), 1e-12));
  // the end effector where the URDF's transforms put it, at a configuration
  RobotData d(r);
  const VecJ<double> q = (VecJ<double>(2) << 0.4, -0.7).finished();
  forwardKinematics(r, d, q);
  const Eigen::Matrix3d R1 =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p1(1, 2, 0.3);
  const Eigen::Matrix3d R2 =
      R1 * roll * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d p2 =
      p1 + R1 * (Eigen::Vector3d(0, 0, 1) + roll * Eigen::Vector3d(0, 0.5, 0));
  EXPECT_TRUE(d.p_E.isApprox(p2 + R2 * Eigen::Vector3d(0, 0, 0.6), 1e-12));
  EXPECT_TRUE(d.R_E.isApprox(R2, 1e-12));
}

// robot.base places the URDF's root in the world: the first joint's frame moves with it, and so
// does the end effector, by the same rigid motion
TEST(UrdfRobot, BasePlacesTheRootInTheWorld) {
  const std::string xml =
      robotXml(link("root") + link("l1", pointMass(1, "0 0 0.2")) + link("tool") +
               joint("j", "revolute", "root", "l1",
                     "<origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>" + kRevLimit) +
               joint("f", "fixed", "l1", "tool", "<origin xyz=\"0.3 0 0\"/>"));
  UrdfRobotOptions o = toEe("tool");
  const RobotModel at_origin = robotFromUrdf(xml, o, "b.urdf");
  o.base.p = Eigen::Vector3d(1, -2, 0.5);
  o.base.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const RobotModel placed = robotFromUrdf(xml, o, "b.urdf");
  EXPECT_TRUE(placed.joints[0].origin.p.isApprox(o.base.p + o.base.R * Eigen::Vector3d(0, 0, 0.1)));
  EXPECT_TRUE(placed.joints[0].origin.R.isApprox(o.base.R));
  RobotData d0(at_origin), d1(placed);
  const VecJ<double> q = (VecJ<double>(1) << 0.3).finished();
  forwardKinematics(at_origin, d0, q);
  forwardKinematics(placed, d1, q);
  EXPECT_TRUE(d1.p_E.isApprox(o.base.p + o.base.R * d0.p_E, 1e-12));
  EXPECT_TRUE(d1.R_E.isApprox(o.base.R * d0.R_E, 1e-12));
}

// planar and floating joints become their 1-DOF joints; the floating pitch keeps off pi/2
TEST(UrdfRobot, PlanarAndFloatingJointsExpand) {
  const std::string planar =
      robotXml(link("world") + link("base", pointMass(5, "0 0 0")) + link("tool") +
               joint("drive", "planar", "world", "base", "<axis xyz=\"0 0 1\"/>") +
               joint("f", "fixed", "base", "tool", "<origin xyz=\"0.3 0 0\"/>"));
  const RobotModel p = robotFromUrdf(planar, toEe("tool"), "p.urdf");
  ASSERT_EQ(p.joints.size(), 3u);
  EXPECT_EQ(p.joints[0].name, "drive_x");
  EXPECT_EQ(p.joints[0].type, JointType::kPrismatic);
  EXPECT_EQ(p.joints[2].type, JointType::kRevolute);
  EXPECT_TRUE(p.joints[0].axis.cross(p.joints[1].axis).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(p.joints[2].axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_EQ(p.links[2].name, "base");
  EXPECT_EQ(p.links[2].mass, 5.0);
  EXPECT_EQ(p.links[0].mass, 0.0);
  const std::string floating =
      robotXml(link("world") + link("body", pointMass(2, "0 0 0")) + link("tool") +
               joint("free", "floating", "world", "body") +
               joint("f", "fixed", "body", "tool", "<origin xyz=\"0 0 -0.2\"/>"));
  const RobotModel f = robotFromUrdf(floating, toEe("tool"), "f.urdf");
  ASSERT_EQ(f.joints.size(), 6u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(f.joints[k].type, JointType::kPrismatic);
  for (int k = 3; k < 6; ++k) EXPECT_EQ(f.joints[k].type, JointType::kRevolute);
  EXPECT_EQ(f.joints[4].name, "free_pitch");
  EXPECT_EQ(f.joints[4].upper, FloatingBaseManipulatorParams{}.theta_limit);
  EXPECT_EQ(f.joints[4].lower, -FloatingBaseManipulatorParams{}.theta_limit);
  EXPECT_TRUE(std::isinf(f.joints[3].upper));
}

// sphere, box and cylinder collisions become their smallest enclosing ellipsoids of the same
// axes, placed by the collision origin; a volume given in the scenario replaces them
TEST(UrdfRobot, CollisionPrimitivesBecomeEnclosingEllipsoids) {
  const std::string xml =
      robotXml(link("world") +
               link("l1", pointMass(1, "0 0 0") +
                              "<collision><origin xyz=\"0 0 0.5\"/><geometry><sphere "
                              "radius=\"0.2\"/></geometry></collision>"
                              "<collision><origin xyz=\"0 0 1\" rpy=\"0 1.5707963267948966 "
                              "0\"/><geometry><box size=\"0.2 0.4 0.6\"/></geometry></collision>"
                              "<collision><geometry><cylinder radius=\"0.1\" "
                              "length=\"2\"/></geometry></collision>") +
               joint("j", "revolute", "world", "l1", "<axis xyz=\"1 0 0\"/>" + kRevLimit));
  const RobotModel r = robotFromUrdf(xml, toEe("l1"), "c.urdf");
  ASSERT_EQ(r.links[0].volumes.size(), 3u);
  const Ellipsoid& s = r.links[0].volumes[0];
  EXPECT_TRUE(s.center.isApprox(Eigen::Vector3d(0, 0, 0.5)));
  EXPECT_TRUE(s.semi_axes.isApprox(Eigen::Vector3d::Constant(0.2)));
  const Ellipsoid& b = r.links[0].volumes[1];
  EXPECT_TRUE(b.semi_axes.isApprox(std::sqrt(3.0) * Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(b.R.isApprox(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                           1e-12));
  // every corner of the box is inside its ellipsoid, on its boundary in fact
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1 ? 1 : -1) * 0.1, (c & 2 ? 1 : -1) * 0.2,
                                 (c & 4 ? 1 : -1) * 0.3);
    EXPECT_NEAR(corner.cwiseQuotient(b.semi_axes).squaredNorm(), 1.0, 1e-12);
  }
  const Ellipsoid& y = r.links[0].volumes[2];
  // the cylinder's rim (r = 0.1 at the half length 1) is on the ellipsoid
  EXPECT_NEAR(std::pow(0.1 / y.semi_axes.x(), 2) + std::pow(1.0 / y.semi_axes.z(), 2), 1.0, 1e-12);
  UrdfRobotOptions o = toEe("l1");
  Ellipsoid mine;
  mine.semi_axes = Eigen::Vector3d(0.1, 0.1, 1.2);
  o.volumes["l1"] = {mine};
  const RobotModel given = robotFromUrdf(xml, o, "c.urdf");
  ASSERT_EQ(given.links[0].volumes.size(), 1u);
  EXPECT_EQ(given.links[0].volumes[0].semi_axes, mine.semi_axes);
}

// bad URDFs and options: the source, the link or joint and what is wrong
TEST(UrdfRobot, ErrorsNameTheFileTheLinkOrJointAndWhatIsWrong) {
  const std::string arm =
      link("world") + link("l1", pointMass(1, "0 0 0")) + link("tool") +
      joint("j", "revolute", "world", "l1", "<axis xyz=\"1 0 0\"/>" + kRevLimit) +
      joint("f", "fixed", "l1", "tool");
  EXPECT_EQ(errorOf(robotXml(arm), toEe("tool")), "");
  EXPECT_NE(
      errorOf("<robot name=\"r\"><link name=\"a\">", toEe("a")).find("test.urdf: not a valid URDF"),
      std::string::npos);
  EXPECT_NE(errorOf("not xml at all", toEe("a")).find("test.urdf: not a valid URDF"),
            std::string::npos);
  // ASCII only (TinyXML reads past the end of a truncated UTF-8 sequence): named by line and
  // column
  EXPECT_NE(errorOf(robotXml(arm) + "\n\xd1", toEe("tool"))
                .find("test.urdf:2:1: byte 0xd1: a URDF file must be ASCII text"),
            std::string::npos)
      << errorOf(robotXml(arm) + "\n\xd1", toEe("tool"));
  EXPECT_NE(errorOf(std::string("<robot name=\"r\">\0</robot>", 25), toEe("a")).find("byte 0x00"),
            std::string::npos);
  // nesting (TinyXML recurses) and size bounds, before and after urdfdom
  std::string deep = "<robot name=\"r\">";
  for (int k = 0; k < 100000; ++k) deep += "<a>";
  EXPECT_NE(errorOf(deep, toEe("a")).find("test.urdf:1: XML elements nested more than 64 deep"),
            std::string::npos);
  const std::string quoted = robotXml("<link name=\"a>b\"/><!-- <x><y> --><link name='c'/>");
  EXPECT_EQ(errorOf(quoted, toEe("a>b")).find("nested"), std::string::npos);
  std::string many = link("world");
  for (int k = 0; k < 1001; ++k) {
    std::string name = "l", parent = "l";
    name += std::to_string(k);
    parent += std::to_string(k - 1);
    if (k == 0) parent = "world";
    many += link(name) + joint(std::string(name).append("_j"), "fixed", parent, name);
  }
  EXPECT_NE(errorOf(robotXml(many), toEe("world")).find("at most 1000 of each are accepted"),
            std::string::npos)
      << errorOf(robotXml(many), toEe("world"));
  EXPECT_NE(errorOf(robotXml(arm), toEe("")).find("ee_link: the end-effector link must be named"),
            std::string::npos);
  EXPECT_NE(errorOf(robotXml(arm), toEe("hand")).find("ee_link: no link 'hand' in the URDF"),
            std::string::npos);
  UrdfRobotOptions above = toEe("l1");
  above.root_link = "tool";
  EXPECT_NE(errorOf(robotXml(arm), above).find("is not below the root link 'tool'"),
            std::string::npos);
  const std::string welded = link("world") + link("plate") + joint("w", "fixed", "world", "plate");
  EXPECT_NE(errorOf(robotXml(welded), toEe("plate")).find("no movable joint"), std::string::npos);
  const std::string mesh =
      link("world") +
      link("l1", "<collision><geometry><mesh filename=\"arm.stl\"/></geometry></collision>") +
      joint("j", "revolute", "world", "l1", "<axis xyz=\"1 0 0\"/>" + kRevLimit);
  EXPECT_NE(errorOf(robotXml(mesh), toEe("l1"))
                .find("link 'l1': a mesh collision has no bounding volume"),
            std::string::npos);
  const std::string branch =
      arm + link("finger", pointMass(0.1, "0 0 0")) +
      joint("jf", "revolute", "l1", "finger", "<axis xyz=\"1 0 0\"/>" + kRevLimit);
  EXPECT_NE(
      errorOf(robotXml(branch), toEe("tool")).find("joint 'jf': a movable joint off the chain"),
      std::string::npos);
  const std::string zero =
      link("world") + link("l1") +
      joint("j", "revolute", "world", "l1", "<axis xyz=\"0 0 0\"/>" + kRevLimit);
  const std::string zero_err = errorOf(robotXml(zero), toEe("l1"));
  EXPECT_TRUE(zero_err.find("joint 'j': axis") != std::string::npos ||
              zero_err.find("not a valid URDF") != std::string::npos)
      << zero_err;
  const std::string bad_inertia =
      link("world") +
      link("l1",
           "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"5\" ixz=\"0\" iyy=\"1\" "
           "iyz=\"0\" izz=\"1\"/></inertial>") +
      joint("j", "revolute", "world", "l1", "<axis xyz=\"1 0 0\"/>" + kRevLimit);
  EXPECT_NE(errorOf(robotXml(bad_inertia), toEe("l1"))
                .find("link 'l1': inertia: a positive semi-definite"),
            std::string::npos);
  UrdfRobotOptions vol = toEe("tool");
  vol.volumes["elbow"] = {Ellipsoid{}};
  EXPECT_NE(errorOf(robotXml(arm), vol).find("volumes: link 'elbow' is not on the chain"),
            std::string::npos);
  UrdfRobotOptions unb = toEe("tool");
  unb.unbounded = {"f"};
  EXPECT_NE(errorOf(robotXml(arm), unb).find("unbounded: joint 'f' is not a revolute or prismatic"),
            std::string::npos);
  EXPECT_THROW(robotFromUrdfFile(kRoot + "robots/no_such.urdf", toEe("tool")), ScenarioError);
  EXPECT_THROW(robotFromUrdfFile(kRoot + "robots", toEe("tool")), ScenarioError);
}

// a joint whose child is its own parent, on the path or off it (found by fuzz_urdf: urdfdom
// accepts it): an error, not an endless walk or recursion
TEST(UrdfRobot, LoopsAreErrors) {
  const std::string rev = "<axis xyz=\"1 0 0\"/>" + kRevLimit;
  const std::string on_path = link("world") + link("l1") + link("l2") + link("tool") +
                              joint("a1", "revolute", "world", "l1", rev) +
                              joint("a2", "revolute", "l2", "l2", rev) +
                              joint("ee", "fixed", "l2", "tool");
  EXPECT_NE(errorOf(robotXml(on_path), toEe("tool")).find("the links form a loop"),
            std::string::npos)
      << errorOf(robotXml(on_path), toEe("tool"));
  const std::string off_path = link("world") + link("l1") + link("x") + link("tool") +
                               joint("a1", "revolute", "world", "l1", rev) +
                               joint("ee", "fixed", "l1", "tool") +
                               joint("to_x", "fixed", "l1", "x") + joint("self", "fixed", "x", "x");
  const std::string e = errorOf(robotXml(off_path), toEe("tool"));
  EXPECT_TRUE(e.find("the links form a loop") != std::string::npos ||
              e.find("not a valid URDF") != std::string::npos)
      << e;
}

// every input in tests/data/fuzz-regressions-urdf (fuzz_urdf's findings) is rejected with a
// ScenarioError naming the file, never a crash
TEST(UrdfRobot, FuzzRegressionsAreRejectedCleanly) {
  const std::filesystem::path dir = COTRANS_SOURCE_DIR "/tests/data/fuzz-regressions-urdf";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    ++n;
    try {
      robotFromUrdfFile(path, toEe("tool"));
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
  }
  EXPECT_GE(n, 1);
}

// in a scenario, a URDF's error names the scenario file and field, then the URDF and its fault
TEST(UrdfRobot, ScenarioErrorsNameTheScenarioFieldAndTheUrdf) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("cotrans-urdf-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(kRoot + "scenarios/urdf_team.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // the same file elsewhere: the robots are found relative to the scenario's folder
  fs::create_directories(dir / "robots");
  fs::copy_file(kRoot + "robots/planar_mobile_manipulator.urdf",
                dir / "robots/planar_mobile_manipulator.urdf",
                fs::copy_options::overwrite_existing);
  fs::copy_file(kRoot + "robots/planar_mobile_manipulator_south.urdf",
                dir / "robots/planar_mobile_manipulator_south.urdf",
                fs::copy_options::overwrite_existing);
  std::string moved = text;
  for (std::size_t at; (at = moved.find("../robots/")) != std::string::npos;)
    moved.replace(at, 10, "robots/");
  std::ofstream(dir / "team.yaml") << moved;
  EXPECT_NO_THROW(loadScenarioFile((dir / "team.yaml").string()));
  std::string wrong = moved;
  wrong.replace(wrong.find("ee_link: tool"), 13, "ee_link: hand");
  std::ofstream(dir / "wrong.yaml") << wrong;
  try {
    loadScenarioFile((dir / "wrong.yaml").string());
    ADD_FAILURE() << "accepted an unknown ee_link";
  } catch (const ScenarioError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("wrong.yaml:"), std::string::npos) << w;
    EXPECT_NE(w.find("agents[0].robot.file"), std::string::npos) << w;
    EXPECT_NE(w.find("planar_mobile_manipulator.urdf: ee_link: no link 'hand'"), std::string::npos)
        << w;
  }
  std::string missing = moved;
  missing.replace(missing.find("file: robots/planar_mobile_manipulator.urdf"), 43,
                  "file: robots/gone.urdf");
  std::ofstream(dir / "missing.yaml") << missing;
  try {
    loadScenarioFile((dir / "missing.yaml").string());
    ADD_FAILURE() << "accepted a missing URDF";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("gone.urdf: cannot open the URDF file"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cotrans
