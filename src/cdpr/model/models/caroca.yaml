name: caroca
description: >
  CAROCA: an 8-cable 6-DOF CDPR (IRT Jules Verne / LIRMM), CASPR's "original" cable set.
source: >
  Geometry, platform and limits as published in CASPR's model files (darwinlau/CASPR,
  BSD-3-Clause, models/SCDM/spatial_manipulators/CAROCA, cable set "original"). Cable 7's exit
  point x = 1.359 is kept as published; by the frame's symmetry it is probably 1.350.
  CASPR gives no cable stiffness: E S is ASSUMED here (E = 100 GPa, S = 3.14 mm^2, a 2 mm
  cable), for stiffness and simulation examples only.
motion_pattern: 3R3T
home_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
defaults:
  t_min: 0.0
  t_max: 1000.0
  E: 100.0e9      # ASSUMED (not in the source)
  S: 3.14e-6      # ASSUMED (not in the source)
winch:          # ASSUMED (not in the source): sized so that G torque_limit / r = t_max
  drum_radius: 0.05       # m
  gear_ratio: 10.0
  rotor_inertia: 3.0e-4   # kg m^2, a ~1 kW servo rotor
  drum_inertia: 2.0e-3    # kg m^2, a 1.6 kg drum of 0.05 m radius
  torque_limit: 5.0       # N m at the motor: 1000 N at the cable
  speed_limit: 314.159    # rad/s at the motor (3000 rpm)
platform:
  mass: 30.0
  com: [0.0, 0.0, -0.0738]
  inertia: [1.078, 0.82, 1.341]
cables:
  - {exit_point: [ 1.659, -2.850, 3.221], anchor_point: [ 0.16,  0.14,  0.105]}
  - {exit_point: [ 1.350, -3.159, 3.221], anchor_point: [-0.13, -0.21, -0.105]}
  - {exit_point: [-1.350, -3.159, 3.221], anchor_point: [ 0.13, -0.21,  0.105]}
  - {exit_point: [-1.659, -2.850, 3.221], anchor_point: [-0.16,  0.14, -0.105]}
  - {exit_point: [-1.659,  2.850, 3.221], anchor_point: [-0.16, -0.14,  0.105]}
  - {exit_point: [-1.350,  3.159, 3.221], anchor_point: [ 0.13,  0.21, -0.105]}
  - {exit_point: [ 1.359,  3.159, 3.221], anchor_point: [-0.13,  0.21,  0.105]}   # 1.359 as published (probably 1.350)
  - {exit_point: [ 1.659,  2.850, 3.221], anchor_point: [ 0.16, -0.14, -0.105]}
