# Two underwater vehicle-manipulators (6-DOF floating base with x-y-z Euler angles + a 3-joint
# arm, n = 9) carry a box in full 6-D task space (m = 6) in seawater: a climb of 0.2 m, a shift
# of (0.4, 0.2) m and a turn of 0.3 rad in yaw. Each vehicle is a small work-class ROV of 30 kg with an
# arm of 5 kg, trimmed slightly positive (the base displaces 0.0316 m^3, the arm links 60 % of
# their mass in water), its centre of buoyancy 0.1 m above its centre of mass, so the buoyancy
# rights it (docs/model.md, "Buoyancy"); the box is a 4 kg tool skid that displaces no water
# (the object's buoyancy is not modelled). The arm is the aerial preset's geometry (it hangs
# below the base) with heavier links. Not from the paper; every value is chosen.
name: underwater_pair
dt: 0.1
horizon: 5
duration: 12
plant_dt: 0.01
gravity: [0, 0, -9.81]
fluid:
  density: 1025        # seawater, kg/m^3

object:
  name: skid
  mass: 4.0
  size: [0.8, 0.4, 0.3]
  volume:
    semi_axes: [0.4, 0.2, 0.15]
  task: [vx, vy, vz, wx, wy, wz]
  start: [0, 0, -5.0, 0.1, -0.05, 0.2]
  goal: [0.4, 0.2, -4.8, 0.1, -0.05, 0.5]

agents:
  - name: rov1
    robot: &rov
      type: floating_base_manipulator
      base_mass: 30
      base_inertia: [1.0, 1.3, 1.5]   # a 0.6 x 0.5 x 0.4 m box
      base_volume: [0.35, 0.35, 0.2]
      base_buoyancy:
        volume: 0.0316
        center: [0, 0, 0.1]
      arm:
        - axis: [0, 0, 1]
          origin: {p: [0.05, 0.02, -0.15], R: {axis: [1, 0, 0], angle: 3.0}}
          length: 0.1
          mass: 1.5
          buoyancy_volume: 0.00088
        - axis: [0, 1, 0]
          origin: {p: [0, 0, 0.1]}
          length: 0.35
          mass: 2.0
          limits: [-2.0, 2.0]
          buoyancy_volume: 0.00117
        - axis: [0, 1, 0]
          origin: {p: [0, 0, 0.35], R: {axis: [1, 0, 0], angle: 0.2}}
          length: 0.3
          mass: 1.5
          limits: [-2.0, 2.0]
          buoyancy_volume: 0.00088
    load_share: 0.6
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
    q: [-0.55, 0.05, -4.4, 0.05, 0.1, 0.1, 0.3, 0.6, 0.9]     # grasp derived from q
  - name: rov2
    robot: *rov
    load_share: 0.4
    limits:
      u_max: [300, 300, 300, 100, 100, 100]
    q: [0.6, -0.05, -4.35, -0.05, 0.05, pi - 0.1, -0.2, 0.7, 0.6]

obstacles: []

weights:
  Q: 50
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
