name: point5
description: >
  Example 3T point-mass robot with 5 cables (redundancy 2), designed for cdpr's examples and
  tests (not a real machine): four exit points on the top corners of a 2 x 2 x 2 m cube and one
  at the centre of its floor, every cable attached at the point P.
source: >
  Designed by the cdpr developers for the examples; E S of a 1 mm^2 steel-like cable (assumed).
motion_pattern: 3T
home_pose: [1.0, 1.0, 1.0]
defaults:
  t_min: 5.0
  t_max: 200.0
  EA: 100000.0
platform:
  mass: 2.0
cables:
  - {exit_point: [0.0, 0.0, 2.0]}
  - {exit_point: [2.0, 0.0, 2.0]}
  - {exit_point: [2.0, 2.0, 2.0]}
  - {exit_point: [0.0, 2.0, 2.0]}
  - {exit_point: [1.0, 1.0, 0.0]}
