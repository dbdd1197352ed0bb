# fuzz reproducer: com 1e308 (finite): c x m g overflows. On main 56bd4fb a RobotFileError that names no field:
# 'the robot's numbers overflow at its home pose (barycenter: invalid input: the pose has a non-finite coordinate)'
# (the pose is finite; the field is platform.com). Before 56bd4fb: a plain ValueError.
# Expected: a one-line RobotFileError naming the file and field (or a robot with finite geometry).
name: frame3
motion_pattern: 1R2T
home_pose: [0.5, 0.5, 0.0]
defaults: {t_min: 0.0, t_max: 80.0, EA: 50000.0}
platform: {mass: 0.8, com: [1.0e308, 0.0, 0.0], inertia: [0.001, 0.002, 0.001]}
cables:
  - {exit_point: [0.0, 1.0], anchor_point: [-0.05, 0.02]}
  - {exit_point: [1.0, 1.0], anchor_point: [0.05, 0.02]}
  - {exit_point: [0.5, 0.0], anchor_point: [0.0, -0.02]}
