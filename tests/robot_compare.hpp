// Exact comparison of two robot descriptions, every field bit for bit (gtest expectations).
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "cotrans/model/robot.hpp"

namespace cotrans::test {

inline void expectSameEllipsoid(const Ellipsoid& a, const Ellipsoid& b, const std::string& what) {
  EXPECT_EQ(a.center, b.center) << what;
  EXPECT_EQ(a.semi_axes, b.semi_axes) << what;
  EXPECT_EQ(a.R, b.R) << what;
}

/// Every field of two RobotModels is equal (exact doubles).
inline void expectSameRobot(const RobotModel& a, const RobotModel& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.joints.size(), b.joints.size()) << a.name;
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    const Joint &ja = a.joints[k], &jb = b.joints[k];
    const std::string w = a.name + " joint " + ja.name;
    EXPECT_EQ(ja.name, jb.name) << w;
    EXPECT_EQ(ja.type, jb.type) << w;
    EXPECT_EQ(ja.axis, jb.axis) << w;
    EXPECT_EQ(ja.origin.p, jb.origin.p) << w;
    EXPECT_EQ(ja.origin.R, jb.origin.R) << w;
    EXPECT_EQ(ja.lower, jb.lower) << w;
    EXPECT_EQ(ja.upper, jb.upper) << w;
    EXPECT_EQ(ja.velocity_limit, jb.velocity_limit) << w;
    EXPECT_EQ(ja.effort_limit, jb.effort_limit) << w;
    EXPECT_EQ(ja.effort_rate_limit, jb.effort_rate_limit) << w;
  }
  ASSERT_EQ(a.links.size(), b.links.size()) << a.name;
  for (std::size_t k = 0; k < a.links.size(); ++k) {
    const Link &la = a.links[k], &lb = b.links[k];
    const std::string w = a.name + " link " + la.name;
    EXPECT_EQ(la.name, lb.name) << w;
    EXPECT_EQ(la.mass, lb.mass) << w;
    EXPECT_EQ(la.com, lb.com) << w;
    EXPECT_EQ(la.inertia, lb.inertia) << w;
    EXPECT_EQ(la.buoyancy_volume, lb.buoyancy_volume) << w;
    EXPECT_EQ(la.buoyancy_center, lb.buoyancy_center) << w;
    ASSERT_EQ(la.volumes.size(), lb.volumes.size()) << w;
    for (std::size_t v = 0; v < la.volumes.size(); ++v)
      expectSameEllipsoid(la.volumes[v], lb.volumes[v], w);
  }
  EXPECT_EQ(a.ee.p, b.ee.p) << a.name;
  EXPECT_EQ(a.ee.R, b.ee.R) << a.name;
  EXPECT_EQ(a.task, b.task) << a.name;
  EXPECT_EQ(a.gravity, b.gravity) << a.name;
  EXPECT_EQ(a.fluid_density, b.fluid_density) << a.name;
  EXPECT_EQ(a.arm_joints, b.arm_joints) << a.name;
  EXPECT_EQ(a.arm_speed_limit, b.arm_speed_limit) << a.name;
  EXPECT_EQ(a.nullspace_damping, b.nullspace_damping) << a.name;
  EXPECT_EQ(a.nullspace_stiffness, b.nullspace_stiffness) << a.name;
  EXPECT_EQ(a.nullspace_posture, b.nullspace_posture) << a.name;
  EXPECT_EQ(a.passive_damping, b.passive_damping) << a.name;
}

}  // namespace cotrans::test
