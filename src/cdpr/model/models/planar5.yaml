name: planar5
description: >
  Example planar 1R2T robot with 5 cables (redundancy 2), designed for cdpr's examples and
  tests (not a real machine): a 2.0 x 1.5 m frame in the x-z plane, a 0.2 x 0.1 m platform.
source: >
  Designed by the cdpr developers for the examples; E S of a 1 mm^2 steel-like cable (assumed).
motion_pattern: 1R2T
home_pose: [1.0, 0.75, 0.0]     # [x, z, theta]
defaults:
  t_min: 5.0
  t_max: 150.0
  EA: 100000.0
platform:
  mass: 2.0
  inertia: [0.00333, 0.00833, 0.00833]   # only Iyy (rotation about y) matters in the plane
cables:
  - {exit_point: [0.0, 1.5], anchor_point: [-0.1,  0.05]}
  - {exit_point: [2.0, 1.5], anchor_point: [ 0.1,  0.05]}
  - {exit_point: [2.0, 0.0], anchor_point: [ 0.1, -0.05]}
  - {exit_point: [0.0, 0.0], anchor_point: [-0.1, -0.05]}
  - {exit_point: [1.0, 1.5], anchor_point: [ 0.0,  0.05]}
