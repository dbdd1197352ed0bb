# fuzz reproducer: mass 1e308 (finite): m g overflows. Was a plain ValueError from Robot's home-pose check;
# fixed on main 56bd4fb ('platform.mass: its weight, mass x gravity, overflows'), kept as a regression test.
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
