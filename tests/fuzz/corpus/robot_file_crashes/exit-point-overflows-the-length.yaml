# fuzz reproducer: an exit point at 1e155 m (finite): its cable length overflows. The robot loaded with an infinite
# length (c3381bd), then raised a plain ValueError (7b748e7); fixed on main 56bd4fb ('cables[2]: its length at the
# home pose overflows'), kept as a regression test.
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
