# Two aerial manipulators (6-DOF floating base + 3-joint arm, n = 9) carry a box in full 6-D
# task space (m = 6): the aerial team of the unit tests (tests/team_fixtures.hpp, makeAerialTeam)
# as a scenario file. The floating-base leader's terminal weight is the LQR cost-to-go on the
# object's state (lqrTerminalWeight, n_i > m). Each robot has 3 joints more than its task: its
# null-space controller (nullspace_damping, nullspace_stiffness; docs/model.md, "Over-actuated
# agents") damps them and holds the arm near its start posture. Not from the paper; every value
# is chosen.
name: aerial
dt: 0.1
horizon: 5
# duration: measured with the null-space posture term projected (docs/model.md): after the goal
# the posture term returns each arm to its start posture, a slow self-motion during which the box
# is off by up to 0.017 m (sqp-rti, at 6 s) and 0.0105 m (centralized, at 9.5 s); below 0.01 from
# 9 s (sqp-rti) and 10.5 s (centralized) on, 0.0003 and 0.0016 m at 20 s
duration: 20
plant_dt: 0.01
gravity: [0, 0, -9.81]

object:
  name: box
  mass: 0.8
  inertia: [0.02, 0.05, 0.06]
  volume:
    semi_axes: [0.4, 0.2, 0.15]
  task: [vx, vy, vz, wx, wy, wz]
  start: [0, 0, 0.4, 0.1, -0.05, 0.2]   # the fixture's p_O and x-y-z Euler angles
  goal: [0.4, 0.2, 0.6, 0.1, -0.05, 0.2]

agents:
  - name: aerial1
    robot:
      type: floating_base_manipulator
      arm: default_aerial
    load_share: 0.6
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [-0.55, 0.05, 1.0, 0.05, 0.1, 0.1, 0.3, 0.6, 0.9]     # grasp derived from q
  - name: aerial2
    robot:
      type: floating_base_manipulator
      arm: default_aerial
    load_share: 0.4
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [0.6, -0.05, 1.05, -0.05, 0.05, pi - 0.1, -0.2, 0.5, 1.0]

obstacles: []

weights:
  Q: 50      # chosen: with Q = 0.5 the follower's arm reached its joint limit before the goal
  R: 0.01
  P: 0.5
  track: 1000

epsilons:
  terminal: 0.01
  det: 1e-6
  joint: 0.05
  clearance: 0.05

controller:
  terminal: off
  speed_margin: 0.05   # chosen: the arm-speed bound held with 0.018 to spare under sqp-rti
  position_margin: 0.01  # chosen: joint limits 0.01 rad inside, at the nodes (docs/controllers.md, "Margins")
  det_margin: 0.05       # chosen: abs(det(J J^T)) >= 1.05 epsilons.det at the nodes

convergence:
  position: 0.02
  orientation: 0.02
