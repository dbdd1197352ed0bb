# A small fuzz seed: an 8-cable spatial robot in a 2 m cube (not a real machine).
name: box8
description: fuzz seed, cables crossed along x on a small box
motion_pattern: 3R3T
home_pose: [1.0, 1.0, 1.0, 0.0, 0.0, 0.1]
defaults:
  t_min: 2.0
  t_max: 120.0
  E: 1.0e11
  S: 1.0e-6
platform:
  mass: 1.5
  com: [0.0, 0.0, -0.02]
  inertia:
    - [0.01, 0.0, 0.001]
    - [0.0, 0.012, 0.0]
    - [0.001, 0.0, 0.008]
cables:
  - {exit_point: [0, 0, 2], anchor_point: [0.1, -0.1, 0.05], name: top-a}
  - {exit_point: [2, 0, 2], anchor_point: [-0.1, -0.1, 0.05], name: top-b}
  - {exit_point: [2, 2, 2], anchor_point: [-0.1, 0.1, 0.05], t_max: 150.0}
  - {exit_point: [0, 2, 2], anchor_point: [0.1, 0.1, 0.05], l_extra: 0.5}
  - {exit_point: [0, 0, 0], anchor_point: [0.1, -0.1, -0.05], EA: 90000.0}
  - {exit_point: [2, 0, 0], anchor_point: [-0.1, -0.1, -0.05]}
  - {exit_point: [2, 2, 0], anchor_point: [-0.1, 0.1, -0.05], t_min: 3.0}
  - {exit_point: [0, 2, 0], anchor_point: [0.1, 0.1, -0.05], name: 8}
winch:
  drum_radius: 0.03
  torque_limit: 1.0
