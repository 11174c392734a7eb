"""Rotations and rigid transforms in numpy (no torch import), for file readers, metrics, the
classical baselines, the renderer and the report's figures; scipy's ``Rotation`` underneath.
Models use the differentiable torch twins in ``geometry.so3`` and ``geometry.se3``."""

import numpy as np
from scipy.spatial.transform import Rotation


def homogeneous(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations and (N, 3) translations -> (N, 4, 4) transforms."""
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def quat_xyzw_to_matrix(q: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions [qx, qy, qz, qw] (TUM order) -> (N, 3, 3); they are normalised first."""
    return Rotation.from_quat(q).as_matrix()


def matrix_to_quat_xyzw(R: np.ndarray) -> np.ndarray:
    """(N, 3, 3) -> (N, 4) unit quaternions [qx, qy, qz, qw] with qw >= 0."""
    q = Rotation.from_matrix(R).as_quat()
    return np.where(q[..., 3:] < 0, -q, q)


def skew(t: np.ndarray) -> np.ndarray:
    """(3,) -> the (3, 3) matrix [t]_x with [t]_x v = t x v."""
    t = np.ravel(t)
    return np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])


def rotvec_to_matrix(r: np.ndarray) -> np.ndarray:
    """(..., 3) rotation vectors (axis times angle, radians) -> (..., 3, 3)."""
    return Rotation.from_rotvec(r).as_matrix()


def matrix_to_rotvec(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 3) rotation vectors, angles in [0, pi]."""
    return Rotation.from_matrix(R).as_rotvec()


def euler_matrix(axes: str, angles: np.ndarray) -> np.ndarray:
    """(N, len(axes)) angles in radians -> (N, 3, 3), scipy's convention: lower-case ``axes`` about
    the fixed frame's axes in turn (``"xz"``: R = Rz @ Rx), upper-case about the moving frame's."""
    return Rotation.from_euler(axes, angles).as_matrix()


def rot_y(yaw: np.ndarray) -> np.ndarray:
    """(N,) headings -> (N, 3, 3) rotations about the camera's (downward) y axis; yaw 0 looks along +z."""
    return euler_matrix("y", np.asarray(yaw, dtype=float)[:, None])


def yaw_pitch_roll(R: np.ndarray) -> np.ndarray:
    """(N, 3, 3) camera rotations -> (N, 3) [yaw about y, pitch about x, roll about z] in radians,
    unwrapped along N so that a track that turns past 180 degrees stays continuous."""
    return np.unwrap(Rotation.from_matrix(R).as_euler("YXZ"), axis=0)


def orthonormality_error(R: np.ndarray) -> np.ndarray:
    """max |R^T R - I| per matrix: how far each (..., 3, 3) is from a rotation."""
    RtR = np.swapaxes(R, -1, -2) @ R
    return np.abs(RtR - np.eye(3)).max(axis=(-1, -2))


def rotation_angle(R: np.ndarray) -> np.ndarray:
    """Angle of each rotation in radians, robust at small angles (atan2 of the skew and trace parts)."""
    s = 0.5 * np.linalg.norm(
        np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1), axis=-1
    )
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)
