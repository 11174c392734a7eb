"""Absolute trajectory error (ATE) on positions, after none / SE(3) / Sim(3) alignment."""

import numpy as np

from .align import align_trajectory

ATE_ALIGNMENTS = {"none": "none", "se3": "6dof", "sim3": "7dof"}


def position_errors(gt: np.ndarray, est: np.ndarray) -> np.ndarray:
    """Per-frame |t_gt - t_est| of (N, 4, 4) poses, in metres."""
    return np.linalg.norm(gt[:, :3, 3] - est[:, :3, 3], axis=1)


def ate(gt: np.ndarray, est: np.ndarray, alignment: str = "none") -> tuple[float, np.ndarray]:
    """(RMSE, per-frame errors) of the positions; ``alignment`` is none, se3 or sim3 (as ``evo_ape``, ``-a``, ``-as``)."""
    if alignment not in ATE_ALIGNMENTS:
        raise ValueError(f"ATE alignment must be one of {sorted(ATE_ALIGNMENTS)}, got {alignment!r}")
    aligned, _ = align_trajectory(est, gt, ATE_ALIGNMENTS[alignment])
    e = position_errors(gt, aligned)
    return float(np.sqrt(np.mean(e * e))), e


def cdf(errors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Empirical CDF of errors: (sorted errors, fraction of frames with error <= each)."""
    e = np.sort(np.asarray(errors, dtype=np.float64))
    return e, np.arange(1, len(e) + 1) / len(e)
