# The paper's example with Problem 1's joint input bounds (Section 4, the set U_1) on the
# leader: |tau_k| <= 8.8 and |tau_dot_k| <= 50 on each of its four joints, tau = J^T u (eq. tau
# and u; the base joints' are the forces on the base). Without them (paper.yaml) the leader's
# joints reach |tau| 8.61 and |tau_dot| 57.4: both bounds, tightened by 5 % in the OCPs
# (torque_margin), are active. Everything else is scenarios/paper.yaml. The followers have no
# joint bounds: a follower with bounds the leader does not plan for fights the plan (the
# leader's exact follower rows bound them: controller.bound_follower_inputs).
# Field reference: docs/scenario-format.md ("Joint input bounds").
name: paper_torque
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
      tau_max: 8.8                       # Problem 1's |tau_k| <= 8.8 on every joint
      dtau_max: 50                       # and |tau_dot_k| <= 50 per s (chosen)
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
  P: 0.5      # P = 0.5 I_8 (paper); replaced by the LQR cost-to-go (controller.lqr_terminal_weight)
  track: 1000 # chosen: followers' weight on [x_O - ref; v_O - ref]

epsilons:
  terminal: 0.01   # chosen: epsilon_1 of the terminal set
  det: 0.01        # chosen: |det(J J^T)| >= 0.01
  joint: 0.05      # chosen: the eps of the joint limits
  clearance: 0.1   # chosen: sigma >= 0.1 absorbs intersample and tracking errors

controller:
  terminal: off    # terminal cost only; hard is the paper's terminal set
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
  position: 0.01     # m
  orientation: 0.01  # rad
