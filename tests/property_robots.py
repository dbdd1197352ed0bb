"""Hypothesis strategies for tests/test_properties.py: random robots of every motion pattern,
poses near their home pose, external wrenches and tension limits; and the geometry of a pose
(W, w_g) computed here from the robot's arrays, independently of cdpr's C++ core.

Robots come in three kinds:

- ``plausible`` (most): exit points around a frame, the platform inside it, anchors on a small
  platform, laid out from a template that holds the platform for that number of cables (crossed
  cables for 3R3T, corners then mid-sides for the planar and point-mass patterns, suspended
  layouts when m = n) and jittered. Feasible cases are common.
- ``wild``: exit points anywhere in the frame's box, anchors anywhere on the platform: mostly
  infeasible, sometimes ill-conditioned.
- ``degenerate``: a plausible robot with one defect: a duplicated cable (two parallel bound
  constraints), every anchor at one point (W loses the moment rows: singular), or a cable whose
  limits coincide (t_min = t_max: a feasible set of lower dimension).

Poses are drawn near home, and sometimes far from it (up to 0.6 m and 0.4 rad), where W may be
ill-conditioned or the set empty.

Every array is drawn by hypothesis (no hidden RNG), so a failing case shrinks towards the
template robot at its home pose with a zero wrench.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cdpr

# Degrees of freedom and the rows of a 6-D wrench [fx, fy, fz, mx, my, mz] each pattern keeps
# (docs/robot-files.md), written out here rather than taken from cdpr.patterns.
DOF = {"3R3T": 6, "1R2T": 3, "3T": 3, "2T": 2}
ROWS = {"3R3T": [0, 1, 2, 3, 4, 5], "1R2T": [0, 2, 4], "3T": [0, 1, 2], "2T": [0, 2]}
# Cable counts the brief asks for, and the largest redundancy cdpr can build a robot for: the
# polytope solver stops at r = 4 and Robot() asks for the feasible set at its home pose, so a
# robot with r >= 5 raises on construction (reported: see test_robots_of_any_redundancy_build).
CABLES = {"3R3T": (6, 12), "1R2T": (3, 7), "3T": (3, 8), "2T": (2, 6)}
MAX_BUILDABLE_R = 4
PATTERNS = tuple(DOF)
# A winch strong enough for every t_max drawn here (G torque_limit / r = 2222 N), so that the
# RobotWarning about undeliverable tensions is not the only thing a robot warns about.
WINCH = cdpr.WinchParameters(torque_limit=20.0)


def rotation(pattern: str, pose: np.ndarray) -> np.ndarray:
    """R of a pose: Rz(psi) Ry(theta) Rx(phi) for 3R3T, Ry(theta) for 1R2T, I for point masses."""
    def rx(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    if pattern == "3R3T":
        return rz(pose[5]) @ ry(pose[4]) @ rx(pose[3])
    if pattern == "1R2T":
        return ry(pose[2])
    return np.eye(3)


def position(pattern: str, pose: np.ndarray) -> np.ndarray:
    """The platform reference point P in F_b (planar patterns: y = 0)."""
    if pattern in ("1R2T", "2T"):
        return np.array([pose[0], 0.0, pose[1]])
    return np.asarray(pose[:3], dtype=float)


@dataclass
class Spec:
    """The arrays a robot is built from (all 3-D; planar patterns have y = 0)."""

    pattern: str
    exit_points: np.ndarray          # (m, 3)
    anchor_points: np.ndarray | None  # (m, 3) or None for point masses
    t_min: np.ndarray
    t_max: np.ndarray
    mass: float
    com: np.ndarray
    home_pose: np.ndarray
    kind: str = "plausible"
    defect: str = ""
    _robot: cdpr.Robot | None = field(default=None, repr=False)

    @property
    def m(self) -> int:
        return len(self.exit_points)

    @property
    def n(self) -> int:
        return DOF[self.pattern]

    @property
    def r(self) -> int:
        return self.m - self.n

    def build(self) -> cdpr.Robot:
        """The cdpr robot (RobotWarning suppressed: random robots are expected to trigger it)."""
        if self._robot is None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", cdpr.RobotWarning)
                self._robot = self.new_robot()
        return self._robot

    def new_robot(self) -> cdpr.Robot:
        """A new cdpr robot from the arrays, its load-time warnings left to the caller."""
        return cdpr.Robot.from_arrays(
            self.exit_points, self.anchor_points, t_min=self.t_min, t_max=self.t_max, ES=1e5,
            mass=self.mass, com=self.com, inertia=None if self.anchor_points is None else [0.02, 0.03, 0.01],
            motion_pattern=self.pattern, home_pose=self.home_pose, winch=WINCH)

    # ---- geometry computed here, from the arrays (conventions.md) -----------------------------
    def wrench_matrix(self, pose: np.ndarray) -> np.ndarray:
        """W (n x m), column i = [u_i; b_i x u_i] restricted to the pattern's rows."""
        R, p = rotation(self.pattern, pose), position(self.pattern, pose)
        b = np.zeros((self.m, 3)) if self.anchor_points is None else self.anchor_points @ R.T
        L = self.exit_points - p - b
        u = L / np.linalg.norm(L, axis=1, keepdims=True)
        return np.vstack([u.T, np.cross(b, u).T])[ROWS[self.pattern]]

    def gravity_wrench(self, pose: np.ndarray) -> np.ndarray:
        """w_g = [m g; c x m g], c = R c^p, g = [0, 0, -9.81], in the pattern's rows."""
        fg = self.mass * np.array([0.0, 0.0, -9.81])
        c = rotation(self.pattern, pose) @ self.com
        return np.r_[fg, np.cross(c, fg)][ROWS[self.pattern]]

    def min_length(self, pose: np.ndarray) -> float:
        R, p = rotation(self.pattern, pose), position(self.pattern, pose)
        b = np.zeros((self.m, 3)) if self.anchor_points is None else self.anchor_points @ R.T
        return float(np.linalg.norm(self.exit_points - p - b, axis=1).min())


