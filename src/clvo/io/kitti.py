"""KITTI odometry files: ``poses/NN.txt``, ``sequences/NN/calib.txt`` and ``times.txt``."""

from pathlib import Path

import numpy as np

from ._table import check_rotations, parse_table
from .errors import FormatError, read_text
from .trajectory import Trajectory


def read_kitti_poses(path, check_rotation: bool = True) -> Trajectory:
    """Read 3x4 [R | t] rows (12 numbers a line), or 13 with a leading frame index.

    Frame indices must be integers, strictly increasing; they may have gaps (the kitti-odom-eval
    layout, where a method outputs no pose for some frames).
    """
    values, lines = parse_table(path, (12, 13))
    frame_ids = None
    if values.shape[1] == 13:
        ids = values[:, 0]
        nonint = np.flatnonzero((ids != np.round(ids)) | (ids < 0))
        if nonint.size:
            raise FormatError(path, int(lines[nonint[0]]), f"frame index {ids[nonint[0]]!r} is not a non-negative integer")
        frame_ids = ids.astype(np.int64)
        back = np.flatnonzero(np.diff(frame_ids) <= 0)
        if back.size:
            raise FormatError(path, int(lines[back[0] + 1]), "frame indices must increase strictly")
        values = values[:, 1:]
    poses = np.zeros((len(values), 4, 4))
    poses[:, :3, :] = values.reshape(-1, 3, 4)
    poses[:, 3, 3] = 1.0
    if check_rotation:
        check_rotations(path, poses[:, :3, :3], lines)
    return Trajectory(poses, frame_ids=frame_ids, path=str(path))


def write_kitti_poses(path, poses: np.ndarray, frame_ids: np.ndarray | None = None, fmt: str = "%.16e") -> Path:
    """Write (N, 4, 4) or (N, 3, 4) poses, 12 numbers a line (13 with ``frame_ids``).

    The default 17 significant digits read back bit-identically.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = np.asarray(poses, dtype=np.float64)[:, :3, :4].reshape(-1, 12)
    if frame_ids is not None:
        lines = [f"{int(i)} " + " ".join(fmt % v for v in row) for i, row in zip(frame_ids, rows)]
    else:
        lines = [" ".join(fmt % v for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def read_kitti_calib(path) -> dict[str, np.ndarray]:
    """Read ``calib.txt``: labelled lines (``P0: ...``, ``Tr: ...``) or unlabelled P0..P3 rows.

    Returns name -> (3, 4) float64 matrix.
    """
    text = read_text(path)
    calib: dict[str, np.ndarray] = {}
    unlabelled = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if ":" in line:
            name, rest = line.split(":", 1)
            name = name.strip()
        else:
            name, rest = f"P{unlabelled}", line
            unlabelled += 1
        fields = rest.split()
        if len(fields) != 12:
            raise FormatError(path, lineno, f"{name}: expected 12 numbers, found {len(fields)}")
        try:
            m = np.array([float(f) for f in fields]).reshape(3, 4)
        except ValueError:
            bad = next(f for f in fields if not _is_float(f))
            raise FormatError(path, lineno, f"{name}: {bad!r} is not a number") from None
        if not np.isfinite(m).all():
            raise FormatError(path, lineno, f"{name}: values must be finite")
        calib[name] = m
    if not calib:
        raise FormatError(path, None, "holds no calibration lines")
    return calib


def read_kitti_times(path) -> np.ndarray:
    """Read ``times.txt``: one time stamp in seconds a line, non-decreasing."""
    values, lines = parse_table(path, (1,))
    t = values[:, 0]
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        raise FormatError(path, int(lines[back[0] + 1]), "time stamps must not decrease")
    return t


def write_kitti_times(path, stamps: np.ndarray, fmt: str = "%.6e") -> Path:
    """KITTI's own ``%e`` by default; ``fmt="%.9e"`` keeps sub-millisecond stamps of long recordings."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(fmt % t + "\n" for t in stamps))
    return path


def check_pose_count(poses_path, n_poses: int, images_path, n_images: int) -> None:
    """A sequence needs one pose per image: a mismatch is an error naming both."""
    if n_poses != n_images:
        raise FormatError(poses_path, None, f"holds {n_poses} poses but {images_path} holds {n_images} images")


def _is_float(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False
