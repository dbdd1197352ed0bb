# audit reproducer: an inertia no rigid body has (the largest principal moment above the sum of the
# other two) loaded, and MuJoCo then rejected the exported model. Expected: a one-line
# platform.inertia error naming the principal moments.
name: box
motion_pattern: 3R3T
home_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
defaults: {t_min: 5.0, t_max: 300.0, EA: 6.0e4}
platform: {mass: 3.0, inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.5]]}
cables:
  - {exit_point: [-1.0, -1.0, 2.0], anchor_point: [-0.1, -0.1, -0.05]}
  - {exit_point: [1.0, -1.0, 2.0], anchor_point: [0.1, -0.1, -0.05]}
  - {exit_point: [1.0, 1.0, 2.0], anchor_point: [0.1, 0.1, -0.05]}
  - {exit_point: [-1.0, 1.0, 2.0], anchor_point: [-0.1, 0.1, -0.05]}
  - {exit_point: [1.0, -1.0, 0.0], anchor_point: [0.1, -0.1, 0.05]}
  - {exit_point: [-1.0, 1.0, 0.0], anchor_point: [-0.1, 0.1, 0.05]}
  - {exit_point: [-1.0, -1.0, 0.0], anchor_point: [-0.1, -0.1, 0.05]}
  - {exit_point: [1.0, 1.0, 0.0], anchor_point: [0.1, 0.1, 0.05]}
