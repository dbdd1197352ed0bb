"""Poses: [x, y, z, phi, theta, psi] with R = Rz(psi) Ry(theta) Rx(phi) (conventions.md).

The robot functions take a pose in the motion pattern's own coordinates (3R3T: the six above,
1R2T: [x, z, theta], 3T: [x, y, z], 2T: [x, z]). These helpers build a 3R3T pose from a position
and a rotation matrix or a unit quaternion, and give the rotation matrix of a pose.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector

__all__ = ["pose_from_rotation", "pose_from_quaternion", "rotation_from_quaternion", "rotation_matrix"]


def _position(position: ArrayLike) -> np.ndarray:
    return vector(position, "position", 3)


def pose_from_rotation(position: ArrayLike, rotation: ArrayLike, *, tolerance: float = 1e-9) -> np.ndarray:
    """The pose [x, y, z, phi, theta, psi] of a position and a rotation matrix.

    Parameters
    ----------
    position : array_like, shape (3,)
        [x, y, z], m.
    rotation : array_like, shape (3, 3)
        A rotation matrix (orthonormal, determinant +1, to ``tolerance``).
    tolerance : float, default 1e-9
        The largest entry of |R^T R - I| accepted.

    Returns
    -------
    ndarray, shape (6,)
        [x, y, z, phi, theta, psi], m and rad, with R = Rz(psi) Ry(theta) Rx(phi).

    Raises
    ------
    ValueError
        If the matrix is not a finite 3x3 rotation, or the position not 3 finite numbers.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> cdpr.pose_from_rotation([1, 2, 3], np.eye(3))
    array([1., 2., 3., 0., 0., 0.])
    """
    R = np.asarray(rotation, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise ValueError(f"rotation: expected a finite 3x3 matrix, got shape {R.shape}")
    if np.abs(R.T @ R - np.eye(3)).max() > tolerance or np.linalg.det(R) <= 0:
        raise ValueError("rotation: not a rotation matrix (R^T R != I or det R <= 0)")
    return np.concatenate([_position(position), _core.rpy_from_rotation(R)])


def pose_from_quaternion(position: ArrayLike, quaternion: ArrayLike, *, tolerance: float = 1e-9) -> np.ndarray:
    """The pose [x, y, z, phi, theta, psi] of a position and a unit quaternion (w, x, y, z).

    Parameters
    ----------
    position : array_like, shape (3,)
        [x, y, z], m.
    quaternion : array_like, shape (4,)
        The unit quaternion (w, x, y, z) of the rotation.
    tolerance : float, default 1e-9
        The largest accepted difference of the quaternion's norm from 1.

    Returns
    -------
    ndarray, shape (6,)
        [x, y, z, phi, theta, psi], m and rad.

    Raises
    ------
    ValueError
        If the quaternion is not 4 finite numbers or its norm differs from 1 by more than
        ``tolerance``, or the position is not 3 finite numbers.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.pose_from_quaternion([0, 0, 1], [1, 0, 0, 0])
    array([0., 0., 1., 0., 0., 0.])
    """
    q = vector(quaternion, "quaternion (w, x, y, z)", 4)
    if abs(np.linalg.norm(q) - 1.0) > tolerance:
        raise ValueError(f"quaternion: not a unit quaternion (norm {np.linalg.norm(q):.6g})")
    return pose_from_rotation(position, _core.rotation_from_quaternion(*q))  # (it normalises q)


def rotation_from_quaternion(quaternion: ArrayLike) -> np.ndarray:
    """The rotation matrix of a quaternion (w, x, y, z), normalised first (conventions.md).

    Parameters
    ----------
    quaternion : array_like, shape (4,)
        (w, x, y, z), any non-zero norm.

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation matrix.

    Raises
    ------
    ValueError
        If the quaternion is not 4 finite numbers or is all zero.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.rotation_from_quaternion([0, 0, 0, 1]).round(12).tolist()  # half a turn about z
    [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    q = vector(quaternion, "quaternion (w, x, y, z)", 4)
    if not np.abs(q).max() > 0:
        raise ValueError("quaternion (w, x, y, z): all zero (no rotation has it)")
    return _core.rotation_from_quaternion(*q)


def rotation_matrix(pose: ArrayLike) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi) of a 3R3T pose [x, y, z, phi, theta, psi].

    Parameters
    ----------
    pose : array_like, shape (6,)
        [x, y, z, phi, theta, psi], m and rad (the position is not used).

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation matrix of F_p in F_b.

    Raises
    ------
    ValueError
        If the pose does not have 6 values.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> (cdpr.rotation_matrix([0, 0, 0, 0, 0, np.pi / 2]).round(12) + 0.0).tolist()  # a quarter turn about z
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    x = np.asarray(pose, dtype=float)
    if x.shape != (6,):
        raise ValueError(f"pose: expected [x, y, z, phi, theta, psi], got shape {x.shape}")
    return _core.rotation_from_rpy(*x[3:])
