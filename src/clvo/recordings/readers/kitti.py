"""KITTI odometry layout: ``sequences/NN/image_0`` (grey) or ``image_2`` (colour), ``calib.txt``,
``times.txt`` and ``poses/NN.txt``; ``find_sequence`` lists a sequence's files (training reads them
through the frame cache), ``read_kitti`` makes its :class:`Recording`."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...io import FormatError, check_pose_count, read_kitti_calib, read_kitti_poses, read_kitti_times
from ..recording import IMAGE_SUFFIXES, Camera, ImageFiles, Recording, image_files, read_image

PROJECTION = {"image_0": "P0", "image_1": "P1", "image_2": "P2", "image_3": "P3"}
RIGHT_OF = {"image_0": "image_1", "image_2": "image_3"}


def camera_folder(root: Path, name: str, camera: str) -> Path:
    """``image_2`` (colour) if present, else ``image_0`` (grey), unless ``camera`` names one."""
    seq = root / "sequences" / name
    if not seq.is_dir():
        raise FormatError(seq, None, "no such sequence folder (expected the KITTI layout <root>/sequences/NN)")
    if camera != "auto":
        return seq / camera
    for c in ("image_2", "image_0"):
        if (seq / c).is_dir():
            return seq / c
    raise FormatError(seq, None, "has neither image_2 nor image_0")


@dataclass
class SequenceFiles:
    name: str
    images: list[Path]
    poses: np.ndarray | None  # (N, 4, 4) or None where there is no ground truth
    poses_path: Path | None


def find_sequence(root: str | Path, name: str, camera: str = "auto", need_poses: bool = True) -> SequenceFiles:
    root = Path(root)
    folder = camera_folder(root, name, camera)
    images = image_files(folder)
    poses_path = root / "poses" / f"{name}.txt"
    if not poses_path.is_file():
        if need_poses:
            raise FormatError(poses_path, None, f"no ground-truth poses for sequence {name}")
        return SequenceFiles(name, images, None, None)
    poses = read_kitti_poses(poses_path).poses
    check_pose_count(poses_path, len(poses), folder, len(images))
    return SequenceFiles(name, images, poses, poses_path)


def sequence_camera(files: SequenceFiles) -> Camera | None:
    """The intrinsics of a sequence's images from the ``calib.txt`` beside their folder (its line
    for that camera), at the first image's size; None where there is no such file or line."""
    folder = files.images[0].parent
    calib_path = folder.parent / "calib.txt"
    if not calib_path.is_file():
        return None
    P = read_kitti_calib(calib_path).get(PROJECTION.get(folder.name, "P0"))
    return None if P is None else Camera(np.asarray(P[:3, :3], float), read_image(files.images[0]).shape[:2])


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
