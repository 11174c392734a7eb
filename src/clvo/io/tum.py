"""TUM RGB-D trajectory files: ``timestamp tx ty tz qx qy qz qw`` a line."""

from pathlib import Path

import numpy as np

from ..geometry.np_se3 import homogeneous, matrix_to_quat_xyzw, quat_xyzw_to_matrix
from ._table import parse_table
from .errors import FormatError
from .trajectory import Trajectory

QUAT_NORM_TOL = 1e-3


def read_tum(path) -> Trajectory:
    values, lines = parse_table(path, (8,))
    return _from_stamped_quats(path, values[:, 0], values[:, 1:4], values[:, 4:8], lines)


def write_tum(path, poses: np.ndarray, stamps: np.ndarray) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    poses = np.asarray(poses, dtype=np.float64)
    q = matrix_to_quat_xyzw(poses[:, :3, :3])
    rows = np.column_stack([stamps, poses[:, :3, 3], q])
    path.write_text("".join(f"{r[0]:.9f} " + " ".join(f"{v:.16e}" for v in r[1:]) + "\n" for r in rows))
    return path


def _from_stamped_quats(path, stamps, t, q_xyzw, lines) -> Trajectory:
    """Shared by TUM and EuRoC: checks unit quaternions and non-decreasing stamps (real files repeat some)."""
    norm = np.linalg.norm(q_xyzw, axis=1)
    bad = np.flatnonzero(np.abs(norm - 1.0) > QUAT_NORM_TOL)
    if bad.size:
        raise FormatError(path, int(lines[bad[0]]), f"not a rotation: quaternion norm {norm[bad[0]]:.6g} is not 1")
    back = np.flatnonzero(np.diff(stamps) < 0)
    if back.size:
        raise FormatError(path, int(lines[back[0] + 1]), "time stamps must not decrease")
    poses = homogeneous(quat_xyzw_to_matrix(q_xyzw), t)
    return Trajectory(poses, stamps=stamps, path=str(path))
