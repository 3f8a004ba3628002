# Three aerial manipulators (6-DOF floating base + the default 3-joint arm, n = 9) carry a box in
# full 6-D task space (m = 6) past three spheres at three heights: a climb of 0.4 m, a shift of
# (0.4, 0.2) m and a turn about two axes (0.2 rad in roll, 0.4 rad in yaw). The arms hang below
# their bases and grasp the box's top face: aerial1 (the leader) and aerial2 at its two ends
# (x = -+0.3), aerial3 from the side (y = -0.1), all three in the same arm posture (0, 0.6, 0.9),
# each base placed so that its end effector is there (grasps derived from q). The low sphere
# (z = 0.05) lies beside the box at the start (0.076 m from it), the middle one (z = 1.3) beside
# the leader's base (closest 0.021 m at t = 0.44 s), the high one (z = 1.56) above aerial3's climb
# (closest 0.051 m at t = 0.98 s); each distance measured in a run with that sphere alone.
# Each base weighs 2 kg, not the preset's 4 kg: with 4 kg aerial2's arm speed reached 1.15
# against its bound 1 at t = 0.2 s and the run diverged (exit 4); with 3 kg every constraint
# held (arm-speed margin 0.019). The leader bounds the arm rates its object velocity implies
# through each follower's minimum-norm inverse of its grasp Jacobian (docs/controllers.md),
# which ignores how the base's and the arm's inertias share the motion: at t = 0.2 s of the
# 4 kg run that inverse gives aerial2's arm 0.16 rad/s for the plant's end-effector twist, the
# plant's arm moves at 1.15 (an open-issue test, apps.aerial_team_4kg_bases_*). The weights,
# epsilons and margins are aerial.yaml's. Not from the paper; every value is chosen.
# docs/scenario-format.md, "Shipped scenarios", has the runs.
name: aerial_team
dt: 0.1
horizon: 5
duration: 12
plant_dt: 0.01
gravity: [0, 0, -9.81]

object:
  name: box
  mass: 0.8
  inertia: [0.02, 0.05, 0.06]
  size: [0.8, 0.4, 0.3]
  volume:
    semi_axes: [0.4, 0.2, 0.15]
  task: [vx, vy, vz, wx, wy, wz]
  start: [0, 0, 0.4, 0, 0, 0]
  goal: [0.4, 0.2, 0.8, 0.2, 0, 0.4]   # 0.4 m up, roll 0.2 rad, yaw 0.4 rad (x-y-z Euler angles)

agents:
  - name: aerial1
    robot: &aerial
      type: floating_base_manipulator
      arm: default_aerial
      base_mass: 2       # chosen: the preset's 4 kg broke the arm-speed bound (above)
    load_share: 0.4
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [-0.845, 0, 1.108, 0, 0, 0, 0, 0.6, 0.9]         # end effector at (-0.3, 0, 0.55)
  - name: aerial2
    robot: *aerial
    load_share: 0.3
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [0.845, 0, 1.108, 0, 0, pi, 0, 0.6, 0.9]         # end effector at (0.3, 0, 0.55)
  - name: aerial3
    robot: *aerial
    load_share: 0.3
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [0, -0.645, 1.108, 0, 0, pi/2, 0, 0.6, 0.9]      # end effector at (0, -0.1, 0.55)

obstacles:
  - center: [0.5, -0.25, 0.05]   # low: beside the box at the start
    radius: 0.3
  - center: [-1.0, -0.5, 1.3]    # middle: beside the leader's base
    radius: 0.2
  - center: [0.12, -0.65, 1.56]  # high: above aerial3's climb
    radius: 0.2

weights:
  Q: 50      # as in aerial.yaml; with Q = 5 the team converged at 4.5 s instead of 3.5 s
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
  speed_margin: 0.05
  position_margin: 0.01  # chosen: joint limits 0.01 rad inside, at the nodes (docs/controllers.md, "Margins")
  det_margin: 0.05       # chosen: abs(det(J J^T)) >= 1.05 epsilons.det at the nodes

convergence:
  position: 0.02
  orientation: 0.02
