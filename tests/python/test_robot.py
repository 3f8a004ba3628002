"""A robot's model from Python: forward kinematics, Jacobians, mass matrix and dynamics terms,
checked against known values (the C++ tests' and the paper's), each other and finite
differences; robots from URDF."""
import math
import os

import numpy as np
import pytest

import cotrans


@pytest.fixture(scope="module")
def paper():
    return cotrans.paper_scenario()


def test_fields_of_the_paper_robot(paper):
    r = paper.robots[0]
    assert (r.name, r.nq, r.m) == ("agent1", 4, 4)
    assert r.joint_names == ["x_B", "y_B", "a1", "a2"]
    assert r.joint_types == ["prismatic", "prismatic", "revolute", "revolute"]
    assert r.task == ["vx", "vy", "vz", "wx"]
    assert r.arm_joints == [2, 3]
    assert r.arm_speed_limit == 1.0
    np.testing.assert_array_equal(r.gravity, [0, 0, -9.81])


def test_forward_kinematics_puts_the_object_at_the_papers_start(paper):
    # agent 1 at q_1(0) = [0.5, 0, pi/4, pi/4]: the end effector at [0.5, -(1 + sqrt 2/2),
    # 0.2 + sqrt 2/2], and the grasp p_EO = [-0.5, 0, 0.5] puts the object at the paper's
    # x_O(0) = [0, -(1.5 + sqrt 2/2), 0.2 + sqrt 2/2]
    r = paper.robots[0]
    fk = r.forward_kinematics(paper.q0[0])
    s = math.sqrt(2) / 2
    np.testing.assert_allclose(fk["p_E"], [0.5, -(1 + s), 0.2 + s], atol=1e-12)
    p_O = fk["p_E"] + fk["R_E"] @ np.array([-0.5, 0, 0.5])
    np.testing.assert_allclose(p_O, [0, -(1.5 + s), 0.2 + s], atol=1e-12)
    np.testing.assert_allclose(fk["R_E"] @ fk["R_E"].T, np.eye(3), atol=1e-12)
    assert fk["p_links"].shape == (4, 3) and fk["R_links"].shape == (4, 3, 3)


def test_jacobian_determinant_is_minus_l1_sin_a1(paper):
    # the C++ test Robot.PaperExampleJacobianDeterminantIsMinusL1SinA1
    rng = np.random.default_rng(1)
    for r in paper.robots:
        for _ in range(20):
            q = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-3, 3),
                          rng.uniform(-3, 3)])
            assert np.linalg.det(r.jacobian(q)) == pytest.approx(-math.sin(q[2]), abs=1e-12)


def test_spatial_jacobian_is_the_derivative_of_forward_kinematics(paper):
    r = paper.robots[1]
    q = np.array([0.3, -4.0, -0.6, 0.4])
    J6 = r.spatial_jacobian(q)
    assert J6.shape == (6, 4)
    h = 1e-6
    for k in range(r.nq):
        dq = np.zeros(r.nq)
        dq[k] = h
        fp, fm = r.forward_kinematics(q + dq), r.forward_kinematics(q - dq)
        np.testing.assert_allclose((fp["p_E"] - fm["p_E"]) / (2 * h), J6[:3, k], atol=1e-8)
        dR = (fp["R_E"] - fm["R_E"]) / (2 * h) @ r.forward_kinematics(q)["R_E"].T
        omega = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(omega, J6[3:, k], atol=1e-8)
    np.testing.assert_allclose(r.jacobian(q), J6[[0, 1, 2, 3], :])


def test_mass_matrix_and_dynamics_agree(paper):
    r = paper.robots[0]
    q, qd = np.array([0.5, 0.1, 0.7, 0.3]), np.array([0.2, -0.1, 0.4, -0.3])
    B = r.mass_matrix(q)
    np.testing.assert_allclose(B, B.T, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(B) > 0)
    # B e_k from inverse dynamics without gravity and velocities
    cols = [r.inverse_dynamics(q, np.zeros(4), np.eye(4)[k], gravity_scale=0.0) for k in range(4)]
    np.testing.assert_allclose(np.array(cols).T, B, atol=1e-12)
    # the base carries the whole robot: gravity does not push the prismatic base joints
    g = r.gravity_torque(q)
    assert g[0] == pytest.approx(0, abs=1e-12) and g[1] == pytest.approx(0, abs=1e-12)
    # forward and inverse dynamics are inverse to each other; h = N qd + g_q, N from Christoffel
    tau = np.array([1.0, -2.0, 0.5, 0.3])
    qdd = r.forward_dynamics(q, qd, tau)
    np.testing.assert_allclose(r.inverse_dynamics(q, qd, qdd), tau, atol=1e-10)
    N = r.coriolis_matrix(q, qd)
    np.testing.assert_allclose(r.bias_forces(q, qd), N @ qd + g, atol=1e-10)
    assert r.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ B @ qd)


