// A robot's model as Python sees it: RobotModel's fields, and its kinematics and dynamics
// (model/robot_algorithms.hpp) evaluated at given joint positions and velocities. Every
// evaluation checks the sizes of its arguments (the library's vectors have fixed maxima).
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "cotrans/io/urdf_robot.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace py = pybind11;

namespace cotrans::python {

namespace {

// v as a VecJ of the robot's nq entries, or ValueError naming the argument
VecJ<double> joints(const RobotModel& r, const Eigen::VectorXd& v, const char* what) {
  if (v.size() != r.nq())
    throw py::value_error(
        std::string(what) + ": " + std::to_string(r.nq()) + " values expected (robot '" + r.name +
        "' has nq = " + std::to_string(r.nq()) + "), got " + std::to_string(v.size()));
  if (!v.allFinite()) throw py::value_error(std::string(what) + ": finite values expected");
  return VecJ<double>(v);
}

VecT<double> taskVector(const RobotModel& r, const Eigen::VectorXd& v, const char* what) {
  if (v.size() != r.m())
    throw py::value_error(std::string(what) + ": " + std::to_string(r.m()) +
                          " values expected (the robot's task dimension m), got " +
                          std::to_string(v.size()));
  return VecT<double>(v);
}

// rows of one 3-vector per link (nq x 3)
Eigen::MatrixXd perLink(const RobotModel& r, const std::array<Vec3<double>, kMaxJoints>& a) {
  Eigen::MatrixXd out(r.nq(), 3);
  for (int k = 0; k < r.nq(); ++k) out.row(k) = a[static_cast<std::size_t>(k)].transpose();
  return out;
}

py::dict forwardKinematicsDict(const RobotModel& r, const Eigen::VectorXd& q) {
  RobotData d(r);
  forwardKinematics(r, d, joints(r, q, "q"));
  py::list R_links;
  for (int k = 0; k < r.nq(); ++k)
    R_links.append(Eigen::Matrix3d(d.R_link[static_cast<std::size_t>(k)]));
  py::dict out;
  out["p_E"] = Eigen::Vector3d(d.p_E);
  out["R_E"] = Eigen::Matrix3d(d.R_E);
  out["p_links"] = perLink(r, d.p_link);
  out["R_links"] = py::module_::import("numpy").attr("array")(R_links);
  out["p_com"] = perLink(r, d.p_com);
  out["axes"] = perLink(r, d.axis);
  return out;
}

// J (task rows, m x nq) or J6 (6 x nq) at q
Eigen::MatrixXd jacobianAt(const RobotModel& r, const Eigen::VectorXd& q, bool spatial) {
  RobotData d(r);
  forwardKinematics(r, d, joints(r, q, "q"));
  computeJacobian(r, d);
  return spatial ? Eigen::MatrixXd(d.J6) : Eigen::MatrixXd(d.J);
}

Eigen::MatrixXd massMatrixAt(const RobotModel& r, const Eigen::VectorXd& q) {
  RobotData d(r);
  forwardKinematics(r, d, joints(r, q, "q"));
  computeMassMatrix(r, d);
  return Eigen::MatrixXd(d.B);
}

// tau = B qdd + N qd + gravity_scale g_q (recursive Newton-Euler)
Eigen::VectorXd inverseDynamicsAt(const RobotModel& r, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                  double gravity_scale) {
  RobotData d(r);
  forwardKinematics(r, d, joints(r, q, "q"));
  rnea(r, d, joints(r, qd, "qd"), joints(r, qdd, "qdd"), gravity_scale);
  return Eigen::VectorXd(d.tau);
}

// qdd = B^-1 (tau - h) of the free chain
Eigen::VectorXd forwardDynamicsAt(const RobotModel& r, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& qd, const Eigen::VectorXd& tau) {
  RobotData d(r);
  const VecJ<double> qv = joints(r, q, "q"), qdv = joints(r, qd, "qd");
  forwardKinematics(r, d, qv);
  computeMassMatrix(r, d);
  rnea(r, d, qdv, VecJ<double>(VecJ<double>::Zero(r.nq())), 1.0);
  const VecJ<double> h = d.tau;
  return Eigen::MatrixXd(d.B).ldlt().solve(Eigen::VectorXd(joints(r, tau, "tau") - h));
}

// every term of eq. (manipulator task space dynamics) at (q, qd): computeAgentTerms
py::dict agentTermsDict(const RobotModel& r, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  RobotData d(r);
  const VecJ<double> qv = joints(r, q, "q"), qdv = joints(r, qd, "qd");
  computeAgentTerms(r, d, qv, qdv);
  py::dict out;
  out["p_E"] = Eigen::Vector3d(d.p_E);
  out["R_E"] = Eigen::Matrix3d(d.R_E);
  out["J"] = Eigen::MatrixXd(d.J);
  out["J6"] = Eigen::MatrixXd(d.J6);
  out["Jdot_qdot"] = Eigen::VectorXd(d.Jdot_qdot);
  out["B"] = Eigen::MatrixXd(d.B);
  out["h"] = Eigen::VectorXd(d.h);
  out["g_q"] = Eigen::VectorXd(d.g_q);
  out["M"] = Eigen::MatrixXd(d.M);
  out["Cv"] = Eigen::VectorXd(d.Cv);
  out["g"] = Eigen::VectorXd(d.g);
  out["Binv_JT"] = Eigen::MatrixXd(d.Binv_JT);
  out["tau_bar"] = Eigen::VectorXd(nullSpaceTorque(r, d, qv, qdv));
  return out;
}

Eigen::MatrixXd coriolisAt(const RobotModel& r, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& qd) {
  auto ad = std::make_unique<RobotDataTpl<AD>>(r);  // large: on the heap
  MatJJ<double> N(r.nq(), r.nq());
  coriolisMatrix(r, *ad, joints(r, q, "q"), joints(r, qd, "qd"), N);
  return Eigen::MatrixXd(N);
}

double energyAt(const RobotModel& r, const Eigen::VectorXd& q, const Eigen::VectorXd* qd) {
  RobotData d(r);
  forwardKinematics(r, d, joints(r, q, "q"));
  if (!qd) return potentialEnergy(r, d);
  computeMassMatrix(r, d);
  return kineticEnergy(d, joints(r, *qd, "qd"));
}

Eigen::VectorXd jointTorqueAt(const RobotModel& r, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& u) {
  RobotData d(r);
  forwardKinematics(r, d, joints(r, q, "q"));
  computeJacobian(r, d);
  return Eigen::VectorXd(jointTorque(d, taskVector(r, u, "u")));
}

template <class F>
Eigen::VectorXd jointField(const RobotModel& r, F f) {
  Eigen::VectorXd v(r.nq());
  for (int k = 0; k < r.nq(); ++k) v(k) = f(r.joints[static_cast<std::size_t>(k)]);
  return v;
}

py::list linkVolumes(const RobotModel& r) {
  py::list links;
  for (const Link& l : r.links) {
    py::list vs;
    for (const Ellipsoid& e : l.volumes) {
      py::dict d;
      d["center"] = Eigen::Vector3d(e.center);
      d["semi_axes"] = Eigen::Vector3d(e.semi_axes);
      d["R"] = Eigen::Matrix3d(e.R);
      vs.append(d);
    }
    links.append(vs);
  }
  return links;
}

void bindRobotFields(py::class_<RobotModel>& c) {
  c.def_readonly("name", &RobotModel::name)
      .def_property_readonly("nq", &RobotModel::nq, "number of joints n_i")
      .def_property_readonly("m", &RobotModel::m, "task-space dimension")
      .def_property_readonly("joint_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> n;
                               for (const Joint& j : r.joints) n.push_back(j.name);
                               return n;
                             })
      .def_property_readonly(
          "joint_types",
          [](const RobotModel& r) {
            std::vector<std::string> n;
            for (const Joint& j : r.joints)
              n.push_back(j.type == JointType::kRevolute ? "revolute" : "prismatic");
            return n;
          })
      .def_property_readonly("link_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> n;
                               for (const Link& l : r.links) n.push_back(l.name);
                               return n;
                             })
      .def_property_readonly("volumes", &linkVolumes,
                             "each link's bounding ellipsoids (link frame): center, semi_axes, R")
      .def_property_readonly("link_masses",
                             [](const RobotModel& r) {
                               Eigen::VectorXd v(r.nq());
                               for (int k = 0; k < r.nq(); ++k)
                                 v(k) = r.links[static_cast<std::size_t>(k)].mass;
                               return v;
                             })
      .def_readonly("fluid_density", &RobotModel::fluid_density,
                    "density rho of the fluid the robot moves in [kg/m^3] (0: none)")
      .def_property_readonly(
          "link_buoyancy_volumes",
          [](const RobotModel& r) {
            Eigen::VectorXd v(r.nq());
            for (int k = 0; k < r.nq(); ++k)
              v(k) = r.links[static_cast<std::size_t>(k)].buoyancy_volume;
            return v;
          },
          "each link's displaced volume V_k [m^3] (0: none)")
      .def_property_readonly(
          "link_buoyancy_centers",
          [](const RobotModel& r) {
            Eigen::MatrixXd centers(r.nq(), 3);
            for (int k = 0; k < r.nq(); ++k)
              centers.row(k) = r.links[static_cast<std::size_t>(k)].buoyancy_center.transpose();
            return centers;
          },
          "each link's centre of buoyancy (link frame), nq x 3")
      .def_property_readonly(
          "buoyant_masses",
          [](const RobotModel& r) {
            Eigen::VectorXd v(r.nq());
            for (int k = 0; k < r.nq(); ++k) v(k) = r.buoyantMass(k);
            return v;
          },
          "rho V_k of each link: the negative mass at its centre of buoyancy in g_q (kg)");
}

