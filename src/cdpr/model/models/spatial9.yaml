name: spatial9
description: >
  Example fully constrained 3R3T robot with 9 cables (redundancy 3), designed for cdpr's
  examples and tests (not a real machine): a 4 x 4 x 4 m frame, cables from its eight corners
  and from the middle of one top edge, a 0.3 x 0.3 x 0.2 m platform.
source: >
  Designed by the cdpr developers for the examples (anchor points chosen for the largest
  tension margin at the home pose, about 110 N); E S of a 0.6 mm^2 steel-like cable (assumed).
motion_pattern: 3R3T
home_pose: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
defaults:
  t_min: 5.0
  t_max: 300.0
  EA: 60000.0
winch:          # assumed: sized so that G torque_limit / r (333 N) is above t_max
  drum_radius: 0.03       # m
  gear_ratio: 10.0
  rotor_inertia: 5.0e-5   # kg m^2
  drum_inertia: 1.0e-4    # kg m^2
  torque_limit: 1.0       # N m at the motor: 333 N at the cable
  speed_limit: 314.159    # rad/s at the motor (3000 rpm)
platform:
  mass: 5.0
  inertia: [0.05, 0.05, 0.08]
cables:
  - {exit_point: [-2.0, -2.0, 4.0], anchor_point: [-0.15,  0.15,  0.1]}
  - {exit_point: [ 2.0, -2.0, 4.0], anchor_point: [ 0.15,  0.15, -0.1]}
  - {exit_point: [ 2.0,  2.0, 4.0], anchor_point: [ 0.15, -0.15, -0.1]}
  - {exit_point: [-2.0,  2.0, 4.0], anchor_point: [-0.15, -0.15, -0.1]}
  - {exit_point: [-2.0, -2.0, 0.0], anchor_point: [ 0.15,  0.15,  0.1]}
  - {exit_point: [ 2.0, -2.0, 0.0], anchor_point: [ 0.15,  0.15, -0.1]}
  - {exit_point: [ 2.0,  2.0, 0.0], anchor_point: [ 0.15, -0.15,  0.1]}
  - {exit_point: [-2.0,  2.0, 0.0], anchor_point: [-0.15, -0.15,  0.1]}
  - {exit_point: [ 0.0, -2.0, 4.0], anchor_point: [-0.15, -0.15,  0.1]}