def test_agent_terms_are_the_task_space_dynamics(paper):
    r = paper.robots[2]
    q, qd = paper.q0[2], np.array([0.1, 0.2, -0.3, 0.1])
    t = r.agent_terms(q, qd)
    J, B = t["J"], t["B"]
    # M_i = (J B^-1 J^T)^-1, g_i = M_i J B^-1 g_q (eq. (manipulator task space dynamics))
    np.testing.assert_allclose(t["M"], np.linalg.inv(J @ np.linalg.solve(B, J.T)), rtol=1e-10)
    np.testing.assert_allclose(t["g"], t["M"] @ J @ np.linalg.solve(B, t["g_q"]), rtol=1e-10,
                               atol=1e-12)
    u = np.array([1.0, 2.0, 3.0, 0.5])
    np.testing.assert_allclose(r.joint_torque(q, u), J.T @ u)
    np.testing.assert_allclose(t["tau_bar"], np.zeros(4))  # n_i = m: no null space


def test_wrong_sizes_are_value_errors(paper):
    r = paper.robots[0]
    with pytest.raises(ValueError, match=r"q: 4 values expected.*got 3"):
        r.forward_kinematics([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="u: 4 values expected"):
        r.joint_torque(np.zeros(4), np.zeros(6))
    with pytest.raises(ValueError, match="finite"):
        r.mass_matrix([0, 0, float("nan"), 0])


def test_urdf_robot_is_the_paper_robot(source_dir, paper):
    # the C++ test UrdfRobot.UrdfTeamIsThePaperTeam: the shipped URDF is the planar preset
    urdf = os.path.join(source_dir, "robots", "planar_mobile_manipulator.urdf")
    r = cotrans.robot_from_urdf(urdf, "tool", unbounded=["x_B", "y_B"],
                                task=["vx", "vy", "vz", "wx"], name="u1")
    assert (r.name, r.nq, r.joint_names) == ("u1", 4, ["x_B", "y_B", "a1", "a2"])
    ref = paper.robots[0]
    q, qd = np.array([0.2, -0.4, 0.6, -0.2]), np.array([0.1, 0.0, 0.3, -0.2])
    np.testing.assert_allclose(r.forward_kinematics(q)["p_E"], ref.forward_kinematics(q)["p_E"],
                               atol=1e-12)
    np.testing.assert_allclose(r.mass_matrix(q), ref.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(r.bias_forces(q, qd), ref.bias_forces(q, qd), atol=1e-12)
    with pytest.raises(ValueError, match="no_such_link"):
        cotrans.robot_from_urdf(urdf, "no_such_link")
    with pytest.raises(ValueError, match="task"):
        cotrans.robot_from_urdf(urdf, "tool", unbounded=["x_B", "y_B"], task=["vq"])


def test_six_axis_urdf_arm_is_the_scenarios_arm(source_dir):
    # scenarios/urdf_arms_6d.yaml's arm1: robots/six_axis_arm.urdf at base p = [-0.75, 0, 0]
    sc = cotrans.load_scenario(os.path.join(source_dir, "scenarios", "urdf_arms_6d.yaml"))
    ref = sc.robots[0]
    r = cotrans.robot_from_urdf(os.path.join(source_dir, "robots", "six_axis_arm.urdf"), "tool0",
                                base_p=[-0.75, 0, 0])
    assert (r.nq, r.m, ref.nq, ref.m) == (6, 6, 6, 6)
    q = sc.q0[0]
    qd = np.array([0.1, -0.2, 0.3, 0.0, 0.1, -0.1])
    np.testing.assert_allclose(r.forward_kinematics(q)["p_E"], ref.forward_kinematics(q)["p_E"],
                               atol=1e-12)
    np.testing.assert_allclose(r.jacobian(q), ref.jacobian(q), atol=1e-12)
    t, t_ref = r.agent_terms(q, qd), ref.agent_terms(q, qd)
    for k in ("B", "M", "Cv", "g"):
        np.testing.assert_allclose(t[k], t_ref[k], rtol=1e-10, atol=1e-10)
    # the base is fixed at [-0.75, 0, 0]: the first link frame sits above it
    np.testing.assert_allclose(r.forward_kinematics(q)["p_links"][0][:2], [-0.75, 0], atol=1e-12)


MESH_URDF = """<?xml version="1.0"?>
<robot name="m">
  <link name="root"/>
  <link name="l1">
    <inertial><origin xyz="0 0 0.2"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><mesh filename="l1.stl"/></geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="j" type="revolute"><parent link="root"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/></joint>
  <joint name="f" type="fixed"><parent link="l1"/><child link="tool"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>
"""


def test_urdf_meshes_need_volumes(tmp_path):
    path = tmp_path / "m.urdf"
    path.write_text(MESH_URDF)
    task = ["vx", "vy", "wz"]  # a revolute joint about z with the tool 0.3 m out
    with pytest.raises(ValueError, match="l1.*mesh|mesh.*l1"):
        cotrans.robot_from_urdf(str(path), "tool", task=task)
    vol = {"l1": [{"center": [0, 0, 0.2], "semi_axes": [0.05, 0.05, 0.25]}]}
    r = cotrans.robot_from_urdf(str(path), "tool", task=task, volumes=vol)
    assert (r.name, r.nq, r.task) == ("m", 1, task)
    np.testing.assert_allclose(r.volumes[0][0]["semi_axes"], [0.05, 0.05, 0.25])
    # the tool 0.3 m out along the link's x, at q = pi/2 along world y, 0.1 m up
    np.testing.assert_allclose(r.forward_kinematics([math.pi / 2])["p_E"], [0, 0.3, 0.1],
                               atol=1e-12)
    with pytest.raises(ValueError, match=r"volumes\.l1\[0\]\.size: unknown field"):
        cotrans.robot_from_urdf(str(path), "tool", task=task,
                                volumes={"l1": [{"center": [0, 0, 0], "size": 1}]})
    with pytest.raises(ValueError, match="task: component 0 of \\[v; omega\\] is left out"):
        cotrans.robot_from_urdf(str(path), "tool", task=["wz"], volumes=vol)


def test_buoyancy_of_an_underwater_robot():
    # scenarios/underwater_pair.yaml: seawater, a 30 kg ROV displacing 0.0316 m^3 with its centre
    # of buoyancy 0.1 m above its centre of mass, and three arm links with their own volumes
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    sc = cotrans.load_scenario(os.path.join(root, "scenarios", "underwater_pair.yaml"))
    r = sc.robots[0]
    assert r.fluid_density == 1025.0
    V = r.link_buoyancy_volumes
    assert V.shape == (r.nq,)
    assert math.isclose(V.sum(), 0.0316 + 0.00088 + 0.00117 + 0.00088, rel_tol=1e-12)
    np.testing.assert_allclose(r.buoyant_masses, 1025.0 * V, rtol=1e-15)
    C = r.link_buoyancy_centers
    assert C.shape == (r.nq, 3)
    base = int(np.argmax(V))  # the base body carries the hull's volume
    np.testing.assert_allclose(C[base], [0, 0, 0.1], atol=1e-15)
    # held still, the vertical base joint carries the weight in water: sum (m_k - rho V_k) g
    z = r.joint_types.index("prismatic") + 2
    tau = r.inverse_dynamics(sc.q0[0], np.zeros(r.nq), np.zeros(r.nq))
    wet = (r.link_masses - r.buoyant_masses).sum() * 9.81
    assert math.isclose(tau[z], wet, rel_tol=1e-9), (tau[z], wet)
    # in air (the paper's robots) nothing is buoyant
    p = cotrans.paper_scenario().robots[0]
    assert p.fluid_density == 0.0 and not p.buoyant_masses.any()
