"""Absolute trajectory error (ATE) on positions, after none / SE(3) / Sim(3) alignment."""

import numpy as np

from .align import align_trajectory
from .kitti_devkit import trajectory_distances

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


COLLAPSE = 0.25  # an aligned estimate spread over less than this share of the ground truth's extent has shrunk


def path_length_ratio(gt: np.ndarray, est: np.ndarray) -> float | None:
    """The estimate's path length over the ground truth's, before any alignment: 1 where the metric
    scale holds; None where the ground truth does not move."""
    g = float(trajectory_distances(gt, "float64")[-1])
    return float(trajectory_distances(est, "float64")[-1]) / g if g > 0 else None


def rms_distance(poses: np.ndarray, point: np.ndarray) -> float:
    """RMS distance of the positions from ``point``: the ATE of an estimate standing at it."""
    return float(np.sqrt(np.mean(np.sum((poses[:, :3, 3] - point) ** 2, axis=1))))


def spread(poses: np.ndarray) -> float:
    """RMS distance of the positions from their mean."""
    return rms_distance(poses, poses[:, :3, 3].mean(0))


def collapse_warning(gt: np.ndarray, aligned: np.ndarray, what: str) -> str | None:
    """A sentence where an alignment with scale has shrunk the estimate towards a point. Under Sim(3)
    the aligned spread over the ground truth's is the correlation of the two shapes (Umeyama's
    trace(DS) / (sigma_x sigma_y)): a small one means the motion did not match, and the ATE is then
    near that of one point (where the aligned estimate lies: the ground truth's mean under Sim(3),
    the origin under a scale alone), however small it looks."""
    g, a = spread(gt), spread(aligned)
    if g <= 0 or a >= COLLAPSE * g:
        return None
    point = rms_distance(gt, aligned[:, :3, 3].mean(0))
    if a <= 1e-9 * g:
        return (f"the estimate stands still, so {what} leaves it a point; its ATE is that of a single point ({point:.3f} m) "
                "and says nothing about the motion")
    return (f"{what} shrinks the estimate to {a / g:.1%} of the ground truth's extent; its ATE is close to that of a single "
            f"point where it lies ({point:.3f} m) and says little about the motion")
