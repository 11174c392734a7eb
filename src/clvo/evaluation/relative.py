"""Relative pose error (RPE) over frame deltas or path-length deltas.

For pairs (i, j) the error is E = inv(inv(G_i) G_j) @ (inv(P_i) P_j), as ``evo_rpe``: its
translation norm (m) and rotation angle (deg).
"""

from dataclasses import dataclass

import numpy as np

from ..geometry.np_se3 import rotation_angle
from .kitti_devkit import trajectory_distances


@dataclass
class RPE:
    pairs: np.ndarray  # (M, 2) frame indices
    trans: np.ndarray  # (M,) metres
    rot_deg: np.ndarray  # (M,) degrees

    @property
    def trans_rmse(self) -> float:
        return float(np.sqrt(np.mean(self.trans**2))) if len(self.trans) else float("nan")

    @property
    def rot_rmse(self) -> float:
        return float(np.sqrt(np.mean(self.rot_deg**2))) if len(self.rot_deg) else float("nan")


def frame_pairs(n: int, delta: int = 1, all_pairs: bool = True) -> np.ndarray:
    """(i, i + delta) for every i, or (with ``all_pairs=False``) for i = 0, delta, 2 delta, ... as evo."""
    if delta < 1:
        raise ValueError(f"delta must be >= 1 frame, got {delta}")
    starts = np.arange(0, n - delta, 1 if all_pairs else delta)
    return np.stack([starts, starts + delta], axis=1)


def distance_pairs(gt: np.ndarray, delta_m: float) -> np.ndarray:
    """(i, j) with j the first frame at least ``delta_m`` metres of ground-truth path after i."""
    dist = trajectory_distances(gt, "float64")
    j = np.searchsorted(dist, dist + delta_m, side="left")
    i = np.flatnonzero(j < len(dist))
    return np.stack([i, j[i]], axis=1)


def rpe(gt: np.ndarray, est: np.ndarray, pairs: np.ndarray) -> RPE:
    i, j = pairs[:, 0], pairs[:, 1]
    E = np.linalg.inv(np.linalg.inv(gt[i]) @ gt[j]) @ (np.linalg.inv(est[i]) @ est[j])
    return RPE(pairs, np.linalg.norm(E[:, :3, 3], axis=1), np.degrees(rotation_angle(E[:, :3, :3])))
