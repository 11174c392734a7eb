"""Trajectory alignment: Umeyama's closed form (SE(3) or Sim(3)) and least-squares scale."""

import numpy as np

ALIGNMENTS = ("none", "scale", "scale_7dof", "6dof", "7dof")
STILL = 1e-18  # positions spread less than this (relative to the other side's, squared) do not move


def umeyama(x: np.ndarray, y: np.ndarray, with_scale: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares (R, t, c) with y ~ c R x + t for (N, 3) point sets (Umeyama 1991, Eq. 40-42).

    An ``x`` that does not move (an estimate standing still) fits every rotation and scale equally
    well: the answer is then R = I, c = 1 and t taking ``x`` onto the mean of ``y``, instead of the
    0 / 0 that Eq. 42 gives."""
    if x.shape != y.shape or x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"need two (N, 3) point sets of equal shape, got {x.shape} and {y.shape}")
    if len(x) < 3:
        raise ValueError(f"alignment needs at least 3 positions, got {len(x)}")
    mx, my = x.mean(0), y.mean(0)
    xc, yc = x - mx, y - my
    n = len(x)
    sigma_x = (xc * xc).sum() / n
    if not sigma_x > STILL * max(float((yc * yc).sum() / n), 1.0):
        return np.eye(3), my - mx, 1.0
    cov = yc.T @ xc / n
    u, d, vt = np.linalg.svd(cov)
    s = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[2, 2] = -1
    R = u @ s @ vt
    c = float(np.trace(np.diag(d) @ s) / sigma_x) if with_scale else 1.0
    t = my - c * (R @ mx)
    return R, t, c


def lsq_scale(x: np.ndarray, y: np.ndarray) -> float:
    """Scale c minimising |y - c x|^2 over (N, 3) positions; 1 where ``x`` is all at the origin (any c fits)."""
    xx = float((x * x).sum())
    return float((x * y).sum() / xx) if xx > STILL * max(float((y * y).sum()), 1.0) else 1.0


def apply_similarity(poses: np.ndarray, R: np.ndarray, t: np.ndarray, c: float) -> np.ndarray:
    """Left-multiply (N, 4, 4) poses by the similarity (R, t, c): positions c R p + t, rotations R Rp."""
    out = poses.copy()
    out[:, :3, :3] = R @ poses[:, :3, :3]
    out[:, :3, 3] = c * poses[:, :3, 3] @ R.T + t
    return out


def align_trajectory(est: np.ndarray, gt: np.ndarray, mode: str) -> tuple[np.ndarray, dict]:
    """Align (N, 4, 4) estimated poses to ground truth by positions; ``mode`` in ``ALIGNMENTS``.

    Names as kitti-odom-eval: ``scale`` (least squares), ``scale_7dof`` (Umeyama's scale only),
    ``6dof`` (SE(3)) and ``7dof`` (Sim(3)). Returns the aligned poses and the transform applied.
    """
    if mode not in ALIGNMENTS:
        raise ValueError(f"alignment must be one of {ALIGNMENTS}, got {mode!r}")
    R, t, c = np.eye(3), np.zeros(3), 1.0
    if mode == "scale":
        c = lsq_scale(est[:, :3, 3], gt[:, :3, 3])
    elif mode != "none":
        R, t, c = umeyama(est[:, :3, 3], gt[:, :3, 3], with_scale=mode != "6dof")
        if mode == "scale_7dof":
            R, t = np.eye(3), np.zeros(3)
    return apply_similarity(est, R, t, c), {"mode": mode, "rotation": R.tolist(), "translation": t.tolist(), "scale": c}
