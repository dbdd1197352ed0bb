# fuzz reproducer: YAML aliases (6 levels of 9) make a 1 kB file whose home_pose prints as 3 MB in the message
# (9 levels: 2 GB and minutes). Expected: a message of bounded size (the value shortened).
name: tri3
motion_pattern: 2T
home_pose: [&a0 [x, x, x, x, x, x, x, x, x], &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0], &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1], &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2], &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3], &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]]
defaults: {t_min: 0.0, t_max: 40.0, EA: 2000.0}
platform: {mass: 0.2}
cables:
  - {exit_point: [0.0, 1.0]}
  - {exit_point: [1.0, 1.0]}
  - {exit_point: [0.5, 0.0]}
