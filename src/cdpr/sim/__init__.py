"""Simulation: trajectories, external wrenches, faults, the path check, the C++ control loop
and controller, MuJoCo as a plant, results and gain tuning. Depends on cdpr.model and
cdpr.tension."""