# ---- templates -----------------------------------------------------------------------------
# Unit-box layouts: exit points as corners of [-1, 1]^3 (scaled by the frame's half sizes
# around the home position) and anchors as corners of [-1, 1]^3 (scaled by the platform's).

def _template_3r3t(m: int) -> tuple[np.ndarray, np.ndarray]:
    if m == 6:  # suspended: three pairs from a top triangle to a smaller, rotated one
        ang_a = np.deg2rad([-20, 20, 100, 140, 220, 260])
        ang_b = np.deg2rad([-60, 60, 60, 180, 180, 300])
        a = np.c_[np.cos(ang_a), np.sin(ang_a), np.ones(6)]
        b = np.c_[np.cos(ang_b), np.sin(ang_b), np.ones(6)]
        return a, b
    # ROWC's crossing: exit corner (sx, sy, sz) to anchor (sx, sy, -sz); bottom corners last so
    # that 7 cables keep all four top ones.
    corners = [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, -1), (1, 1, -1)]
    extra = [(0, -1, 1), (0, 1, 1), (-1, 0, 1), (1, 0, -1)]  # mid-edges of the frame, for m > 8
    a = np.array((corners + extra)[:m], dtype=float)
    b = a * [1, 1, -1]
    b[8:] = np.array([(0.5, -1, -1), (-0.5, 1, -1), (-1, 0.5, -1), (1, -0.5, 1)])[: max(m - 8, 0)]
    return a, b


def _template_1r2t(m: int) -> tuple[np.ndarray, np.ndarray]:
    if m == 3:  # suspended
        a = np.array([(-1, 0, 1), (1, 0, 1), (0, 0, 1)], float)
        b = np.array([(-1, 0, 1), (1, 0, 1), (0, 0, 1)], float)
        return a, b
    a = np.array([(-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1), (0, 0, 1), (0, 0, -1), (-1, 0, 0)], float)[:m]
    b = a.copy()
    b[4:, 0] = [0.5, -0.5, -1][: max(m - 4, 0)]  # mid-side cables to off-centre anchors
    return a, b


def _template_3t(m: int) -> np.ndarray:
    if m == 3:  # suspended from an equilateral triangle
        ang = np.deg2rad([90, 210, 330])
        return np.c_[np.cos(ang), np.sin(ang), np.ones(3)]
    # a tetrahedron first (positively spanning), then the other four corners
    return np.array([(-1, -1, 1), (1, 1, 1), (1, -1, -1), (-1, 1, -1),
                     (1, -1, 1), (-1, 1, 1), (-1, -1, -1), (1, 1, -1)], float)[:m]


