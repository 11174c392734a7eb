"""KITTI odometry layout: ``sequences/NN/image_0`` (grey) or ``image_2`` (colour), ``calib.txt``,
``times.txt`` and ``poses/NN.txt``."""

from pathlib import Path

import numpy as np

from ...io import FormatError, read_kitti_calib, read_kitti_times
from ..kitti import IMAGE_SUFFIXES, find_sequence
from ..recording import Camera, ImageFiles, Recording, read_image

PROJECTION = {"image_0": "P0", "image_1": "P1", "image_2": "P2", "image_3": "P3"}
RIGHT_OF = {"image_0": "image_1", "image_2": "image_3"}


def read_kitti(root, sequence: str, camera: str = "auto", need_poses: bool = False) -> Recording:
    """One sequence; stamps from ``times.txt`` (10 Hz where it is absent), the right camera where
    its folder holds as many images."""
    files = find_sequence(root, sequence, camera, need_poses=need_poses)
    seq_dir = Path(root) / "sequences" / sequence
    cam = files.images[0].parent.name
    calib_path = seq_dir / "calib.txt"
    calib = read_kitti_calib(calib_path)
    key = PROJECTION.get(cam, "P0")
    if key not in calib:
        raise FormatError(calib_path, None, f"has no {key} line for {cam} (found {', '.join(calib)})")
    P = calib[key]
    size = read_image(files.images[0]).shape[:2]
    times_path = seq_dir / "times.txt"
    if times_path.is_file():
        stamps = read_kitti_times(times_path)
        if len(stamps) != len(files.images):
            raise FormatError(times_path, None, f"holds {len(stamps)} time stamps but {files.images[0].parent} holds {len(files.images)} images")
    else:
        stamps = 0.1 * np.arange(len(files.images))
    right, baseline = None, None
    right_dir = seq_dir / RIGHT_OF.get(cam, "")
    right_key = PROJECTION.get(right_dir.name)
    if right_key in calib and right_dir.is_dir():
        right_files = sorted(p for p in right_dir.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if len(right_files) == len(files.images):
            right = ImageFiles(tuple(right_files))
            baseline = float((P[0, 3] - calib[right_key][0, 3]) / P[0, 0])
    return Recording(ImageFiles(tuple(files.images)), stamps, Camera(P[:, :3].copy(), size), files.poses, right, baseline,
                     source=f"{seq_dir} ({cam})")