void bindRobotLimits(py::class_<RobotModel>& c) {
  c.def_property_readonly(
       "task",
       [](const RobotModel& r) {
         std::vector<std::string> t;
         for (TaskComponent k : r.task) t.push_back(velocityName(k));
         return t;
       },
       "the task rows of [v; omega]: vx vy vz wx wy wz")
      .def_property_readonly(
          "lower",
          [](const RobotModel& r) { return jointField(r, [](const Joint& j) { return j.lower; }); })
      .def_property_readonly(
          "upper",
          [](const RobotModel& r) { return jointField(r, [](const Joint& j) { return j.upper; }); })
      .def_property_readonly("velocity_limits",
                             [](const RobotModel& r) {
                               return jointField(r,
                                                 [](const Joint& j) { return j.velocity_limit; });
                             })
      .def_property_readonly("gravity",
                             [](const RobotModel& r) { return Eigen::Vector3d(r.gravity); })
      .def_readonly("arm_joints", &RobotModel::arm_joints, "0-based joint indices of the arm")
      .def_readonly("arm_speed_limit", &RobotModel::arm_speed_limit)
      .def("validate", &RobotModel::validate, "ValueError naming the field when inconsistent")
      .def(
          "to_mjcf", [](const RobotModel& r) { return robotToMjcf(r); },
          "the robot alone as a MuJoCo MJCF document (model/mjcf.hpp)")
      .def("__repr__", [](const RobotModel& r) {
        return "<cotrans.Robot '" + r.name + "': nq " + std::to_string(r.nq()) + ", m " +
               std::to_string(r.m()) + ">";
      });
}

