# A heterogeneous team (issue 19): two aerial manipulators (6-DOF floating base + the default
# 3-joint arm, n = 9, 2 kg bases as in aerial_team.yaml) and one ground mobile manipulator
# (robots/mobile_six_axis_arm.urdf: a planar base, x, y and yaw, on a 44 kg chassis with the
# six-axis arm on top, n = 9) carry a 1 kg tray in full 6-D (task [vx, vy, vz, wx, wy, wz], the
# task every member supports): 0.3 m along x, 0.15 m along y, 0.08 m up, a roll of 0.1 rad and a
# yaw of 0.3 rad, past one sphere. aerial1 (the leader) grasps the tray's +x end from above,
# ground its -x end from the side (its start posture that of tests/data/urdf_mobile_arms_6d.yaml),
# aerial2 its -y side from above; the aerial arms in aerial_team.yaml's posture (0, 0.6, 0.9), each
# base placed so that its end effector is there (grasps derived from q). The sphere lies beside
# the tray's path on the +y side: the closest approach is at t = 0.72 s (0.007 m, the separation
# at its bound 0.02), 0.031 m at the goal.
# Who leads matters: with ground as the leader (the same file, agents reordered) the followers
# could not follow 235 and 214 of the 250 leader plans and aerial2's arm speed broke its bound 1
# from t = 1.95 s on (up to 5.79; exit 4). With aerial1 leading, the goal is limited by the ground
# robot's arm speed (min margin 0.311 of 2 rad/s: its heavy chassis barely moves, the arm takes
# the motion): a goal of (0.4, 0.2, 1.1, 0.1, 0, 0.4) broke it (2.36 at t = 0.95 s, exit 4).
# The null-space controllers (docs/model.md, "Over-actuated agents"): the aerial agents keep the
# preset's gains (damping 2, stiffness 1), ground urdf_mobile_arms_6d.yaml's 4 and 4. With the
# posture term projected onto the null space of J the team holds its goal for 40 s (sqp-rti and
# Ipopt, every hard constraint held, 4e-5 m off at 40 s); after the first approach at about 3 s
# the arms' return to their postures moves the tray (0.019 m, 0.032 rad at 5 s) and the runs
# converge at 9.0 s (sqp-rti; 8.6 s Ipopt, 2.9 s centralized). Unprojected, the posture term
# drove aerial1's pitch2 joint away from its posture into its tightened limit 1.94 at 23.9 s
# (exit 1 in a 40 s run), and this file set the aerial agents' stiffness to 0.
# The weights, epsilons and margins are urdf_arms_6d.yaml's. Not from the paper; every value is
# chosen. docs/scenario-format.md, "Shipped scenarios", has the runs.
name: mixed_team
dt: 0.1
horizon: 5
duration: 25
plant_dt: 0.01
gravity: [0, 0, -9.81]

object:
  name: tray
  mass: 1.0
  size: [0.5, 0.3, 0.02]
  volume:
    semi_axes: [0.3, 0.2, 0.05]
  task: [vx, vy, vz, wx, wy, wz]
  start: [0, 0, 0.969, 0, 0, 0]
  goal: [0.3, 0.15, 1.05, 0.1, 0, 0.3]   # roll 0.1 rad, yaw 0.3 rad (x-y-z Euler angles)

agents:
  - name: aerial1
    robot: &aerial
      type: floating_base_manipulator
      arm: default_aerial
      base_mass: 2       # chosen, as in aerial_team.yaml
    load_share: 0.3
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [0.845, 0, 1.538, 0, 0, pi, 0, 0.6, 0.9]         # end effector above the tray's +x end
  - name: ground
    robot:
      type: urdf
      file: ../robots/mobile_six_axis_arm.urdf   # relative to this file's folder
      ee_link: tool0
      arm_joints: [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3]
      arm_speed_limit: 2   # rad/s, the norm of the arm's six joint speeds
      nullspace_damping: 4
      nullspace_stiffness: 4  # as in urdf_mobile_arms_6d.yaml
    load_share: 0.5
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
      tau_max: .inf  # as in urdf_arms_6d.yaml: the wrists' URDF efforts are too low for a turn
    q: [-0.75, 0, 0, pi, -1.3, 1.5, -1.77, -pi/2, 0]  # tool at the tray's -x end
  - name: aerial2
    robot: *aerial
    load_share: 0.2
    limits:
      u_max: [150, 150, 150, 60, 60, 60]
    q: [0, -0.645, 1.538, 0, 0, pi/2, 0, 0.6, 0.9]      # end effector above the tray's -y side

obstacles:
  - center: [0, 0.4, 1.0]   # beside the tray's path, +y side
    radius: 0.15

weights: {Q: 50, R: 0.01, P: 0.5, track: 1000}
epsilons: {terminal: 0.01, det: 1e-6, joint: 0.05, clearance: 0.02}
controller:
  terminal: off
  speed_margin: 0.05
  position_margin: 0.01  # chosen: joint limits 0.01 rad inside, at the nodes (docs/controllers.md, "Margins")
  det_margin: 0.05       # chosen: abs(det(J J^T)) >= 1.05 epsilons.det at the nodes
convergence: {position: 0.02, orientation: 0.02}
