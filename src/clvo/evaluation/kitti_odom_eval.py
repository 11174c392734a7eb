"""The kitti-odom-eval protocol (Huangying Zhan's ``kitti_odometry.py``), reproduced exactly.

It differs from the devkit: estimates may skip frames (13-column files); both trajectories are
rebased on the first estimated frame, but only the ground-truth frames that the estimate holds
are rebased (frames before it keep their world coordinates, and the path distance is measured
through them as the tool does); an alignment (``scale``, ``scale_7dof``, ``6dof``, ``7dof``) is
applied to positions; all arithmetic is float64; RPE is a mean over consecutive frames.
"""

from dataclasses import dataclass

import numpy as np

from .align import align_trajectory
from .kitti_devkit import LENGTHS, STEP, SegmentErrors, last_frames, rotation_error, translation_error


@dataclass
class OdomEvalResult:
    t_err_pct: float | None
    r_err_deg_per_100m: float | None
    ate_m: float
    rpe_m: float
    rpe_deg: float
    segments: SegmentErrors
    gt: np.ndarray  # (N_est, 4, 4) rebased ground truth at the estimated frames
    est: np.ndarray  # (N_est, 4, 4) rebased, aligned estimate
    rebased: np.ndarray  # (N_est, 4, 4) the estimate rebased on its first pose, before the alignment
    frame_ids: np.ndarray
    alignment: dict


def evaluate(gt: np.ndarray, est: np.ndarray, frame_ids: np.ndarray | None = None, alignment: str = "none") -> OdomEvalResult:
    """Evaluate (M, 4, 4) estimated poses at ``frame_ids`` (default 0..M-1) against (N, 4, 4) ground truth."""
    ids = np.arange(len(est)) if frame_ids is None else np.asarray(frame_ids, dtype=np.int64)
    if ids.size and ids[-1] >= len(gt):
        raise ValueError(f"estimate holds frame {ids[-1]}, but the ground truth has only {len(gt)} poses")
    if len(ids) < 2:
        raise ValueError("estimate holds fewer than 2 poses")
    gt_all = gt.copy()
    gt_all[ids] = np.linalg.inv(gt[ids[0]]) @ gt[ids]
    rebased = np.linalg.inv(est[0]) @ est
    est, transform = align_trajectory(rebased, gt_all[ids], alignment)

    est_full = np.full((len(gt), 4, 4), np.nan)
    est_full[ids] = est
    present = np.zeros(len(gt), bool)
    present[ids] = True

    d = gt_all[:-1, :3, 3] - gt_all[1:, :3, 3]
    dist = np.concatenate([[0.0], np.cumsum(np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2 + d[:, 2] ** 2))])
    lengths = np.asarray(LENGTHS)
    first = np.arange(0, len(gt), STEP)
    last = last_frames(dist, first, lengths)
    ok = (last >= 0) & present[np.maximum(last, 0)] & present[first][:, None]
    fi, li = np.nonzero(ok)
    f, l, L = first[fi], last[fi, li], lengths[li]
    delta_gt = np.linalg.inv(gt_all[f]) @ gt_all[l]
    delta_est = np.linalg.inv(est_full[f]) @ est_full[l]
    E = np.linalg.inv(delta_est) @ delta_gt
    seg = SegmentErrors(
        first_frame=f,
        last_frame=l,
        length=L,
        r_err=rotation_error(E, "float64") / L,
        t_err=translation_error(E, "float64") / L,
        speed=L / (0.1 * (l - f + 1.0)),
    )
    if len(seg):
        t_err = float(np.cumsum(seg.t_err)[-1] / len(seg)) * 100
        r_err = float(np.cumsum(seg.r_err)[-1] / len(seg)) / np.pi * 180 * 100
    else:
        t_err = r_err = None

    gt_at = gt_all[ids]
    err = np.sqrt(np.sum((gt_at[:, :3, 3] - est[:, :3, 3]) ** 2, axis=1))
    ate = float(np.sqrt(np.mean(err**2)))

    pair = np.flatnonzero(present[np.minimum(ids[:-1] + 1, len(gt) - 1)] & (ids[:-1] + 1 < len(gt)))
    i = ids[:-1][pair]
    gt_rel = np.linalg.inv(gt_all[i]) @ gt_all[i + 1]
    est_rel = np.linalg.inv(est_full[i]) @ est_full[i + 1]
    rel_err = np.linalg.inv(gt_rel) @ est_rel
    rpe_m = float(np.mean(translation_error(rel_err, "float64")))
    rpe_deg = float(np.mean(rotation_error(rel_err, "float64"))) * 180 / np.pi
    return OdomEvalResult(t_err, r_err, ate, rpe_m, rpe_deg, seg, gt_at, est, rebased, ids, transform)
