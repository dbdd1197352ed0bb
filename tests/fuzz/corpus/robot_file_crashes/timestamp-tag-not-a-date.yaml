# fuzz reproducer: '!!timestamp x' (a value tagged as a timestamp that is not one): PyYAML raises AttributeError.
# Expected: a one-line RobotFileError naming the file and field (or a robot with finite geometry).
name: tri3
motion_pattern: 2T
home_pose: [0.4, 0.3]
defaults: {t_min: 0.0, t_max: 40.0, EA: 2000.0}
platform: {mass: !!timestamp x}
cables:
  - {exit_point: [0.0, 1.0]}
  - {exit_point: [1.0, 1.0]}
  - {exit_point: [0.5, 0.0]}
