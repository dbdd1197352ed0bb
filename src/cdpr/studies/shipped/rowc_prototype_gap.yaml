description: >-
  Which parameters would give the prototype's measurements (26 to 36 mm under a 30 N push at X0,
  and a reduction of up to 24.8 % from the barycenter to the stiffness-oriented tensions) in the
  closed loop? The closed loop (PD + feedforward at 1 kHz, encoder feedback, SOTDA) holds X0, a
  30 N push along y starts at 0.2 s; the displacement after the push, at nu = 0 and nu = 0.9, over
  what the seed names: the pulleys (radius ASSUMED, 0 to 30 mm, the range of small CDPRs'), the
  frame's stiffness at the exit points (ASSUMED: rigid, 200 kN/m, 50 kN/m), the cable (its E S,
  a linear stand-in for a softer polymer cable), the compliance of winch and drum (as extra cable
  length) and the controller's proportional gains; t_max 200 N.
robot: rowc
positions: {points: [[1.5, 0.35, 0.59]]}
axes:
  pulley_radius: [0.0, 0.03]
  frame_compliance: [0.0, 5.0e-6, 2.0e-5]
  ES_scale: [0.25, 0.5, 1.0]
  l_extra: [0.0, 1.0, 3.0]
  kp_scale: [0.5, 1.0, 2.0]
quantities: [closed_loop]
wrenches: [0, 30, 0, 0, 0, 0]
load: [0, 0, 0, 0, 0, 0]
options: {nu: 0.9, small_wrench: [0, 30, 0, 0, 0, 0]}
closed_loop: {duration: 2.5, push_at: 0.2, push: [0, 30, 0, 0, 0, 0]}
