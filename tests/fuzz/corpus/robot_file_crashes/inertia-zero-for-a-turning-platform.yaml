# audit reproducer: a 3R3T platform without inertia loaded, and simulate failed blaming --force.
# Expected: a one-line platform.inertia error.
#
name: box
motion_pattern: 3R3T
home_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
defaults: {t_min: 5.0, t_max: 300.0, EA: 6.0e4}
platform: {mass: 3.0, inertia: [0.0, 0.0, 0.0]}
cables:
  - {exit_point: [-1.0, -1.0, 2.0], anchor_point: [-0.1, -0.1, -0.05]}
  - {exit_point: [1.0, -1.0, 2.0], anchor_point: [0.1, -0.1, -0.05]}
  - {exit_point: [1.0, 1.0, 2.0], anchor_point: [0.1, 0.1, -0.05]}
  - {exit_point: [-1.0, 1.0, 2.0], anchor_point: [-0.1, 0.1, -0.05]}
  - {exit_point: [1.0, -1.0, 0.0], anchor_point: [0.1, -0.1, 0.05]}
  - {exit_point: [-1.0, 1.0, 0.0], anchor_point: [-0.1, 0.1, 0.05]}
  - {exit_point: [-1.0, -1.0, 0.0], anchor_point: [-0.1, -0.1, 0.05]}
  - {exit_point: [1.0, 1.0, 0.0], anchor_point: [0.1, 0.1, 0.05]}
