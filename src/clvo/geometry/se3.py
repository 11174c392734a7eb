"""Rigid transforms in torch: pose 6-vectors <-> 4x4 matrices and their compositions.

A pose 6-vector is [tx, ty, tz, rx, ry, rz] (docs/design.md): translation, then rotation as Z-Y-X Euler
angles (``rotation="euler"``) or as a rotation vector (``rotation="axis_angle"``).
"""

from typing import Literal

import torch

from .checks import check_tensor
from .so3 import axis_angle_to_matrix, euler_to_matrix, matrix_to_axis_angle, matrix_to_euler

Rotation = Literal["euler", "axis_angle"]

_TO_MATRIX = {"euler": euler_to_matrix, "axis_angle": axis_angle_to_matrix}
_FROM_MATRIX = {"euler": matrix_to_euler, "axis_angle": matrix_to_axis_angle}


def _check_rotation(rotation: str) -> None:
    if rotation not in _TO_MATRIX:
        raise ValueError(f"rotation must be one of {sorted(_TO_MATRIX)}, got {rotation!r}")


def pose_to_matrix(pose: torch.Tensor, rotation: Rotation = "euler") -> torch.Tensor:
    """(..., 6) pose vectors -> (..., 4, 4) homogeneous transforms."""
    _check_rotation(rotation)
    check_tensor(pose, "pose", (6,))
    R = _TO_MATRIX[rotation](pose[..., 3:])
    top = torch.cat([R, pose[..., :3, None]], dim=-1)
    bottom = torch.zeros_like(top[..., :1, :])
    bottom[..., 0, 3] = 1
    return torch.cat([top, bottom], dim=-2)


def matrix_to_pose(T: torch.Tensor, rotation: Rotation = "euler") -> torch.Tensor:
    """(..., 4, 4) (or (..., 3, 4)) transforms -> (..., 6) pose vectors."""
    _check_rotation(rotation)
    check_tensor(T, "T", ((3, 4), 4))
    return torch.cat([T[..., :3, 3], _FROM_MATRIX[rotation](T[..., :3, :3])], dim=-1)


def invert(T: torch.Tensor) -> torch.Tensor:
    """Inverse of rigid transforms: [R^T | -R^T t]."""
    check_tensor(T, "T", (4, 4))
    Rt = T[..., :3, :3].transpose(-1, -2)
    t = -(Rt @ T[..., :3, 3:])
    out = torch.cat([torch.cat([Rt, t], dim=-1), T[..., 3:, :]], dim=-2)
    return out


def relative_poses(T_wc: torch.Tensor) -> torch.Tensor:
    """(..., N, 4, 4) absolute camera-to-world poses -> (..., N-1, 4, 4) T_{t-1,t} = inv(T_w,t-1) T_w,t."""
    check_tensor(T_wc, "T_wc", (None, 4, 4))
    return invert(T_wc[..., :-1, :, :]) @ T_wc[..., 1:, :, :]


def compose_trajectory(rel: torch.Tensor, start: torch.Tensor | None = None) -> torch.Tensor:
    """Paper Eq. 1: (..., T, 4, 4) relative poses -> (..., T+1, 4, 4) absolute poses.

    Frame 0 is ``start`` (identity by default). The running product is an inclusive prefix scan
    (Hillis-Steele), so the Python loop runs log2(T) times, not T times.
    """
    check_tensor(rel, "rel", (None, 4, 4))
    prefix = rel
    T = rel.shape[-3]
    step = 1
    while step < T:
        head = prefix[..., :step, :, :]
        tail = prefix[..., : T - step, :, :] @ prefix[..., step:, :, :]
        prefix = torch.cat([head, tail], dim=-3)
        step *= 2
    eye = torch.eye(4, dtype=rel.dtype, device=rel.device).expand(*rel.shape[:-3], 1, 4, 4)
    traj = torch.cat([eye, prefix], dim=-3)
    if start is not None:
        traj = start[..., None, :, :] @ traj
    return traj


def windowed_composition(rel: torch.Tensor, window: int) -> torch.Tensor:
    """The windowed composition layer (paper Eq. 10): all window composites of relative poses.

    ``rel[..., k]`` is T_{k,k+1} for k = 0..T-1. Returns (..., T-w+1, 4, 4) whose entry j is
    T_{j,j+w} = T_{j,j+1} @ ... @ T_{j+w-1,j+w}, i.e. the relative composite T_{t-w,t} for
    t = w..T that Eq. 5 compares with the ground truth's. Eq. 10 also multiplies by the absolute
    pose of frame t-w, which only anchors the composite to the trajectory; it is left out here.
    The loop runs over the window, never over time.
    """
    check_tensor(rel, "rel", (None, 4, 4))
    T = rel.shape[-3]
    if not 1 <= window <= T:
        raise ValueError(f"window must be in [1, {T}] for {T} relative poses, got {window}")
    n = T - window + 1
    acc = rel[..., :n, :, :]
    for k in range(1, window):
        acc = acc @ rel[..., k : k + n, :, :]
    return acc


def windowed_composite_poses(rel_pose: torch.Tensor, window: int, rotation: Rotation = "euler") -> torch.Tensor:
    """The composition layer on 6-vectors: (..., T, 6) relative poses -> (..., T-w+1, 6) composites."""
    return matrix_to_pose(windowed_composition(pose_to_matrix(rel_pose, rotation), window), rotation)
