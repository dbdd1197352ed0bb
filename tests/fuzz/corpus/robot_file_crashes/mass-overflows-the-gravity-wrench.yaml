# fuzz reproducer: mass 1e308 (finite) passes the checks; then Robot's home-pose check raises a plain ValueError
# 'optimally_safe: invalid input: the pose has a non-finite coordinate' (the pose is finite; m g overflows).
# Expected: a one-line RobotFileError naming the file and field (or a robot with finite geometry).
name: tri3
motion_pattern: 2T
home_pose: [0.4, 0.3]
defaults: {t_min: 0.0, t_max: 40.0, EA: 2000.0}
platform: {mass: 1.0e308}
cables:
  - {exit_point: [0.0, 1.0]}
  - {exit_point: [1.0, 1.0]}
  - {exit_point: [0.5, 0.0]}
