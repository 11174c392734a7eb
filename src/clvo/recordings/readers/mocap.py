"""Motion-capture ground truth (ViCon, OptiTrack) as a CSV of time, position and orientation, with
the body-to-camera transform of a rig like the paper's helmet camera: T_WC = T_WB T_BC."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...geometry.np_se3 import homogeneous, quat_xyzw_to_matrix
from ...io import FormatError, Trajectory
from ...io.errors import read_text
from ..recording import Recording, with_poses_at_frames


@dataclass(frozen=True)
class MocapColumns:
    """Header names of the CSV's columns; ``time_scale`` turns the time column into seconds
    (1e-9 for nanoseconds); positions in ``position_scale`` metres (1e-3 for millimetres)."""

    time: str = "time"
    x: str = "x"
    y: str = "y"
    z: str = "z"
    qx: str = "qx"
    qy: str = "qy"
    qz: str = "qz"
    qw: str = "qw"
    time_scale: float = 1.0
    position_scale: float = 1.0

    @classmethod
    def parse(cls, text: str) -> "MocapColumns":
        """``time=t,x=px,...,time_scale=1e-9`` (the form ``--columns`` takes)."""
        fields = {}
        for item in filter(None, (s.strip() for s in text.split(","))):
            key, _, value = item.partition("=")
            if key not in cls.__dataclass_fields__ or not value:
                raise ValueError(f"--columns: {item!r} is not NAME=VALUE with NAME one of {', '.join(cls.__dataclass_fields__)}")
            fields[key] = float(value) if key.endswith("_scale") else value
        return cls(**fields)


def read_mocap_csv(path, columns: MocapColumns = MocapColumns()) -> Trajectory:
    """Body poses T_WB: one header line naming the columns, then comma-separated rows; rows whose
    orientation is missing (a lost track) are an error naming the line; time must increase."""
    path = Path(path)
    lines = [(i, ln.strip()) for i, ln in enumerate(read_text(path).splitlines(), start=1) if ln.strip() and not ln.startswith("#")]
    if len(lines) < 2:
        raise FormatError(path, None, "needs a header line and at least one row")
    header = [h.strip() for h in lines[0][1].split(",")]
    names = [columns.time, columns.x, columns.y, columns.z, columns.qx, columns.qy, columns.qz, columns.qw]
    missing = [n for n in names if n not in header]
    if missing:
        raise FormatError(path, lines[0][0], f"header lacks column(s) {', '.join(missing)} (it has {', '.join(header)}); name them with --columns")
    index = [header.index(n) for n in names]
    values = np.empty((len(lines) - 1, 8))
    for r, (lineno, line) in enumerate(lines[1:]):
        fields = line.split(",")
        if len(fields) != len(header):
            raise FormatError(path, lineno, f"{len(fields)} fields, but the header names {len(header)}")
        try:
            values[r] = [float(fields[i]) for i in index]
        except ValueError:
            raise FormatError(path, lineno, "a pose field is empty or not a number (a lost track?)") from None
        if not np.isfinite(values[r]).all():
            raise FormatError(path, lineno, "a pose field is not finite (a lost track?)")
    rows = np.array([ln for ln, _ in lines[1:]])
    t = values[:, 0] * columns.time_scale
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        raise FormatError(path, int(rows[back[0] + 1]), "time stamps must increase")
    q = values[:, 4:8]
    norm = np.linalg.norm(q, axis=1)
    bad = np.flatnonzero(np.abs(norm - 1) > 1e-3)
    if bad.size:
        raise FormatError(path, int(rows[bad[0]]), f"not a rotation: quaternion norm {norm[bad[0]]:.6g} is not 1")
    return Trajectory(homogeneous(quat_xyzw_to_matrix(q), values[:, 1:4] * columns.position_scale), stamps=t, path=str(path))


def read_mocap(frames: Recording, csv, body_to_camera: np.ndarray | None = None, columns: MocapColumns = MocapColumns(),
               max_gap: float = 0.05) -> Recording:
    """``frames`` (an image folder or video with their time stamps, on the mocap clock) with camera
    poses from the mocap body's: T_WC = T_WB T_BC, interpolated to the frame times."""
    body = read_mocap_csv(csv, columns)
    T_BC = np.eye(4) if body_to_camera is None else np.asarray(body_to_camera, dtype=np.float64)
    rec = with_poses_at_frames(frames, body.stamps, body.poses, max_gap, str(csv), T_BC)
    rec.source = f"{frames.source} with mocap {csv}"
    return rec
