"""The benchmark cases: a robot, a pose and an external wrench each (and a path for the batched
and simulation records)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from cdpr.model.robot import Robot, RobotWarning, load_robot

__all__ = ["Case", "cases", "random_spatial_robot"]


@dataclass(frozen=True, eq=False)
class Case:
    """One benchmark case: ``name``, the robot, a pose and an external wrench (pattern coordinates)."""

    name: str
    robot: Robot
    pose: np.ndarray
    wrench: np.ndarray


def random_spatial_robot(m: int, seed: int = 7) -> Robot:
    """A fully constrained spatial robot with ``m`` cables (m >= 7): the exit points on a 3 x 2 x 2
    m frame (its 8 corners in turn, then seeded random points on its faces), the anchors near a
    0.3 m platform's corners, 3 kg, limits 5-500 N. Seeded and searched in a fixed order until the
    platform can be held at the frame's centre under gravity, so every run benchmarks the same,
    usable robot.

    Raises
    ------
    ValueError
        If no usable robot is found in 500 tries (m < 7).

    Examples
    --------
    >>> random_spatial_robot(8).n_cables
    8
    """
    from cdpr.tension.solve import solve

    corners = np.array([[x, y, z] for z in (0.0, 2.0) for y in (0.0, 2.0) for x in (0.0, 3.0)])
    for attempt in range(500):
        rng = np.random.default_rng(1000 * seed + 17 * m + attempt)
        a = np.empty((m, 3))
        b = np.empty((m, 3))
        for i in range(m):
            if i < 8:
                a[i] = corners[rng.permutation(8)[0]] if attempt else corners[i]
            else:
                p = rng.uniform([0.0, 0.0, 0.0], [3.0, 2.0, 2.0])
                axis = int(rng.integers(3))
                p[axis] = [0.0, 3.0, 0.0, 2.0, 0.0, 2.0][2 * axis + int(rng.integers(2))]
                a[i] = p
            # the anchor at the platform corner on the other side (cables cross, as on ROWC)
            corner = np.where(a[i] > np.array([1.5, 1.0, 1.0]), -0.15, 0.15) * np.array([1.0, 1.0, -1.0])
            b[i] = corner + rng.uniform(-0.02, 0.02, 3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RobotWarning)
            try:
                robot = Robot.from_arrays(a, b, t_min=5.0, t_max=500.0, ES=6e4, mass=3.0, inertia=[0.02, 0.02, 0.02],
                                          home_pose=[1.5, 1.0, 1.0, 0, 0, 0], name=f"random{m}")
            except ValueError:
                continue
        if solve(robot, robot.home_pose, np.zeros(6), "qp").status == "ok":  # (the QP: any redundancy)
            return robot
    raise ValueError(f"random_spatial_robot: no usable {m}-cable robot found")


def cases(quick: bool = False) -> list[Case]:
    """ROWC at X0 (50 N along y), CoGiRo and IPAnema at home (gravity only), and random spatial
    robots with 7, 8, 9, 10, 12 and 16 cables (gravity only; 7, 8 and 16 with ``quick``): r = 1 to
    10, with r = 3 and 4 at 9 and 10 cables for the polytope's barycenter."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotWarning)
        rowc, cogiro, ipanema = (load_robot(n) for n in ("rowc", "cogiro", "ipanema"))
    out = [Case("rowc X0, 50 N along y", rowc, rowc.home_pose, np.array([0, 50.0, 0, 0, 0, 0])),
           Case("cogiro home", cogiro, cogiro.home_pose, np.zeros(6)),
           Case("ipanema home", ipanema, ipanema.home_pose, np.zeros(6))]
    for m in ((7, 8, 16) if quick else (7, 8, 9, 10, 12, 16)):
        robot = random_spatial_robot(m)
        out.append(Case(f"random, {m} cables", robot, robot.home_pose, np.zeros(6)))
    return out
