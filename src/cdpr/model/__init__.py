"""The robot model: robot files and their validation, the immutable Robot, motion patterns,
poses and rotations, winches. Depends on the C++ core only (nothing above it in cdpr)."""
