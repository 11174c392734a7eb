"""The in-memory trajectory shared by every reader, writer and metric."""

from dataclasses import dataclass, field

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