void bindRobotKinematics(py::class_<RobotModel>& c) {
  c.def("forward_kinematics", &forwardKinematicsDict, py::arg("q"),
        "p_E, R_E (end effector, world), p_links, R_links (link frames), p_com, axes")
      .def(
          "jacobian",
          [](const RobotModel& r, const Eigen::VectorXd& q) { return jacobianAt(r, q, false); },
          py::arg("q"), "task-space Jacobian J_i (m x nq), eq. (diff_kinematics_2)")
      .def(
          "spatial_jacobian",
          [](const RobotModel& r, const Eigen::VectorXd& q) { return jacobianAt(r, q, true); },
          py::arg("q"), "[v_E; omega] = J6 qdot (6 x nq, world frame, at p_E)")
      .def("joint_torque", &jointTorqueAt, py::arg("q"), py::arg("u"),
           "tau_i = J_i^T u_i, eq. (tau and u)");
}

void bindRobotDynamics(py::class_<RobotModel>& c) {
  c.def("mass_matrix", &massMatrixAt, py::arg("q"), "joint-space inertia B_i(q) (nq x nq)")
      .def("inverse_dynamics", &inverseDynamicsAt, py::arg("q"), py::arg("qd"), py::arg("qdd"),
           py::arg("gravity_scale") = 1.0, "tau = B qdd + N qd + g_q (recursive Newton-Euler)")
      .def("forward_dynamics", &forwardDynamicsAt, py::arg("q"), py::arg("qd"), py::arg("tau"),
           "qdd = B^-1 (tau - N qd - g_q) of the free chain")
      .def(
          "gravity_torque",
          [](const RobotModel& r, const Eigen::VectorXd& q) {
            const Eigen::VectorXd z = Eigen::VectorXd::Zero(r.nq());
            return inverseDynamicsAt(r, q, z, z, 1.0);
          },
          py::arg("q"), "joint-space gravity g_{q_i}(q)")
      .def(
          "bias_forces",
          [](const RobotModel& r, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
            return inverseDynamicsAt(r, q, qd, Eigen::VectorXd::Zero(r.nq()), 1.0);
          },
          py::arg("q"), py::arg("qd"), "h = N(q, qd) qd + g_q(q)")
      .def("coriolis_matrix", &coriolisAt, py::arg("q"), py::arg("qd"),
           "N(q, qd) from the Christoffel symbols (dB/dt - 2N skew-symmetric)")
      .def("agent_terms", &agentTermsDict, py::arg("q"), py::arg("qd"),
           "J, Jdot_qdot, B, h, g_q and the task-space M, Cv, g of eq. (manipulator task space "
           "dynamics), and the null-space torque tau_bar")
      .def(
          "kinetic_energy",
          [](const RobotModel& r, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
            return energyAt(r, q, &qd);
          },
          py::arg("q"), py::arg("qd"))
      .def(
          "potential_energy",
          [](const RobotModel& r, const Eigen::VectorXd& q) { return energyAt(r, q, nullptr); },
          py::arg("q"));
}