def _template_2t(m: int) -> np.ndarray:
    return np.array([(-1, 0, 1), (1, 0, 1), (0, 0, -1), (1, 0, -1), (0, 0, 1), (-1, 0, -1)], float)[:m] \
        if m != 4 else np.array([(-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1)], float)


def _unit(shape):
    return hnp.arrays(np.float64, shape, elements=st.floats(-1.0, 1.0, allow_nan=False, width=64))


@st.composite
def limits(draw, m: int, allow_equal: bool = False):
    """t_min in [0, 50], t_max - t_min in [1, 500] (0 allowed for degenerate robots): one value
    for every cable or one per cable."""
    per_cable = draw(st.booleans())
    k = m if per_cable else 1
    lo = draw(hnp.arrays(np.float64, k, elements=st.floats(0.0, 50.0)))
    wide = draw(st.booleans())  # half the robots get wide ranges, so that feasible cases are common
    width = draw(hnp.arrays(np.float64, k, elements=st.floats(100.0 if wide else (0.0 if allow_equal else 1.0),
                                                             500.0)))
    return np.broadcast_to(lo, m).copy(), np.broadcast_to(lo + width, m).copy()


@st.composite
def specs(draw, patterns=PATTERNS, r_min: int = 0, r_max: int = MAX_BUILDABLE_R, kinds=None):
    """A robot's arrays: pattern, cable count (r_min <= r <= r_max within the brief's ranges),
    frame and platform sizes, exit and anchor points, limits, mass, centre of mass."""
    pattern = draw(st.sampled_from(patterns))
    n = DOF[pattern]
    lo_m, hi_m = CABLES[pattern]
    m = draw(st.sampled_from(range(max(lo_m, n + r_min), min(hi_m, n + r_max) + 1)))  # ~uniform in r
    kind = draw(st.sampled_from(kinds)) if kinds else draw(
        st.sampled_from(["plausible"] * 6 + ["wild", "degenerate"]))
    planar = pattern in ("1R2T", "2T")
    point = pattern in ("3T", "2T")
    centre = np.array([draw(st.floats(-1.0, 1.0)), 0.0 if planar else draw(st.floats(-1.0, 1.0)),
                       draw(st.floats(0.5, 2.0))])
    half = np.array([draw(st.floats(0.5, 2.0)), 0.0 if planar else draw(st.floats(0.3, 2.0)),
                     draw(st.floats(0.5, 1.5))])
    plat = np.array([draw(st.floats(0.05, 0.3)), 0.0 if planar else draw(st.floats(0.05, 0.3)),
                     draw(st.floats(0.03, 0.2))])
    if kind == "wild":
        a_unit = draw(_unit((m, 3)))
        b_unit = draw(_unit((m, 3)))
    else:
        if pattern == "3R3T":
            a_unit, b_unit = _template_3r3t(m)
        elif pattern == "1R2T":
            a_unit, b_unit = _template_1r2t(m)
        else:
            a_unit = _template_3t(m) if pattern == "3T" else _template_2t(m)
            b_unit = np.zeros((m, 3))
        a_unit = a_unit + 0.15 * draw(_unit((m, 3)))
        b_unit = b_unit + 0.2 * draw(_unit((m, 3)))
    a = centre + half * a_unit
    b = None if point else plat * b_unit
    if planar:
        a[:, 1] = 0.0
        if b is not None:
            b[:, 1] = 0.0
    t_min, t_max = draw(limits(m, allow_equal=kind == "degenerate"))
    defect = ""
    if kind == "degenerate":
        options = ["duplicate", "equal_limits"] + ([] if point else ["one_anchor"])
        defect = draw(st.sampled_from(options))
        if defect == "duplicate" and m >= 2:
            i, j = draw(st.permutations(range(m)))[:2]
            a[j] = a[i]
            if b is not None:
                b[j] = b[i]
        elif defect == "equal_limits":
            i = draw(st.integers(0, m - 1))
            t_max[i] = t_min[i]
        elif defect == "one_anchor":
            b[:] = b[0]
    mass = draw(st.floats(0.2, 10.0))
    com = np.zeros(3) if point else np.array([draw(st.floats(-0.02, 0.02)),
                                              0.0 if planar else draw(st.floats(-0.02, 0.02)),
                                              draw(st.floats(-0.02, 0.02))])
    home = {"3R3T": np.r_[centre, 0, 0, 0], "1R2T": np.r_[centre[0], centre[2], 0.0],
            "3T": centre.copy(), "2T": np.r_[centre[0], centre[2]]}[pattern]
    return Spec(pattern, a, b, t_min, t_max, mass, com, home, kind, defect)


