description: >-
  Which parameters would give the prototype's measurements (26 to 36 mm under a 30 N push at X0,
  and a reduction of up to 24.8 % from the barycenter to the stiffness-oriented tensions) in the
  closed loop? The closed loop (PD + feedforward at 1 kHz, encoder feedback, SOTDA) holds X0, a
  30 N push along y starts at 0.2 s; the displacement after the push, at nu = 0 and nu = 0.9, over
  the cables' E S, the compliance of winch, drum and pulleys (as extra cable length), the
  controller's proportional gains and t_max (at most 288.9 N, what ROWC's winches give).
robot: rowc
positions: {points: [[1.5, 0.35, 0.59]]}
axes:
  ES_scale: [0.25, 0.5, 1.0]
  l_extra: [0.0, 1.0, 3.0]
  kp_scale: [0.5, 1.0, 2.0]
  t_max: [150, 200, 250]
quantities: [closed_loop]
wrenches: [0, 30, 0, 0, 0, 0]
load: [0, 0, 0, 0, 0, 0]
options: {nu: 0.9, small_wrench: [0, 30, 0, 0, 0, 0]}
closed_loop: {duration: 2.5, push_at: 0.2, push: [0, 30, 0, 0, 0, 0]}
