# fuzz reproducer: an exit point at 1e155 m (finite) passes the checks, but its cable length overflows; Robot's home-pose
# check raises a plain ValueError 'optimally_safe: invalid input: the pose has a non-finite coordinate'
# (before the overflow checks of main 7b748e7 the robot loaded with an infinite cable length).
# Expected: a one-line RobotFileError naming the file and field (or a robot with finite geometry).
name: tri3
motion_pattern: 2T
home_pose: [0.4, 0.3]
defaults: {t_min: 0.0, t_max: 40.0, EA: 2000.0}
platform: {mass: 0.2}
cables:
  - {exit_point: [0.0, 1.0]}
  - {exit_point: [1.0, 1.0]}
  - {exit_point: [1.0e155, 0.0]}
