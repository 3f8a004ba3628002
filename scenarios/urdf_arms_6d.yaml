# Two six-axis arms from URDF (robots/six_axis_arm.urdf, fixed bases 1.5 m apart, facing each
# other) carry a 1 kg tray in full 6-D (task [vx, vy, vz, wx, wy, wz]): 0.1 m along x and y,
# 0.08 m up and a 0.3 rad turn about z. Issue 19's first URDF team. Every value is chosen (no
# paper gives it). The grasps are derived from the start configurations (the tools face each
# other 0.65 m apart, the tray's centre between them). Measured on this repository's rk4 and
# MuJoCo plants, decentralized, sqp-rti: converged at about 3.8 s, every hard constraint held
# (apps.urdf_arms_6d_sqp-rti_*); docs/scenario-format.md lists what does not hold yet
# (centralized, Ipopt).
name: urdf_arms_6d
dt: 0.1
horizon: 5
duration: 15
plant_dt: 0.01
gravity: [0, 0, -9.81]
object:
  name: tray
  mass: 1.0
  size: [0.5, 0.3, 0.02]
  volume:
    semi_axes: [0.3, 0.2, 0.05]
  task: [vx, vy, vz, wx, wy, wz]
  start: [0, 0, 0.669, 0, 0, 0]
  goal: [0.1, 0.1, 0.75, 0, 0, 0.3]
agents:
  # the robots' files are relative to this file's folder; base: where the URDF's root stands
  - name: arm1
    robot:
      type: urdf
      file: ../robots/six_axis_arm.urdf
      ee_link: tool0
      base: {p: [-0.75, 0, 0]}
      arm_joints: [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3]
      arm_speed_limit: 2   # rad/s, the norm of all six joint speeds
    load_share: 0.5
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
      # the URDF's efforts (150 N m, wrists 28 N m) replaced by none: this turn in 6-D asks the
      # wrists for up to 47 N m, and with the wrists bounded the short horizon (0.5 s) plans
      # motions it cannot stop in time (the arm-speed bound breaks at 2.3 s; issue 19)
      tau_max: .inf
    q: [pi, -1.3, 1.5, -1.77, -pi/2, 0]
  - name: arm2
    robot:
      type: urdf
      file: ../robots/six_axis_arm.urdf
      ee_link: tool0
      base: {p: [0.75, 0, 0], R: {axis: [0, 0, 1], angle: pi}}
      arm_joints: [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3]
      arm_speed_limit: 2
    load_share: 0.5
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
      tau_max: .inf  # as arm1's
    q: [pi, -1.3, 1.5, -1.77, -pi/2, 0]
obstacles: []
weights: {Q: 50, R: 0.01, P: 0.5, track: 1000}  # R 0.001: arm speeds 60% over their bound
epsilons: {terminal: 0.01, det: 1e-6, joint: 0.05, clearance: 0.02}
controller:
  terminal: off
  speed_margin: 0.05
  position_margin: 0.01  # chosen: joint limits 0.01 rad inside, at the nodes (docs/controllers.md, "Margins")
  det_margin: 0.05       # chosen: abs(det(J J^T)) >= 1.05 epsilons.det at the nodes
  carry_follower_volumes: true
  bound_follower_arm_speeds: true
  bound_follower_joints: true
convergence: {position: 0.02, orientation: 0.02}
