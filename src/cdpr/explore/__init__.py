"""`cdpr explore`: a local web page to look at a robot and its tension distribution live
(docs/explore.md): the robot in 3-D with its cables coloured by tension, the feasible polygon with
the d^T dp map and the barycenter, SO and IS points, and the tensions against their limits, all
updated as the pose, wrench, limits, method and nu change."""

from cdpr.explore.api import ApiError, Explorer

__all__ = ["ApiError", "Explorer"]
