"""Trajectory, calibration and time-stamp files (numpy only; no torch import).

Every reader ends bad input with one :class:`FormatError` that names the file and the line.
"""

from .errors import FormatError
from .euroc import read_euroc_csv
from .formats import read_trajectory, write_trajectory
from .kitti import (
    check_pose_count,
    read_kitti_calib,
    read_kitti_poses,
    read_kitti_times,
    write_kitti_poses,
    write_kitti_times,
)
from .trajectory import Trajectory
from .tum import read_tum, write_tum

__all__ = [
    "FormatError",
    "Trajectory",
    "check_pose_count",
    "read_euroc_csv",
    "read_kitti_calib",
    "read_kitti_poses",
    "read_kitti_times",
    "read_trajectory",
    "read_tum",
    "write_kitti_poses",
    "write_kitti_times",
    "write_trajectory",
    "write_tum",
]
