"""Poses at arbitrary times from a sampled trajectory: linear in translation, slerp in rotation."""

import numpy as np

from ..geometry.np_se3 import homogeneous, matrix_to_rotvec, rotvec_to_matrix


def interpolate_poses(stamps: np.ndarray, poses: np.ndarray, queries: np.ndarray, max_gap: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(Q, 4, 4) poses at ``queries`` and a (Q,) mask of the queries that could be served.

    ``stamps`` (N,) non-decreasing seconds of ``poses`` (N, 4, 4). A query is served when it lies
    within [stamps[0], stamps[-1]] and the two samples around it are at most ``max_gap`` seconds
    apart (so gaps in the ground truth are not bridged); unserved rows are NaN.
    """
    stamps = np.asarray(stamps, dtype=np.float64)
    queries = np.asarray(queries, dtype=np.float64)
    n = len(stamps)
    out = np.full((len(queries), 4, 4), np.nan)
    if n == 0 or len(queries) == 0:
        return out, np.zeros(len(queries), dtype=bool)
    lo = np.clip(np.searchsorted(stamps, queries, side="right") - 1, 0, max(n - 2, 0))
    hi = np.minimum(lo + 1, n - 1)
    dt = stamps[hi] - stamps[lo]
    keep = (queries >= stamps[0]) & (queries <= stamps[-1])
    if max_gap is not None:
        keep &= (dt <= max_gap) | (queries == stamps[lo]) | (queries == stamps[hi])  # a sample itself needs no neighbour
    u = np.where(dt > 0, (queries - stamps[lo]) / np.where(dt > 0, dt, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)[keep]
    a, b = poses[lo[keep]], poses[hi[keep]]
    delta = matrix_to_rotvec(np.swapaxes(a[:, :3, :3], 1, 2) @ b[:, :3, :3])
    R = a[:, :3, :3] @ rotvec_to_matrix(delta * u[:, None])
    t = a[:, :3, 3] + u[:, None] * (b[:, :3, 3] - a[:, :3, 3])
    out[keep] = homogeneous(R, t)
    return out, keep
