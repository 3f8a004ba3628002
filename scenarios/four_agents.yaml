# Four ground vehicles with planar 2-DOF arms (the paper's robot) carry the paper's 1 x 1 m plate
# 4 m along x and 1 m along y past one spherical obstacle. Two agents stand north of the plate
# and grasp its north edge at x = -+0.35, two stand south and grasp its south edge at x = -+0.35,
# each in the paper's start posture (a1 = +-pi/4, a2 = +-pi/4), so the start is the paper's
# start pose of the plate with four grasp points. The load is shared equally.
# Field reference: docs/scenario-format.md.
name: four_agents
dt: 0.1
horizon: 5
duration: 60
plant_dt: 0.01   # chosen: plant RK4 step and constraint-check grid (docs/plants.md)

object:
  name: plate
  mass: 0.8                    # a heavier plate than the paper's, four carriers
  size: [1, 0.05, 1]           # 1 x 1 m in world x-y at phi = pi/2, thin along the object's y
  volume:
    semi_axes: [0.75, 0.1, 0.75]
  task: [vx, vy, vz, wx]
  start: [0, -(1.5 + sqrt(2)/2), 0.2 + sqrt(2)/2, pi/2]
  goal: [4, -(1.5 + sqrt(2)/2) + 1, 0.2 + sqrt(2)/2, pi/2]

agents:
  # north agents: bases at y = 0, arms reaching south (eps < a1 < pi/2 - eps)
  - name: north_east
    robot:
      type: planar_mobile_manipulator
      a1_limits: [0, pi/2]
      a2_limits: [-pi/2, pi/2]
    grasp:
      p_EO: [-0.35, 0, 0.5]              # E at x = 0.35 on the north edge
      R_EO: {axis: [1, 0, 0], angle: 0}
    load_share: 0.25
    limits: {u_max: 8.5, du_max: 40}
    q: [0.35, 0, pi/4, pi/4]
  - name: north_west
    robot:
      type: planar_mobile_manipulator
      a1_limits: [0, pi/2]
      a2_limits: [-pi/2, pi/2]
    grasp:
      p_EO: [0.35, 0, 0.5]               # E at x = -0.35 on the north edge
      R_EO: {axis: [1, 0, 0], angle: 0}
    load_share: 0.25
    limits: {u_max: 8.5, du_max: 40}
    q: [-0.35, 0, pi/4, pi/4]
  # south agents: bases at y = -(3 + sqrt(2)), arms reaching north (-pi/2 + eps < a1 < -eps)
  - name: south_east
    robot:
      type: planar_mobile_manipulator
      a1_limits: [-pi/2, 0]
      a2_limits: [-pi/2, pi/2]
    grasp:
      p_EO: [-0.35, 0, 0.5]              # E at x = 0.35 on the south edge
      R_EO: {axis: [1, 0, 0], angle: pi}
    load_share: 0.25
    limits: {u_max: 8.5, du_max: 40}
    q: [0.35, -(3 + sqrt(2)), -pi/4, -pi/4]
  - name: south_west
    robot:
      type: planar_mobile_manipulator
      a1_limits: [-pi/2, 0]
      a2_limits: [-pi/2, pi/2]
    grasp:
      p_EO: [0.35, 0, 0.5]               # E at x = -0.35 on the south edge
      R_EO: {axis: [1, 0, 0], angle: pi}
    load_share: 0.25
    limits: {u_max: 8.5, du_max: 40}
    q: [-0.35, -(3 + sqrt(2)), -pi/4, -pi/4]

obstacles:
  # near the middle of the straight path from start to goal (which passes (2, -1.7071)),
  # 0.1 to its north
  - center: [2, -1.6, 1]
    radius: 0.4

weights:
  Q: 0.5
  R: 0.5
  P: 0.5
  track: 1000

epsilons:
  terminal: 0.01
  det: 0.01
  joint: 0.05
  clearance: 0.1

controller:
  terminal: off
  terminal_penalty: 100
  substeps: 1
  speed_margin: 0.05     # chosen: speeds within 95% of their bounds at the nodes (intersample overshoot, team mismatch)
  position_margin: 0.01  # chosen: joint limits 0.01 rad inside, at the nodes (docs/controllers.md, "Margins")
  det_margin: 0.05       # chosen: abs(det(J J^T)) >= 1.05 epsilons.det at the nodes
  brake_gain: 5        # chosen: fallback u = u_g - 5 v_O (agent/fallback.hpp)
  track_tolerance: 0.05  # chosen: a follower flags a leader plan it misses by more than this
  gravity_compensated_cost: true
  lqr_terminal_weight: true
  carry_follower_volumes: true
  bound_follower_arm_speeds: true
  bound_follower_joints: true

solver:
  max_iterations: 200
  tolerance: 1.0e-6
  max_cpu_time_s: 2
  warm_start: true   # primal-dual warm start from the shifted previous solution

convergence:
  position: 0.01
  orientation: 0.01
