"""The few SE(3) helpers that file readers and metrics need, in numpy (no torch import)."""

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
