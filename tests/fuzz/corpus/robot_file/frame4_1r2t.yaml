name: frame4
motion_pattern: 1R2T
gravity: [0.0, 0.0, -9.81]
home_pose: [0.5, 0.5, 0.05]
defaults: {t_min: 1.0, t_max: 80.0, EA: 50000.0, l_extra: 0.2}
platform: {mass: 0.8, com: [0.0, 0.0, 0.01], inertia: [0.001, 0.002, 0.001]}
cables:
  - {exit_point: [0.0, 1.0], anchor_point: [-0.05, 0.02]}
  - {exit_point: [1.0, 0.0, 1.0], anchor_point: [0.05, 0.0, 0.02]}
  - {exit_point: [1.0, 0.0], anchor_point: [0.05, -0.02]}
  - {exit_point: [0.0, 0.0, 0.0], anchor_point: [-0.05, 0.0, -0.02]}
