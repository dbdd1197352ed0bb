name: rowc_pulleys
description: >
  ROWC with swivelling pulleys at its exit points (the shipped rowc otherwise): an 8-cable,
  fully-constrained 6-DOF CDPR. The real
  prototype's geometry is not published; this model is an APPROXIMATION built to behave like the
  seed study's figures (frame 3.0 m wide along x and 1.5 m high along z, exit points in two
  planes y = 0.14 m and y = 0.56 m, a 0.2 x 0.1 x 0.3 m platform).
source: >
  Geometry and parameters from the cdpr project's foundation issue (approximation of the ROWC
  prototype of the seed study on stiffness-oriented tension distribution). Inertia: a uniform box
  of 3 kg and 0.2 x 0.1 x 0.3 m, diag(m (b^2 + c^2) / 12, ...) = diag(0.025, 0.0325, 0.0125).
  Pulleys: ASSUMED (radius and axes), see the defaults.
motion_pattern: 3R3T
gravity: [0.0, 0.0, -9.81]
home_pose: [1.5, 0.35, 0.59, 0.0, 0.0, 0.0]
defaults:
  t_min: 10.0
  t_max: 200.0
  E: 80.0e9       # Pa
  S: 0.75e-6      # m^2 (E S = 60 kN)
  # ASSUMED: the seed gives no pulley data. A 20 mm pulley (the range 5-30 mm of small CDPRs) at
  # every exit point, the cables running up the frame's posts from winches at their feet (axis +z).
  pulley: {radius: 0.02, axis: [0.0, 0.0, 1.0]}
platform:
  mass: 3.0
  com: [0.0, 0.0, 0.0]          # centre of mass at P
  inertia: [0.025, 0.0325, 0.0125]
cables:
  - {exit_point: [3.0, 0.14, 1.5], anchor_point: [ 0.1, -0.05, -0.15]}
  - {exit_point: [3.0, 0.56, 1.5], anchor_point: [ 0.1,  0.05, -0.15]}
  - {exit_point: [3.0, 0.56, 0.0], anchor_point: [ 0.1,  0.05,  0.15]}
  - {exit_point: [3.0, 0.14, 0.0], anchor_point: [ 0.1, -0.05,  0.15]}
  - {exit_point: [0.0, 0.14, 0.0], anchor_point: [-0.1, -0.05,  0.15]}
  - {exit_point: [0.0, 0.56, 0.0], anchor_point: [-0.1,  0.05,  0.15]}
  - {exit_point: [0.0, 0.56, 1.5], anchor_point: [-0.1,  0.05, -0.15]}
  - {exit_point: [0.0, 0.14, 1.5], anchor_point: [-0.1, -0.05, -0.15]}
