// libFuzzer target: URDF text -> the serial chain of a robot (robotFromUrdf, io/urdf_robot.hpp),
// to the link "tool" from the URDF's root, then with its collisions replaced and its first
// joint unbounded. A ScenarioError is the expected answer to bad input; anything else escaping
// (another exception, a crash, a sanitizer report, a hang) is a finding. Seeds: robots/*.urdf.
// Build and run: fuzz/run.sh (docs/scenario-format.md, "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <string>

#include "cotrans/io/urdf_robot.hpp"
#include "cotrans/problem/spec_checker.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cotrans::UrdfRobotOptions o;
  o.ee_link = "tool";
  cotrans::RobotModel r;
  try {
    r = cotrans::robotFromUrdf(text, o, "fuzz.urdf");
  } catch (const cotrans::ScenarioError&) {
    return 0;
  }
  // the same chain again with its volumes given and its first joint unbounded
  for (const cotrans::Link& l : r.links) o.volumes[l.name] = {cotrans::Ellipsoid{}};
  if (!r.joints.empty()) o.unbounded = {r.joints.front().name};
  try {
    (void)cotrans::robotFromUrdf(text, o, "fuzz.urdf");
  } catch (const cotrans::ScenarioError&) {
  }
  return 0;
}
