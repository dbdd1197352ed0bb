name: tri3
motion_pattern: 2T
home_pose: [0.4, 0.3]
defaults: {t_min: 0.0, t_max: 40.0, E: 1.0e9, S: 2.0e-6}
platform: {mass: 0.2, com: [0, 0, 0]}
cables:
  - {exit_point: [0.0, 1.0]}
  - {exit_point: [1.0, 1.0]}
  - {exit_point: [0.5, 0.0]}
winch:
  drum_radius: 0.02
  gear_ratio: 1.0
  rotor_inertia: 0.0
  drum_inertia: 1.0e-5
  viscous_friction: 0.001
  coulomb_friction: 0.0
  coulomb_smoothing: 0.05
  torque_limit: 0.9
  speed_limit: 100.0
