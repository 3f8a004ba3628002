# Two mobile manipulators from URDF (robots/mobile_six_axis_arm.urdf: an omnidirectional base,
# planar x, y and yaw, with the six-axis arm of robots/six_axis_arm.urdf on top) carry a 1 kg
# tray in full 6-D (task [vx, vy, vz, wx, wy, wz]): 1 m along x, 0.3 m along y, 0.05 m up and a
# 0.5 rad turn about z, farther than the arms reach, so the bases must move. 9 joints each for a
# 6-D task: each robot's null-space controller (nullspace_damping, nullspace_stiffness) holds
# the three joints the task leaves free, pulling the arm towards its start posture so that the
# base takes the motion. Every value is chosen.
# AN OPEN CASE OF ISSUE 19, not a shipped scenario: `cotrans check` accepts it and the team
# holds the start, and a 0.2 m move converges at 3.1 s with every constraint held, but under
# sqp-rti this goal (and a 0.3 rad turn alone, or a 1 m move alone) breaks the arm-speed bound
# (2 rad/s; up to 8.8) and exits 4: from t = 0 the follower's SQP ends at its 50 iterations and
# the leader's real-time iterate is not usable, so the team brakes by 0.8 s. Under Ipopt the
# leader's first 13 solves end at 200 iterations (the brake), the arm-speed bound breaks too.
# Without the leader's follower rows (carry_follower_volumes, bound_follower_*) both solvers
# diverge. apps.urdf_mobile_arms_6d_* with -DCOTRANS_OPEN_ISSUE_TESTS=ON.
name: urdf_mobile_arms_6d
dt: 0.1
horizon: 5
duration: 20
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
  goal: [1.0, 0.3, 1.02, 0, 0, 0.5]
agents:
  - name: mobile1
    robot:
      type: urdf
      file: ../../robots/mobile_six_axis_arm.urdf
      ee_link: tool0
      arm_joints: [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3]
      arm_speed_limit: 2   # rad/s, the norm of the arm's six joint speeds
      nullspace_damping: 4
      nullspace_stiffness: 4
    load_share: 0.5
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
      tau_max: .inf  # as in urdf_arms_6d.yaml: the wrists' URDF efforts are too low for the turn
    q: [-0.75, 0, 0, pi, -1.3, 1.5, -1.77, -pi/2, 0]
  - name: mobile2
    robot:
      type: urdf
      file: ../../robots/mobile_six_axis_arm.urdf
      ee_link: tool0
      arm_joints: [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3]
      arm_speed_limit: 2
      nullspace_damping: 4
      nullspace_stiffness: 4
    load_share: 0.5
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
      tau_max: .inf
    q: [0.75, 0, pi, pi, -1.3, 1.5, -1.77, -pi/2, 0]
obstacles: []
weights: {Q: 50, R: 0.01, P: 0.5, track: 1000}
epsilons: {terminal: 0.01, det: 1e-6, joint: 0.05, clearance: 0.02}
controller:
  terminal: off
  speed_margin: 0.05
  carry_follower_volumes: true
  bound_follower_arm_speeds: true
  bound_follower_joints: true
convergence: {position: 0.02, orientation: 0.02}
