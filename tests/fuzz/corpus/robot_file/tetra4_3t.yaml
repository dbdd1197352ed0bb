name: tetra4
source: fuzz seed, a point mass under three masts and one floor cable
motion_pattern: 3T
home_pose: [0.5, 0.4, 0.6]
defaults: {t_min: 0.5, t_max: 60.0}
platform: {mass: 0.5}
cables:
  - {exit_point: [0.0, 0.0, 1.2], EA: 20000.0}
  - {exit_point: [1.0, 0.0, 1.2], EA: 20000.0}
  - {exit_point: [0.5, 1.0, 1.2], E: 2.0e10, S: 1.0e-6}
  - {exit_point: [0.5, 0.4, 0.0], EA: 20000.0, name: floor}
