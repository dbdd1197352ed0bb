"""Tension distribution: the feasible set at a pose and every TDA method of the C++ core.
Depends on cdpr.model."""
