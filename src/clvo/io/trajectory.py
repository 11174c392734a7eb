"""The in-memory trajectory shared by every reader, writer and metric."""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FORMATS = ("kitti", "tum", "euroc")


@dataclass
class Trajectory:
    """Camera-to-world poses T_w_c as (N, 4, 4) float64.

    ``stamps`` are seconds (TUM, EuRoC, or KITTI with ``times.txt``); ``frame_ids`` are the frame
    indices of KITTI's 13-column variant, where frames may be missing.
    """

    poses: np.ndarray
    stamps: np.ndarray | None = None
    frame_ids: np.ndarray | None = None
    path: str | None = field(default=None, compare=False)

    def __post_init__(self):
        self.poses = np.asarray(self.poses, dtype=np.float64)
        if self.poses.ndim != 3 or self.poses.shape[1:] != (4, 4):
            raise ValueError(f"poses must be (N, 4, 4), got {self.poses.shape}")
        for name in ("stamps", "frame_ids"):
            v = getattr(self, name)
            if v is not None and len(v) != len(self.poses):
                raise ValueError(f"{name} has {len(v)} entries for {len(self.poses)} poses")

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def positions(self) -> np.ndarray:
        return self.poses[:, :3, 3]

    def subset(self, index) -> "Trajectory":
        return Trajectory(
            self.poses[index],
            None if self.stamps is None else self.stamps[index],
            None if self.frame_ids is None else self.frame_ids[index],
            self.path,
        )


def read_trajectory(path, fmt: str = "kitti") -> Trajectory:
    """Read a trajectory file in one of ``FORMATS``."""
    from .euroc import read_euroc_csv
    from .kitti import read_kitti_poses
    from .tum import read_tum

    readers = {"kitti": read_kitti_poses, "tum": read_tum, "euroc": read_euroc_csv}
    if fmt not in readers:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    return readers[fmt](path)


def write_trajectory(path, traj: Trajectory, fmt: str = "kitti") -> Path:
    """Write ``traj`` as KITTI (12 numbers a line, or 13 with frame ids) or TUM."""
    from .kitti import write_kitti_poses
    from .tum import write_tum

    if fmt == "kitti":
        return write_kitti_poses(path, traj.poses, frame_ids=traj.frame_ids)
    if fmt == "tum":
        stamps = traj.stamps if traj.stamps is not None else np.arange(len(traj), dtype=np.float64)
        return write_tum(path, traj.poses, stamps)
    raise ValueError(f"can write 'kitti' or 'tum', got {fmt!r}")
