description: >-
  Sensitivity of the stiffness-oriented gain at X0 to the tension limits, the cables' axial
  stiffness and the frame's depth (the exit points' spread along y). As in the seed's static
  experiment, the platform holds X0 with no external wrench and the tensions are oriented for the
  water jet (dw_e = 12.5 N along y); the gain is that of the model estimate K^-1 dw_e, SO against
  the barycenter. Every axis holds the seed's value (t_max 200 N, t_min 10 N, E S x 1, depth x 1).
robot: rowc
positions: {points: [[1.5, 0.35, 0.59]]}
axes:
  t_max: [100, 150, 200, 250, 300, 350, 400]
  t_min: [5, 10, 20, 40]
  ES_scale: [0.25, 0.5, 1.0, 1.5, 2.0]
  exit_spread_y: [0.5, 0.75, 1.0, 1.5, 2.0]
quantities: [so_gain, directional_displacement_bary, directional_displacement_so, rule_gap]
options: {nu: 1.0, small_wrench: [0, 12.5, 0, 0, 0, 0]}