def buildable(spec: Spec) -> bool:
    """True when cdpr accepts the arrays (no cable of zero length at home, ...)."""
    try:
        spec.build()
    except ValueError:
        return False
    return True


@st.composite
def poses(draw, spec: Spec, scale: float = 1.0):
    """A pose near the home pose: translations within 0.25 m x scale, rotations within 0.15 rad x
    scale (pattern coordinates)."""
    n = spec.n
    rot = {"3R3T": [3, 4, 5], "1R2T": [2], "3T": [], "2T": []}[spec.pattern]
    step = np.array([0.15 * scale if k in rot else 0.25 * scale for k in range(n)])
    return spec.home_pose + step * draw(_unit(n))


@st.composite
def wrenches(draw, spec: Spec):
    """An external wrench in the pattern's n coordinates: forces up to 0, 10, 50 or 300 N and
    moments up to 0, 1 or 10 N m per component (zero half of the time for each group)."""
    n = spec.n
    force_rows = {"3R3T": [0, 1, 2], "1R2T": [0, 1], "3T": [0, 1, 2], "2T": [0, 1]}[spec.pattern]
    f_max = draw(st.sampled_from([0.0, 10.0, 50.0, 300.0]))
    m_max = draw(st.sampled_from([0.0, 1.0, 10.0]))
    w = draw(_unit(n))
    return np.array([w[k] * (f_max if k in force_rows else m_max) for k in range(n)])


@dataclass
class Case:
    spec: Spec
    robot: cdpr.Robot
    pose: np.ndarray
    wrench: np.ndarray


@st.composite
def cases(draw, **spec_options):
    """A buildable robot, a pose near home (sometimes far from it) and a wrench."""
    spec = draw(specs(**spec_options).filter(buildable))
    far = draw(st.sampled_from([0.0, 0.3, 1.0, 1.0, 1.0, 2.5]))
    pose = draw(poses(spec, far))
    return Case(spec, spec.build(), pose, draw(wrenches(spec)))


def case_from(pattern: str, exit_points, anchor_points, *, t_min, t_max, mass: float, home_pose, pose=None,
              wrench=None, com=(0.0, 0.0, 0.0)) -> Case:
    """A Case from explicit arrays: the minimised failures pinned with @example."""
    m = len(exit_points)
    b = None if anchor_points is None else np.asarray(anchor_points, float)
    lo = np.broadcast_to(np.asarray(t_min, float), m).copy()
    hi = np.broadcast_to(np.asarray(t_max, float), m).copy()
    spec = Spec(pattern, np.asarray(exit_points, float), b, lo, hi, float(mass), np.asarray(com, float),
                np.asarray(home_pose, float))
    return Case(spec, spec.build(), np.asarray(home_pose if pose is None else pose, float),
                np.zeros(DOF[pattern]) if wrench is None else np.asarray(wrench, float))


@st.composite
def symmetric_cases(draw):
    """A mirror-symmetric 3R3T robot (ROWC's crossing of eight cables between a box frame and a
    box platform, plus one or two cables on the vertical axis: r = 3 or 4), unjittered, at its
    home pose (the frame's centre, where mirrored cables' bounds coincide and every vertex of the
    feasible set is degenerate) under gravity alone."""
    m = draw(st.sampled_from([9, 10]))
    half = np.array([draw(st.floats(0.5, 2.0)), draw(st.floats(0.3, 2.0)), draw(st.floats(0.5, 1.5))])
    plat = np.array([draw(st.floats(0.05, 0.3)), draw(st.floats(0.05, 0.3)), draw(st.floats(0.03, 0.2))])
    a_unit, _ = _template_3r3t(8)
    a = np.vstack([a_unit, [[0, 0, 1], [0, 0, -1]][: m - 8]]) * half + [0, 0, 1.5]
    b = np.vstack([a_unit * [1, 1, -1], [[0, 0, -1], [0, 0, 1]][: m - 8]]) * plat
    t_min = draw(st.floats(0.0, 50.0))
    t_max = t_min + draw(st.floats(100.0, 500.0))
    return case_from("3R3T", a, b, t_min=t_min, t_max=t_max, mass=draw(st.floats(0.2, 10.0)),
                     home_pose=[0.0, 0.0, 1.5, 0.0, 0.0, 0.0])