Pose poseOf(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Pose pose;
  pose.p = p;
  pose.R = R;
  return pose;
}

// one ellipsoid of a dict {center, semi_axes[, R]} (link frame), ValueError naming `where`
Ellipsoid ellipsoidOf(const py::handle& h, const std::string& where) {
  if (!py::isinstance<py::dict>(h))
    throw py::value_error(where + ": a dict {center, semi_axes[, R]} expected");
  const py::dict d = h.cast<py::dict>();
  for (const auto& kv : d) {
    const std::string key = py::str(kv.first);
    if (key != "center" && key != "semi_axes" && key != "R")
      throw py::value_error(where + "." + key + ": unknown field (center, semi_axes, R)");
  }
  Ellipsoid e;
  if (!d.contains("center") || !d.contains("semi_axes"))
    throw py::value_error(where + ": center and semi_axes expected");
  e.center = d["center"].cast<Eigen::Vector3d>();
  e.semi_axes = d["semi_axes"].cast<Eigen::Vector3d>();
  if (d.contains("R")) e.R = d["R"].cast<Eigen::Matrix3d>();
  if (!(e.semi_axes.array() > 0.0).all())
    throw py::value_error(where + ".semi_axes: positive values expected");
  return e;
}

// UrdfRobotOptions::volumes of {link: [ellipsoid dict, ...]}
std::map<std::string, std::vector<Ellipsoid>> volumesOf(const py::dict& volumes) {
  std::map<std::string, std::vector<Ellipsoid>> out;
  for (const auto& kv : volumes) {
    const std::string link = py::str(kv.first);
    const py::list list = kv.second.cast<py::list>();
    for (std::size_t k = 0; k < list.size(); ++k)
      out[link].push_back(ellipsoidOf(list[k], "volumes." + link + "[" + std::to_string(k) + "]"));
  }
  return out;
}

// robotFromUrdfFile with the caller's task (default all six rows) and name, validated
RobotModel urdfRobot(const std::string& path, const std::string& ee_link,
                     const std::string& root_link, const Eigen::Vector3d& base_p,
                     const Eigen::Matrix3d& base_R, const Eigen::Vector3d& ee_p,
                     const Eigen::Matrix3d& ee_R, const std::vector<std::string>& unbounded,
                     const std::vector<std::string>& task, const std::string& name,
                     const py::dict& volumes) {
  UrdfRobotOptions o;
  o.volumes = volumesOf(volumes);
  o.ee_link = ee_link;
  o.root_link = root_link;
  o.base = poseOf(base_p, base_R);
  o.ee = poseOf(ee_p, ee_R);
  o.unbounded = unbounded;
  RobotModel r = robotFromUrdfFile(path, o);
  r.name = name.empty() ? std::filesystem::path(path).stem().string() : name;
  r.task.clear();
  for (const std::string& t : task) {
    int k = 0;
    while (k < 6 && t != velocityName(static_cast<TaskComponent>(k))) ++k;
    if (k == 6) throw py::value_error("task: vx, vy, vz, wx, wy or wz expected, got '" + t + "'");
    r.task.push_back(static_cast<TaskComponent>(k));
  }
  r.validate();
  return r;
}

}  // namespace

void bindRobot(py::module_& m) {
  py::class_<RobotModel> c(m, "Robot",
                           "One agent's serial chain (cotrans::RobotModel): fields, kinematics, "
                           "dynamics. q, qd, qdd, tau: arrays of nq values; u: of m values.");
  bindRobotFields(c);
  bindRobotLimits(c);
  bindRobotKinematics(c);
  bindRobotDynamics(c);
  m.def("robot_from_urdf", &urdfRobot, py::arg("path"), py::arg("ee_link"),
        py::arg("root_link") = std::string(), py::arg("base_p") = Eigen::Vector3d::Zero().eval(),
        py::arg("base_R") = Eigen::Matrix3d::Identity().eval(),
        py::arg("ee_p") = Eigen::Vector3d::Zero().eval(),
        py::arg("ee_R") = Eigen::Matrix3d::Identity().eval(),
        py::arg("unbounded") = std::vector<std::string>(),
        py::arg("task") = std::vector<std::string>{"vx", "vy", "vz", "wx", "wy", "wz"},
        py::arg("name") = std::string(), py::arg("volumes") = py::dict(),
        "the chain from root_link to ee_link of a URDF file (io/urdf_robot.hpp); ValueError "
        "names the file and the link or joint at fault");
}

}  // namespace cotrans::python
