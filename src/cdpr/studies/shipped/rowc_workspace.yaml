description: >-
  ROWC's wrench-feasible workspace at the seed's orientation (platform level) for the water jet
  (12.5 N along y) and for the 50 N load of the seed's map, with the stiffness-oriented gain over
  the barycenter (w_e = dw_e = the load) wherever the load can be held.
robot: rowc
positions: {frame: {points: [61, 9, 31], inset: 0.0}}
orientation: [0, 0, 0]
wrenches: [0, 12.5, 0, 0, 0, 0]
axes:
  fy: [12.5, 50.0]
quantities: [static, so_gain, set_size]
options: {nu: 1.0}
