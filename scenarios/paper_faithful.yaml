# The paper's example with the paper's own controller settings, where the paper gives them,
# and no additions of ours: cost u^T R u (not about gravity compensation), P = 0.5 I, the hard
# terminal set V_1(e_N) <= epsilon_1, a leader that ignores the followers' bodies, arm rates and
# joint limits, no clearance or speed margins. Kept so that the paper-faithful formulation can
# be rerun; docs/controllers.md reports what it does (it does not reach the goal) and why the
# built-in paper.yaml departs from it. Geometry and everything else as in paper.yaml.
name: paper_faithful
dt: 0.1          # h = 0.1 s (paper)
horizon: 5       # N = 5 stages, T_p = N h = 0.5 s (paper)
duration: 60     # 60 s simulated (paper)
plant_dt: 0.01   # chosen: plant RK4 step and constraint-check grid, 10 per sampling period (docs/plants.md)
gravity: [0, 0, -9.81]

object:
  name: plate
  mass: 0.5                 # chosen
  size: [1, 0.05, 1]        # chosen: a 1 x 1 x 0.05 m plate; thin along the object's y axis
  volume:
    semi_axes: [0.75, 0.1, 0.75]  # chosen: encloses the plate
  task: [vx, vy, vz, wx]    # x_O = [x, y, z, phi] (paper)
  start: [0, -(1.5 + sqrt(2)/2), 0.2 + sqrt(2)/2, pi/2]  # [0, -2.2071, 0.9071, pi/2] (paper)
  goal: [5, -(1.5 + sqrt(2)/2), 0.2 + sqrt(2)/2, pi/2]   # [5, -2.2071, 0.9071, pi/2] (paper)

agents:
  # robot parameters not listed take the defaults of docs/scenario-format.md: h = 0.2, l1 = 1
  # (pinned by the paper's numbers), l2 = 1 (chosen split of l2 + d = 1.5), masses and volumes
  # chosen (docs/model.md)
  - name: agent1
    robot:
      type: planar_mobile_manipulator
      a1_limits: [0, pi/2]       # eps < a11 < pi/2 - eps (paper)
      a2_limits: [-pi/2, pi/2]   # -pi/2 + eps < a12 < pi/2 - eps (paper)
      arm_speed_limit: 1         # ||alpha_dot|| <= 1 (paper)
    grasp:
      p_EO: [-0.5, 0, 0.5]               # dx_1 = -0.5, d = 0.5
      R_EO: {axis: [1, 0, 0], angle: 0}  # eta_1 = 0
    load_share: 0.3                      # c_1 (paper)
    limits:
      u_max: 8.5                         # |u_1j| <= 8.5 (paper)
      du_max: 40                         # chosen: |du/dt| <= 40 per component
    q: [0.5, 0, pi/4, pi/4]              # q_1(0) (paper)
  - name: agent2
    robot:
      type: planar_mobile_manipulator
      a1_limits: [-pi/2, 0]      # -pi/2 + eps < a21 < -eps (paper)
      a2_limits: [-pi/2, pi/2]
      arm_speed_limit: 1
    grasp:
      p_EO: [0, 0, 0.5]
      R_EO: {axis: [1, 0, 0], angle: pi}  # eta_2 = pi
    load_share: 0.5
    limits: {u_max: 8.5, du_max: 40}
    q: [0, -(3 + sqrt(2)), -pi/4, -pi/4]  # q_2(0) = [0, -4.4142, -pi/4, -pi/4] (paper)
  - name: agent3
    robot:
      type: planar_mobile_manipulator
      a1_limits: [-pi/2, 0]      # erratum: agent 3 mirrors agent 2 (the paper lists i in {1, 2})
      a2_limits: [-pi/2, pi/2]
      arm_speed_limit: 1
    grasp:
      p_EO: [0.5, 0, 0.5]
      R_EO: {axis: [1, 0, 0], angle: pi}
    load_share: 0.2
    limits: {u_max: 8.5, du_max: 40}
    q: [-0.5, -(3 + sqrt(2)), -pi/4, -pi/4]

obstacles:
  - center: [2.5, -(1.5 + sqrt(2)/2), 1]  # [2.5, -2.2071, 1] (paper)
    radius: sqrt(0.2)                     # (paper)

weights:
  Q: 0.5      # Q = 0.5 I_8 (paper)
  R: 0.5      # R = 0.5 I_4 (paper)
  P: 0.5      # P = 0.5 I_8 (paper), used as given (lqr_terminal_weight: false)
  track: 1000 # chosen: followers' weight on [x_O - ref; v_O - ref]

epsilons:
  terminal: 0.01   # chosen: epsilon_1 of the terminal set
  det: 0.01        # chosen: |det(J J^T)| >= 0.01
  joint: 0.05      # chosen: the eps of the joint limits
  clearance: 0     # the paper: sigma >= 0

controller:
  terminal: hard   # the paper's terminal set
  terminal_penalty: 100
  substeps: 1
  speed_margin: 0
  brake_gain: 5        # chosen: fallback u = u_g - 5 v_O (agent/fallback.hpp)
  track_tolerance: 0.05  # chosen: a follower flags a leader plan it misses by more than this
  gravity_compensated_cost: false
  lqr_terminal_weight: false
  carry_follower_volumes: false
  carry_lower_priority_volumes: false  # the paper: lower-priority agents held at q_l(t_j)
  bound_follower_arm_speeds: false
  bound_follower_joints: false

solver:
  max_iterations: 200
  tolerance: 1.0e-6
  max_cpu_time_s: 2
  warm_start: true

convergence:
  position: 0.01     # m
  orientation: 0.01  # rad
