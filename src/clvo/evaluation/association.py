"""Time-stamp association of two trajectories (TUM, EuRoC), as evo's ``associate_trajectories``."""

import numpy as np

from ..io import Trajectory


def nearest_stamps(stamps: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """Index of the nearest entry of sorted ``stamps`` for each query (binary search)."""
    k = np.clip(np.searchsorted(stamps, queries), 1, len(stamps) - 1)
    return np.where(np.abs(queries - stamps[k - 1]) <= np.abs(queries - stamps[k]), k - 1, k)


def associate(ref: Trajectory, est: Trajectory, max_diff: float = 0.01, offset: float = 0.0) -> tuple[Trajectory, Trajectory]:
    """Matched sub-trajectories: every stamp of the shorter one paired with the nearest stamp of the
    longer one, kept where they differ by at most ``max_diff`` seconds (``offset`` is added to the
    estimate's stamps)."""
    if ref.stamps is None or est.stamps is None:
        raise ValueError("association needs time stamps on both trajectories")
    t_ref, t_est = ref.stamps, est.stamps + offset
    if len(t_est) <= len(t_ref):
        i_est = np.arange(len(t_est))
        i_ref = nearest_stamps(t_ref, t_est)
    else:
        i_ref = np.arange(len(t_ref))
        i_est = nearest_stamps(t_est, t_ref)
    ok = np.abs(t_ref[i_ref] - t_est[i_est]) <= max_diff
    if not ok.any():
        raise ValueError(f"no pair of stamps within {max_diff} s: {ref.path} and {est.path} share no time span")
    return ref.subset(i_ref[ok]), est.subset(i_est[ok])
