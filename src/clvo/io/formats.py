"""Reading and writing a trajectory file by format name: the one place that knows every format."""

from pathlib import Path

import numpy as np

from .euroc import read_euroc_csv
from .kitti import read_kitti_poses, write_kitti_poses
from .trajectory import FORMATS, Trajectory
from .tum import read_tum, write_tum


def read_trajectory(path, fmt: str = "kitti") -> Trajectory:
    """Read a trajectory file in one of ``FORMATS``."""
    readers = {"kitti": read_kitti_poses, "tum": read_tum, "euroc": read_euroc_csv}
    if fmt not in readers:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    return readers[fmt](path)


def write_trajectory(path, traj: Trajectory, fmt: str = "kitti") -> Path:
    """Write ``traj`` as KITTI (12 numbers a line, or 13 with frame ids) or TUM."""
    if fmt == "kitti":
        return write_kitti_poses(path, traj.poses, frame_ids=traj.frame_ids)
    if fmt == "tum":
        stamps = traj.stamps if traj.stamps is not None else np.arange(len(traj), dtype=np.float64)
        return write_tum(path, traj.poses, stamps)
    raise ValueError(f"can write 'kitti' or 'tum', got {fmt!r}")
