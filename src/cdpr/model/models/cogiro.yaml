name: cogiro
description: >
  CoGiRo: a large suspended 8-cable 6-DOF CDPR (LIRMM / Tecnalia), about 15 x 11 x 6 m.
source: >
  Geometry, mass, inertia and tension limits as published in CASPR's model files
  (darwinlau/CASPR, BSD-3-Clause, data/model_config/models/SCDM/spatial_manipulators/CoGiRo:
  CoGiRo_cables.xml cable set "original", CoGiRo_bodies.xml), which cite Gouttefarde et al.,
  "Geometry Selection of a Redundantly Actuated Cable-Suspended Parallel Robot", IEEE T-RO 2015.
  CASPR gives no cable stiffness: E S is ASSUMED here (E = 100 GPa, S = 12.57 mm^2, a 4 mm
  synthetic/steel cable), for stiffness and simulation examples only.
motion_pattern: 3R3T
home_pose: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
defaults:
  t_min: 100.0
  t_max: 5000.0
  E: 100.0e9      # ASSUMED (not in the source)
  S: 12.57e-6     # ASSUMED (not in the source)
winch:          # ASSUMED (not in the source): sized so that G torque_limit / r = t_max
  drum_radius: 0.1        # m
  gear_ratio: 20.0
  rotor_inertia: 1.0e-3   # kg m^2, a ~3 kW servo rotor
  drum_inertia: 0.05      # kg m^2, a 10 kg drum of 0.1 m radius
  torque_limit: 25.0      # N m at the motor: 5000 N at the cable
  speed_limit: 314.159    # rad/s at the motor (3000 rpm)
platform:
  mass: 91.058
  com: [-0.034, -0.013, 0.264]
  inertia:        # at the centre of mass; CASPR's Ixy, Ixz, Iyz are the off-diagonal entries
    - [36.598, -0.453, 3.012]
    - [-0.453, 35.982, -1.539]
    - [3.012, -1.539, 25.439]
cables:
  - {exit_point: [-7.1775, -5.4361, 5.3911], anchor_point: [ 0.5032, -0.4928,  0.0000]}
  - {exit_point: [-7.4594, -5.1504, 5.3999], anchor_point: [-0.5097,  0.3508,  0.9976]}
  - {exit_point: [-7.3911,  5.1940, 5.3976], anchor_point: [-0.5032, -0.2700,  0.0000]}
  - {exit_point: [-7.1026,  5.4753, 5.4094], anchor_point: [ 0.4960,  0.3561,  0.9996]}
  - {exit_point: [ 7.2398,  5.3759, 5.4093], anchor_point: [-0.5032,  0.4928,  0.0000]}
  - {exit_point: [ 7.5208,  5.0851, 5.4200], anchor_point: [ 0.4998, -0.3404,  0.9991]}
  - {exit_point: [ 7.4461, -5.2539, 5.3874], anchor_point: [ 0.5021,  0.2750, -0.0007]}
  - {exit_point: [ 7.1608, -5.5342, 5.3973], anchor_point: [-0.5045, -0.3463,  0.9976]}
