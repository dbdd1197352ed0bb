name: ipanema
description: >
  IPAnema: Fraunhofer IPA's 8-cable 6-DOF CDPR in its fully constrained layout, 4 x 3 x 2 m: four
  cables from the top corners and four from the bottom corners of the frame to the four corners of
  a 0.12 m square platform (two cables meet at each platform corner). WireX's winch (IPAnema-Winde,
  f_max 720 N, 0.1 m drum, gear 3) and its 6 mm Dyneema cable.
source: >
  Written by cdpr.io.save_yaml from cdpr.io.load_wirex of IPAnema.wcrfx, from WireX
  (wirex-master/config/robots/, Copyright (c) 2006-2019 Andreas Pott, MIT licence; a copy with its
  licence is in tests/data/wirex/). From the file: geometry, t_max = f_max, t_min = the cable's
  minimum_load (0 N), E S = elasticity x pi radius^2, the winch's drum radius, gear ratio, motor
  inertia and speed (6000 rpm), mass 25 kg. ASSUMED: the home pose (the centre of the frame, WireX
  has none); the torque limit 24 N m (the motor torque at which the cable carries f_max); the drum
  inertia, friction and smoothing (the project's defaults); the centre of mass at P and the inertia
  of a uniform 25 kg box spanning the anchor points (0.12 x 0.12 m, 0.012 m thick), diag(0.0303,
  0.0303, 0.06) kg m^2, as load_wirex assumes: the file's <platform> block is WireX's placeholder
  ("default_platform", the same 25 kg, centre of gravity (0, 1, 0.2) m and lone Ixx = 14 in every
  WireX robot file, CoGiRo's and Segesta's too), an inertia no rigid body has and a centre of
  gravity 1 m off a 0.12 m platform, which no tensions within [0, 720] N can hold at home.
motion_pattern: 3R3T
gravity: [0.0, 0.0, -9.81]
home_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
defaults:
  t_min: 0.0
  t_max: 720.0
  EA: 12440706.90821558
  l_extra: 0.0
platform:
  mass: 25.0
  com: [0.0, 0.0, 0.0]
  inertia: [0.0303, 0.0303, 0.060000000000000005]
cables:
- exit_point: [-2.0, 1.5, 2.0]
  anchor_point: [-0.06, 0.06, 0.0]
- exit_point: [2.0, 1.5, 2.0]
  anchor_point: [0.06, 0.06, 0.0]
- exit_point: [2.0, -1.5, 2.0]
  anchor_point: [0.06, -0.06, 0.0]
- exit_point: [-2.0, -1.5, 2.0]
  anchor_point: [-0.06, -0.06, 0.0]
- exit_point: [-2.0, 1.5, 0.0]
  anchor_point: [-0.06, 0.06, 0.0]
- exit_point: [2.0, 1.5, 0.0]
  anchor_point: [0.06, 0.06, 0.0]
- exit_point: [2.0, -1.5, 0.0]
  anchor_point: [0.06, -0.06, 0.0]
- exit_point: [-2.0, -1.5, 0.0]
  anchor_point: [-0.06, -0.06, 0.0]
winch:
  drum_radius: 0.1
  gear_ratio: 3.0
  rotor_inertia: 0.001527
  drum_inertia: 0.0005
  viscous_friction: 0.0
  coulomb_friction: 0.0
  coulomb_smoothing: 0.01
  torque_limit: 24.0
  speed_limit: 628.3185307179587
