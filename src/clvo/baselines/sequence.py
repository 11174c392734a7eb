"""A classical baseline on one KITTI-layout sequence: frames, calibration and stereo baseline read
from the sequence folder, one call for ``clvo baseline`` and ``clvo reproduce`` alike."""

import csv
from pathlib import Path

import numpy as np

from .mono import MonoConfig, MonoVO
from .stereo import StereoVO


def grey_frames(files):
    import cv2

    from ..io import FormatError

    for f in files:
        img = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise FormatError(f, None, "cannot be decoded as an image")
        yield img


def run_baseline(method: str, root: str | Path, name: str, camera_height: float = 1.65, scale: str = "height",
                 progress: bool = False) -> tuple[np.ndarray, list[dict]]:
    """(N, 4, 4) camera-to-world poses and the per-frame log of ``mono`` (VISO2-M-like, metric
    scale from the camera height; ``scale="gt"`` takes it from the ground truth, for diagnosis)
    or ``stereo`` (VISO2-S-like) on sequence ``name`` of ``root``."""
    from ..data.kitti import find_sequence, image_files
    from ..io import FormatError, read_kitti_calib

    seq_dir = Path(root) / "sequences" / name
    left_cam = "image_2" if (seq_dir / "image_2").is_dir() else "image_0"
    files = find_sequence(root, name, left_cam, need_poses=scale == "gt" and method == "mono")
    calib = read_kitti_calib(seq_dir / "calib.txt")
    P = calib.get("P2" if left_cam == "image_2" else "P0")
    K = P[:, :3]
    if method == "mono":
        return MonoVO(K, MonoConfig(camera_height=camera_height, scale_mode=scale)).run(grey_frames(files.images), files.poses, progress=progress)
    if method != "stereo":
        raise ValueError(f"baseline must be mono or stereo, got {method!r}")
    right_cam = "image_3" if left_cam == "image_2" else "image_1"
    right_P = calib.get("P3" if left_cam == "image_2" else "P1")
    if right_P is None or not (seq_dir / right_cam).is_dir():
        raise FormatError(seq_dir, None, f"stereo needs {right_cam}/ and its projection matrix in calib.txt (render with clvo synth --stereo)")
    baseline = (P[0, 3] - right_P[0, 3]) / right_P[0, 0]
    right = image_files(seq_dir / right_cam)
    return StereoVO(K, baseline).run(zip(grey_frames(files.images), grey_frames(right)), progress=progress)


def write_log(path: str | Path, log: list[dict]) -> Path:
    """The per-frame log as CSV (state, tracks, inliers, scale...)."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(log[0]))
        w.writeheader()
        w.writerows(log)
    return path


def flagged_frames(log: list[dict]) -> int:
    return sum(1 for r in log if not str(r["state"]).startswith(("ok", "init")))
